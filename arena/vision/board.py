"""The ChArUco calibration board: its layout, and printable PNG and PDF files.

The default board (7 x 5 squares of 35 mm, 26 mm markers, DICT_4X4_50) fits an A4 page
in landscape. Print the PDF at 100 % (no "fit to page"), glue it flat, and measure a
square: if it is not 35.0 mm, give the measured size to `calibrate camera`.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np
from numpy.typing import NDArray

from arena.vision.markers import DEFAULT_DICTIONARY, marker_dictionary
from arena.vision.pdf import write_image_pdf

A4_LANDSCAPE = (0.297, 0.210)


@dataclass(frozen=True)
class BoardSpec:
    """A ChArUco board: squares across and down, square and marker sizes (m), dictionary."""

    squares_x: int = 7
    squares_y: int = 5
    square_size: float = 0.035
    marker_size: float = 0.026
    dictionary: str = DEFAULT_DICTIONARY

    def __post_init__(self) -> None:
        if self.squares_x < 3 or self.squares_y < 3:
            raise ValueError("a ChArUco board needs at least 3 x 3 squares")
        if not 0 < self.marker_size < self.square_size:
            raise ValueError("the marker must be smaller than its square")
        markers = self.squares_x * self.squares_y // 2
        available = marker_dictionary(self.dictionary).bytesList.shape[0]
        if markers > available:
            raise ValueError(
                f"{self.dictionary} has {available} markers; the board needs {markers}"
            )

    def make(self) -> cv2.aruco.CharucoBoard:
        """OpenCV's board object."""
        return cv2.aruco.CharucoBoard(
            (self.squares_x, self.squares_y),
            self.square_size,
            self.marker_size,
            marker_dictionary(self.dictionary),
        )

    def size_m(self) -> tuple[float, float]:
        """The board's printed width and height (m)."""
        return self.squares_x * self.square_size, self.squares_y * self.square_size

    def image(self, pixels_per_square: int) -> NDArray[np.uint8]:
        """The board drawn edge to edge, about `pixels_per_square` per square (grey).

        OpenCV 5.1's drawing fails an internal check at some sizes (e.g. 60 px per square
        of the default board); the nearest size that draws is used then.
        """
        board = self.make()
        for step in (0, 1, -1, 2, -2, 3, -3):
            n = max(8, pixels_per_square + step)
            size = (self.squares_x * n, self.squares_y * n)
            try:
                drawn = board.generateImage(size, marginSize=0, borderBits=1)
            except cv2.error:
                continue
            return np.asarray(drawn, np.uint8)
        raise ValueError(f"OpenCV cannot draw {self.describe()} at {pixels_per_square} px/square")

    def describe(self) -> str:
        """One line saying what the board is."""
        return (
            f"ChArUco {self.squares_x} x {self.squares_y} squares of "
            f"{self.square_size * 1000:.1f} mm, markers {self.marker_size * 1000:.1f} mm, "
            f"{self.dictionary}"
        )


def write_board(
    spec: BoardSpec, stem: Path, dpi: int = 300, page_m: tuple[float, float] = A4_LANDSCAPE
) -> tuple[Path, Path]:
    """Write `stem`.png and `stem`.pdf (the PDF prints at true size); returns both paths."""
    per_square = max(20, round(spec.square_size / 0.0254 * dpi))
    image = spec.image(per_square)
    png, pdf = stem.with_suffix(".png"), stem.with_suffix(".pdf")
    if not cv2.imwrite(str(png), image):
        raise OSError(f"{png}: cannot write the board image")
    captions = [
        spec.describe(),
        "Print at 100 % (no fit to page); measure a square and give its size to "
        "`tol-arena calibrate camera --square-size`.",
    ]
    write_image_pdf(pdf, image, spec.size_m(), page_m, captions)
    return png, pdf
