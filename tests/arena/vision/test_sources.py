"""Frame sources: image folders, video files, callables, and SOURCE parsing."""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np
import pytest

from arena.vision.sources import CallableSource, ImageFilesSource, SourceError, open_source


def image(value: int) -> np.ndarray:
    return np.full((48, 64, 3), value, np.uint8)


def test_folder_in_name_order_with_times(tmp_path: Path) -> None:
    for name, value in (("b.png", 20), ("a.png", 10), ("c.jpg", 30), ("notes.txt", 0)):
        if name.endswith("txt"):
            (tmp_path / name).write_text("x")
        else:
            cv2.imwrite(str(tmp_path / name), image(value))
    with open_source(str(tmp_path), fps=10.0) as source:
        frames = list(source)
    assert [f.index for f in frames] == [0, 1, 2]
    assert [f.t for f in frames] == pytest.approx([0.0, 0.1, 0.2])
    assert [int(f.image[0, 0, 0]) for f in frames] == pytest.approx([10, 20, 30], abs=2)


def test_single_image_and_unreadable_image(tmp_path: Path) -> None:
    cv2.imwrite(str(tmp_path / "one.png"), image(50))
    assert len(list(open_source(str(tmp_path / "one.png")))) == 1
    (tmp_path / "bad.png").write_bytes(b"not an image")
    with pytest.raises(SourceError, match=r"bad\.png"):
        list(ImageFilesSource([tmp_path / "bad.png"]))


def test_video_file(tmp_path: Path) -> None:
    path = tmp_path / "clip.avi"
    writer = cv2.VideoWriter(str(path), cv2.VideoWriter.fourcc(*"MJPG"), 25.0, (64, 48))
    assert writer.isOpened()
    for value in range(5):
        writer.write(image(40 * value))
    writer.release()
    with open_source(str(path)) as source:
        frames = list(source)
    assert len(frames) == 5
    assert frames[1].t == pytest.approx(1 / 25)
    assert frames[0].image.shape == (48, 64, 3)


def test_callable_source_with_and_without_times() -> None:
    made = iter([image(1), (image(2), 7.5), None])
    source = CallableSource(lambda: next(made), clock=lambda: 3.0)
    frames = list(source)
    assert [(f.index, f.t) for f in frames] == [(0, 3.0), (1, 7.5)]


def test_bad_sources(tmp_path: Path) -> None:
    with pytest.raises(SourceError, match="no such video file"):
        open_source(str(tmp_path / "missing.mp4"))
    with pytest.raises(SourceError, match="no images"):
        open_source(str(tmp_path))
