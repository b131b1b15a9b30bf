"""Frame sources: a USB/V4L2 camera, an IP camera (RTSP), a video file, a folder of images,
or any function returning frames (the twin's renderer).

Every source is an iterator of Frame (index, time in seconds, BGR image) and a context
manager that releases the device. `open_source` turns a command-line SOURCE into one:
an integer or /dev/videoN is a camera, rtsp:// (or http://) a stream, a folder its
images in name order, an image file itself, anything else a video file.
"""

from __future__ import annotations

import re
import time
from abc import ABC, abstractmethod
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path
from types import TracebackType

import cv2
import numpy as np
from numpy.typing import NDArray

IMAGE_SUFFIXES = (".png", ".jpg", ".jpeg", ".bmp", ".tif", ".tiff")


class SourceError(OSError):
    """A frame source that cannot be opened or read; the message names it."""


@dataclass(frozen=True, eq=False)
class Frame:
    """One frame: its number from 0, time (s: wall clock if live, else from the start), image."""

    index: int
    t: float
    image: NDArray[np.uint8]


@dataclass(frozen=True)
class CaptureSettings:
    """Requested camera mode; None keeps the device's own. Cameras may pick the nearest."""

    width: int | None = None
    height: int | None = None
    fps: float | None = None
    fourcc: str | None = "MJPG"  # USB cameras need MJPG for 1080p at 30+ fps


class FrameSource(ABC):
    """Base of the sources: iteration yields frames until the source ends."""

    name: str = "source"

    @abstractmethod
    def read(self) -> Frame | None:
        """The next frame, or None at the end."""

    def close(self) -> None:  # noqa: B027 - sources without a device have nothing to release
        """Release the device or file."""

    def __iter__(self) -> Iterator[Frame]:
        while (frame := self.read()) is not None:
            yield frame

    def __enter__(self) -> FrameSource:
        return self

    def __exit__(
        self,
        kind: type[BaseException] | None,
        error: BaseException | None,
        trace: TracebackType | None,
    ) -> None:
        self.close()


class CaptureSource(FrameSource):
    """An OpenCV VideoCapture: camera, stream or video file."""

    def __init__(
        self,
        target: int | str,
        backend: int = cv2.CAP_ANY,
        settings: CaptureSettings | None = None,
        live: bool = True,
    ) -> None:
        self.name = str(target)
        self._capture = cv2.VideoCapture(target, backend)
        if not self._capture.isOpened():
            raise SourceError(f"{self.name}: cannot open")
        self._live = live
        self._index = 0
        self._apply(settings or CaptureSettings(fourcc=None))
        self._fps = float(self._capture.get(cv2.CAP_PROP_FPS)) or 30.0

    def _apply(self, settings: CaptureSettings) -> None:
        """Ask the device for a mode (before the first read, as V4L2 wants)."""
        cap = self._capture
        if settings.fourcc:
            cap.set(cv2.CAP_PROP_FOURCC, cv2.VideoWriter.fourcc(*settings.fourcc))
        if settings.width:
            cap.set(cv2.CAP_PROP_FRAME_WIDTH, settings.width)
        if settings.height:
            cap.set(cv2.CAP_PROP_FRAME_HEIGHT, settings.height)
        if settings.fps:
            cap.set(cv2.CAP_PROP_FPS, settings.fps)

    def mode(self) -> tuple[int, int, float]:
        """The width, height and frame rate the device actually runs at."""
        cap = self._capture
        return (
            int(cap.get(cv2.CAP_PROP_FRAME_WIDTH)),
            int(cap.get(cv2.CAP_PROP_FRAME_HEIGHT)),
            float(cap.get(cv2.CAP_PROP_FPS)),
        )

    def read(self) -> Frame | None:
        """The next frame; a live source is stamped with the clock, a file with its position."""
        ok, image = self._capture.read()
        if not ok or image is None:
            return None
        t = time.time() if self._live else self._index / self._fps
        frame = Frame(self._index, t, np.asarray(image, np.uint8))
        self._index += 1
        return frame

    def close(self) -> None:
        """Release the capture."""
        self._capture.release()


def camera_source(device: int | str, settings: CaptureSettings | None = None) -> CaptureSource:
    """A USB/V4L2 camera by index or /dev/videoN path."""
    return CaptureSource(device, cv2.CAP_V4L2, settings or CaptureSettings(), live=True)


def stream_source(url: str) -> CaptureSource:
    """An IP camera stream (rtsp://..., http://...) through FFmpeg."""
    return CaptureSource(url, cv2.CAP_FFMPEG, live=True)


def video_source(path: Path) -> CaptureSource:
    """A video file; frame times follow its frame rate."""
    if not path.is_file():
        raise SourceError(f"{path}: no such video file")
    return CaptureSource(str(path), cv2.CAP_ANY, live=False)


class ImageFilesSource(FrameSource):
    """Still images in the given order, `fps` apart in time."""

    def __init__(self, paths: list[Path], fps: float = 30.0, name: str = "images") -> None:
        if not paths:
            raise SourceError(f"{name}: no images ({', '.join(IMAGE_SUFFIXES)})")
        if fps <= 0:
            raise SourceError(f"{name}: frame rate must be positive, not {fps}")
        self.name = name
        self._paths = paths
        self._fps = fps
        self._index = 0

    def read(self) -> Frame | None:
        """The next image; SourceError if one cannot be read."""
        if self._index >= len(self._paths):
            return None
        path = self._paths[self._index]
        image = cv2.imread(str(path), cv2.IMREAD_COLOR)
        if image is None:
            raise SourceError(f"{path}: not a readable image")
        frame = Frame(self._index, self._index / self._fps, np.asarray(image, np.uint8))
        self._index += 1
        return frame


def image_folder_source(folder: Path, fps: float = 30.0) -> ImageFilesSource:
    """The images of a folder in name order."""
    paths = sorted(p for p in folder.iterdir() if p.suffix.lower() in IMAGE_SUFFIXES)
    return ImageFilesSource(paths, fps, str(folder))


class CallableSource(FrameSource):
    """Frames from a function (e.g. the twin's renderer); it returns None to end.

    The function may return an image, stamped with `clock()`, or (image, t) to give
    its own time (simulation time).
    """

    def __init__(
        self,
        produce: Callable[[], NDArray[np.uint8] | tuple[NDArray[np.uint8], float] | None],
        clock: Callable[[], float] = time.time,
        name: str = "renderer",
    ) -> None:
        self.name = name
        self._produce = produce
        self._clock = clock
        self._index = 0

    def read(self) -> Frame | None:
        """The next frame the function gives."""
        out = self._produce()
        if out is None:
            return None
        image, t = out if isinstance(out, tuple) else (out, self._clock())
        frame = Frame(self._index, float(t), image)
        self._index += 1
        return frame


def open_source(
    spec: str, settings: CaptureSettings | None = None, fps: float = 30.0
) -> FrameSource:
    """A source from a command-line SOURCE: camera index or /dev/video*, URL, folder or file."""
    if re.fullmatch(r"\d+", spec):
        return camera_source(int(spec), settings)
    if re.fullmatch(r"/dev/video\d+", spec):
        return camera_source(spec, settings)
    if re.match(r"(rtsp|rtsps|rtmp|http|https)://", spec):
        return stream_source(spec)
    path = Path(spec)
    if path.is_dir():
        return image_folder_source(path, fps)
    if path.is_file() and path.suffix.lower() in IMAGE_SUFFIXES:
        return ImageFilesSource([path], fps, str(path))
    return video_source(path)
