"""Frames in, robot poses out: detection, floor mapping and the pose filter together."""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from dataclasses import dataclass, field
from pathlib import Path

from arena.vision.calibration import Calibration, load_calibration
from arena.vision.detector import DetectorSettings, MarkerDetector
from arena.vision.locator import FloorLocator, FloorPose, expected_marker_px
from arena.vision.pose_filter import FilterSettings, Fix, PoseFilter
from arena.vision.sources import CaptureSettings, Frame, FrameSource, open_source
from genome.parts import PartType, spec
from hardware.cad.dims import MARKER_SIDE, MM_PER_M

CORE_HEIGHT = spec(PartType.CORE).size[2]  # the marker sits on the core's lid
# The printed lid marker's black square (m); hardware.cad.dims holds the one number.
ROBOT_MARKER_SIZE = MARKER_SIDE / MM_PER_M


class TrackingError(ValueError):
    """A frame that does not fit the calibration."""


@dataclass(frozen=True)
class TrackerSettings:
    """Robot markers' height above the floor and size (m), detection scale, filter."""

    marker_height: float = CORE_HEIGHT
    robot_marker_size: float = ROBOT_MARKER_SIZE
    scale: float | None = None
    filter: FilterSettings = field(default_factory=FilterSettings)
    full_check_every: int = 30  # frames between full-frame searches that audit the fast one


@dataclass(frozen=True)
class FrameResult:
    """A frame's robot measurements (raw) and the filter's accepted fixes."""

    frame: int
    t: float
    poses: tuple[FloorPose, ...]
    fixes: tuple[Fix, ...]


class Tracker:
    """Tracks robot markers (every id that is not a reference marker) through frames."""

    def __init__(self, calibration: Calibration, settings: TrackerSettings | None = None) -> None:
        self.settings = settings or TrackerSettings()
        self.calibration = calibration
        floor = calibration.require_floor()
        if not 0 <= self.settings.marker_height < floor.camera_height:
            raise TrackingError(
                f"marker height {self.settings.marker_height} m must be below the camera "
                f"({floor.camera_height} m)"
            )
        marker_px = expected_marker_px(
            calibration, self.settings.robot_marker_size, self.settings.marker_height
        )
        self.detector = MarkerDetector(
            DetectorSettings(
                calibration.dictionary, marker_px, max(calibration.image_size), self.settings.scale
            )
        )
        self._full = MarkerDetector(DetectorSettings(calibration.dictionary))
        self.locator = FloorLocator(calibration)
        self.filter = PoseFilter(self.settings.filter)
        self._references = floor.reference_ids()

    def _audit_due(self, index: int) -> bool:
        """Whether this frame also gets a full-frame search (while the fast one is in use)."""
        every = self.settings.full_check_every
        return self.detector is not self._full and every > 0 and index % every == 0

    def process(self, frame: Frame) -> FrameResult:
        """Detect, map and filter one frame."""
        size = frame.image.shape[1], frame.image.shape[0]
        if size != self.calibration.image_size:
            expected = self.calibration.image_size
            raise TrackingError(
                f"frame {frame.index} is {size[0]}x{size[1]}, the calibration is for "
                f"{expected[0]}x{expected[1]}"
            )
        sightings = [
            s for s in self.detector.detect(frame.image) if s.marker not in self._references
        ]
        if self._audit_due(frame.index):
            full = [s for s in self._full.detect(frame.image) if s.marker not in self._references]
            if {s.marker for s in full} - {s.marker for s in sightings}:
                # The shrunk search misses markers (smaller than expected): search full frames.
                self.detector = self._full
                sightings = full
        poses = self.locator.locate(sightings, self.settings.marker_height)
        fixes = []
        for pose in poses:
            fix = self.filter.update(pose.marker, pose.x, pose.y, pose.heading, frame.t)
            if fix is not None:
                fixes.append(fix)
        return FrameResult(frame.index, frame.t, poses, tuple(fixes))


class TrackingFixSource:
    """A frame source run through a tracker: batches of filtered fixes, one per frame.

    This is the shape the arena server drains (batches() and close()).
    """

    def __init__(self, source: FrameSource, tracker: Tracker) -> None:
        self.source = source
        self.tracker = tracker

    def batches(self) -> Iterator[Sequence[Fix]]:
        """The accepted fixes of each frame, until the source ends."""
        for frame in self.source:
            yield self.tracker.process(frame).fixes

    def close(self) -> None:
        """Release the frame source."""
        self.source.close()


def open_tracking(
    source: str,
    calibration: Path,
    settings: TrackerSettings | None = None,
    capture: CaptureSettings | None = None,
) -> TrackingFixSource:
    """Track a command-line SOURCE with a calibration file."""
    tracker = Tracker(load_calibration(calibration), settings)
    return TrackingFixSource(open_source(source, capture), tracker)
