"""Write RGB frames as an MP4 (OpenCV's mp4v codec) or an animated GIF (Pillow)."""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np
from numpy.typing import NDArray

VIDEO_SUFFIXES = (".mp4", ".gif")


class VideoError(ValueError):
    """A video that cannot be written (unknown suffix, codec or file trouble)."""


class VideoWriter:
    """Frames in (RGB, all the same size), a file out when closed."""

    def __init__(self, path: Path, fps: float) -> None:
        suffix = path.suffix.lower()
        if suffix not in VIDEO_SUFFIXES:
            raise VideoError(f"{path}: video must end in {' or '.join(VIDEO_SUFFIXES)}")
        if not fps > 0:
            raise VideoError(f"{path}: fps must be > 0")
        self.path = path
        self.fps = fps
        self.frames = 0
        self._gif: list[NDArray[np.uint8]] = []
        self._mp4: cv2.VideoWriter | None = None
        self._gif_mode = suffix == ".gif"

    def add(self, rgb: NDArray[np.uint8]) -> None:
        """Append one frame."""
        if self._gif_mode:
            self._gif.append(rgb.copy())
        else:
            if self._mp4 is None:
                height, width = rgb.shape[:2]
                fourcc = cv2.VideoWriter.fourcc(*"mp4v")
                self._mp4 = cv2.VideoWriter(str(self.path), fourcc, self.fps, (width, height))
                if not self._mp4.isOpened():
                    raise VideoError(f"{self.path}: OpenCV cannot open an mp4v writer here")
            self._mp4.write(np.ascontiguousarray(rgb[:, :, ::-1]))
        self.frames += 1

    def close(self) -> None:
        """Finish the file."""
        if self._mp4 is not None:
            self._mp4.release()
            self._mp4 = None
        if self._gif_mode and self._gif:
            try:
                from PIL import Image
            except ImportError as error:
                raise VideoError(f"{self.path}: GIFs need Pillow (pip install pillow)") from error
            images = [Image.fromarray(f) for f in self._gif]
            images[0].save(
                self.path,
                save_all=True,
                append_images=images[1:],
                duration=round(1000 / self.fps),
                loop=0,
            )
            self._gif = []
