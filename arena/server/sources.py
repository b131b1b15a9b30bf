"""Sources of fixes (the camera pipeline, a replay, the twin) and the thread that drains one."""

from __future__ import annotations

import logging
import threading
from collections.abc import Iterator, Sequence
from typing import Protocol

from arena.server.config import CameraConfig
from arena.server.tracker import Tracker
from arena.vision.pose_filter import Fix

log = logging.getLogger(__name__)


class CameraUnavailableError(Exception):
    """The configured camera cannot be used for tracking; the message says why."""


class FixSource(Protocol):
    """Anything that yields batches of fixes (one batch per camera frame) until it ends."""

    def batches(self) -> Iterator[Sequence[Fix]]:
        """Batches of fixes, in time order; the iterator ends when the source does."""
        ...

    def close(self) -> None:
        """Release the source (camera, file)."""
        ...


class SourcePump:
    """A daemon thread that feeds every batch of a FixSource into the tracker."""

    def __init__(self, source: FixSource, tracker: Tracker, name: str = "camera") -> None:
        """A pump (not started) from source into tracker."""
        self._source = source
        self._tracker = tracker
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, name=f"arena-{name}", daemon=True)
        self.batches = 0
        self.error: Exception | None = None

    def start(self) -> None:
        """Start pumping."""
        self._thread.start()

    def _run(self) -> None:
        try:
            for batch in self._source.batches():
                if self._stop.is_set():
                    break
                self._tracker.ingest(batch)
                self.batches += 1
        except Exception as exc:
            self.error = exc
            log.exception("the fix source stopped with an error")
        finally:
            self._source.close()
        log.info("fix source finished after %d batches", self.batches)

    def stop(self, timeout_s: float = 5.0) -> None:
        """Ask the pump to stop after the current batch and wait for it."""
        self._stop.set()
        if self._thread.is_alive():
            self._thread.join(timeout_s)

    def join(self, timeout_s: float | None = None) -> None:
        """Wait until the source has ended."""
        self._thread.join(timeout_s)


def open_camera(camera: CameraConfig) -> FixSource:
    """The vision pipeline (arena.vision) for a configured camera, as a FixSource.

    Live cameras stamp fixes with the wall clock; a recorded video counts from 0, so serve
    recordings with time_source = "fixes".
    """
    try:
        from arena.vision.tracker import TrackerSettings, open_tracking
    except ImportError as exc:
        raise CameraUnavailableError(
            f"camera tracking not available: the vision pipeline needs {exc.name or exc}"
        ) from exc
    settings = (
        TrackerSettings()
        if camera.marker_height is None
        else TrackerSettings(marker_height=camera.marker_height)
    )
    try:
        return open_tracking(camera.source, camera.calibration, settings)
    except (OSError, ValueError) as exc:
        raise CameraUnavailableError(f"camera {camera.source!r}: {exc}") from exc
