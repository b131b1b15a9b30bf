"""`python -m arena calibrate floor|board|camera` and `track`, run as the acceptance checks do."""

from __future__ import annotations

import csv
import json
import math
import re
import subprocess
import sys
import zlib
from pathlib import Path

import cv2
import numpy as np
import pytest

from arena.vision.board import BoardSpec
from arena.vision.calibration import load_calibration
from arena.vision.synthetic import FrameRenderer, SyntheticCamera, random_robot_poses

ROOT = Path(__file__).resolve().parents[3]
REFERENCES = ["40:0.15,0.15", "41:2.85,0.15", "42:2.85,2.05", "43:0.15,2.05"]


def arena(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "arena", *args],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
    )


@pytest.fixture(scope="module")
def scene(
    tmp_path_factory: pytest.TempPathFactory,
) -> tuple[Path, Path, list[list[tuple[int, float, float, float]]]]:
    """A reference frame and a folder of robot frames from a distortion-free camera."""
    tmp = tmp_path_factory.mktemp("scene")
    renderer = FrameRenderer(camera=SyntheticCamera(k1=0.0, k2=0.0), seed=21)
    rng = np.random.default_rng(22)
    cv2.imwrite(str(tmp / "reference.png"), renderer.render([], rng).image)
    folder = tmp / "frames"
    folder.mkdir()
    truth = []
    for i in range(3):
        poses = random_robot_poses(rng, 6, height=0.06, keep_out=renderer.references)
        cv2.imwrite(str(folder / f"frame{i:03d}.png"), renderer.render(poses, rng).image)
        truth.append([(p.marker, p.x, p.y, p.heading) for p in poses])
    return tmp / "reference.png", folder, truth


def test_calibrate_floor_then_track_json(
    scene: tuple[Path, Path, list[list[tuple[int, float, float, float]]]], tmp_path: Path
) -> None:
    reference, folder, truth = scene
    cal = tmp_path / "cal.json"
    done = arena(
        "calibrate",
        "floor",
        str(reference),
        "--reference",
        *REFERENCES,
        "--marker-size",
        "0.10",
        "--out",
        str(cal),
    )
    assert done.returncode == 0, done.stderr
    assert "reprojection RMS" in done.stdout
    data = json.loads(cal.read_text())
    assert data["format"] == "arena-calibration" and data["version"] == 1
    assert data["floor"]["camera_height_m"] == 2.5
    assert load_calibration(cal).require_floor().rms_m < 0.003
    assert "floor frame from 4 reference markers" in done.stdout
    # As docs/arena-setup.md writes it: the flag once per marker; every one counts.
    repeated = arena(
        "calibrate",
        "floor",
        str(reference),
        *[arg for ref in REFERENCES for arg in ("--reference", ref)],
        "--marker-size",
        "0.10",
        "--out",
        str(tmp_path / "repeated.json"),
    )
    assert repeated.returncode == 0, repeated.stderr
    assert "floor frame from 4 reference markers" in repeated.stdout
    assert repeated.stdout.count("residual") == 4 and "warning" not in repeated.stderr

    tracked = arena(
        "track", str(folder), "--calibration", str(cal), "--marker-height", "0.06", "--json"
    )
    assert tracked.returncode == 0, tracked.stderr
    rows = [json.loads(line) for line in tracked.stdout.splitlines()]
    assert {r["frame"] for r in rows} == {0, 1, 2}
    assert all({"frame", "marker", "x", "y", "heading"} <= r.keys() for r in rows)
    assert not any(r["marker"] >= 40 for r in rows)  # reference markers are not robots
    for frame, poses in enumerate(truth):
        got = {r["marker"]: r for r in rows if r["frame"] == frame}
        assert sorted(got) == sorted(p[0] for p in poses)
        for marker, x, y, heading in poses:
            assert math.hypot(got[marker]["x"] - x, got[marker]["y"] - y) < 0.005
            assert abs(math.remainder(got[marker]["heading"] - heading, 2 * math.pi)) < 0.02


def test_track_with_filter_adds_age(
    scene: tuple[Path, Path, list[list[tuple[int, float, float, float]]]], tmp_path: Path
) -> None:
    reference, folder, _ = scene
    cal = tmp_path / "cal.json"
    arena(
        "calibrate",
        "floor",
        str(reference),
        "--reference",
        *REFERENCES,
        "--marker-size",
        "0.10",
        "--out",
        str(cal),
    )
    single = sorted(folder.iterdir())[0]
    tracked = arena("track", str(single), "--calibration", str(cal), "--json", "--filter")
    assert tracked.returncode == 0, tracked.stderr
    rows = [json.loads(line) for line in tracked.stdout.splitlines()]
    assert rows and all(r["age"] == 0.0 for r in rows)


def test_bad_inputs_give_messages_not_tracebacks(
    scene: tuple[Path, Path, list[list[tuple[int, float, float, float]]]], tmp_path: Path
) -> None:
    reference, _, _ = scene
    missing = arena(
        "calibrate",
        "floor",
        str(reference),
        "--reference",
        "7:1,1",
        *REFERENCES[:2],
        "--marker-size",
        "0.1",
        "--out",
        str(tmp_path / "c.json"),
    )
    assert missing.returncode == 2
    assert "reference markers [7] not found" in missing.stderr
    malformed = arena(
        "calibrate",
        "floor",
        str(reference),
        "--reference",
        "40:0.15",
        "--marker-size",
        "0.1",
        "--out",
        str(tmp_path / "c.json"),
    )
    assert malformed.returncode == 2 and "ID:X,Y" in malformed.stderr
    broken = tmp_path / "broken.json"
    broken.write_text("{not json")
    bad_cal = arena("track", str(reference), "--calibration", str(broken), "--json")
    assert bad_cal.returncode == 2 and "broken.json:1" in bad_cal.stderr
    no_source = arena("track", str(tmp_path / "nothing.mp4"), "--calibration", str(broken))
    assert no_source.returncode == 2
    assert "Traceback" not in missing.stderr + malformed.stderr + bad_cal.stderr


def _streams(pdf: bytes) -> list[tuple[bytes, bytes]]:
    """Each stream object's dictionary and its data (inflated where it is Flate)."""
    found = []
    for match in re.finditer(rb"\d+ 0 obj(.*?)\bstream\r?\n", pdf, re.DOTALL):
        head = match.group(1)
        length = re.search(rb"/Length (\d+)", head)
        assert length is not None
        data = pdf[match.end() : match.end() + int(length[1])]
        found.append((head, zlib.decompress(data) if b"/FlateDecode" in head else data))
    return found


def test_board_command_writes_png_and_a_true_size_pdf(tmp_path: Path) -> None:
    done = arena("calibrate", "board", "--out", str(tmp_path / "board"), "--dpi", "100")
    assert done.returncode == 0, done.stderr
    png = cv2.imread(str(tmp_path / "board.png"), cv2.IMREAD_GRAYSCALE)
    assert png is not None and png.shape[1] / png.shape[0] == pytest.approx(7 / 5, rel=0.01)
    pdf = (tmp_path / "board.pdf").read_bytes()
    assert pdf.startswith(b"%PDF-1.") and pdf.rstrip().endswith(b"%%EOF")
    points = 72 / 0.0254  # per metre
    # An A4 landscape page.
    box = re.search(rb"/MediaBox \[0 0 ([\d.]+) ([\d.]+)\]", pdf)
    assert box is not None
    assert (float(box.group(1)), float(box.group(2))) == pytest.approx(
        (0.297 * points, 0.210 * points), abs=0.01
    )
    streams = _streams(pdf)
    # The image is the board's pixels, one byte a pixel (rows behind a PNG "None" filter byte).
    (image,) = [data for head, data in streams if b"/Subtype /Image" in head]
    rows = np.frombuffer(image, np.uint8).reshape(png.shape[0], -1)
    if rows.shape[1] == png.shape[1] + 1:
        assert not rows[:, 0].any()
        rows = rows[:, 1:]
    assert np.array_equal(rows, png)
    # Placed at 245 x 175 mm (to 0.01 pt), centred, with the board's description under it.
    content = b"".join(data for head, data in streams if b"/Subtype" not in head)
    place = re.search(rb"([\d.]+) 0 0 ([\d.]+) ([\d.]+) ([\d.]+) cm /I", content)
    assert place is not None
    w, h, x, y = (float(v) for v in place.groups())
    assert (w, h) == pytest.approx((0.245 * points, 0.175 * points), abs=0.01)
    assert (x, y) == pytest.approx((0.026 * points, 0.0175 * points), abs=0.01)
    assert BoardSpec().describe().encode() in content


def test_calibrate_camera_command(tmp_path: Path) -> None:
    from arena.vision.synthetic import render_board_views

    camera = SyntheticCamera(width=960, height=540, focal_px=700.0, k1=-0.1, k2=0.0)
    renderer = FrameRenderer(camera=camera, references=())
    for i, view in enumerate(
        render_board_views(renderer, BoardSpec(), np.random.default_rng(3), 6)
    ):
        cv2.imwrite(str(tmp_path / f"view{i}.png"), view)
    out = tmp_path / "camera.json"
    done = arena("calibrate", "camera", str(tmp_path), "--out", str(out))
    assert done.returncode == 0, done.stderr
    lens = load_calibration(out).lens
    assert lens is not None
    assert lens.camera_matrix()[0, 0] == pytest.approx(700.0, rel=0.02)


def test_a_synthetic_arena_goes_through_the_whole_tracking_path(tmp_path: Path) -> None:
    out = tmp_path / "synthetic"
    made = arena("synthetic", "--out", str(out), "--frames", "3", "--board-views", "8")
    assert made.returncode == 0, made.stderr
    assert len(list((out / "board-views").glob("*.png"))) == 8
    assert len(list((out / "frames").glob("*.png"))) == 3
    # The printed next steps are the commands to run, as the docs say.
    steps = [line.strip() for line in made.stdout.splitlines() if "tol-arena" in line]
    assert [s.split()[1] for s in steps] == ["calibrate", "calibrate", "serve"]
    lens = arena("calibrate", "camera", str(out / "board-views"), "--out", str(out / "lens.json"))
    assert lens.returncode == 0, lens.stderr
    floor_args = steps[1].split()[1:]
    floor = arena(*floor_args)
    assert floor.returncode == 0 and "warning" not in floor.stderr, floor.stderr
    tracked = arena(
        "track", str(out / "frames"), "--calibration", str(out / "arena-cal.json"), "--json"
    )
    assert tracked.returncode == 0, tracked.stderr
    rows = [json.loads(line) for line in tracked.stdout.splitlines()]
    truth = list(csv.DictReader((out / "truth.csv").open()))
    assert len(rows) == len(truth) == 6
    for row in truth:
        got = next(
            r for r in rows if r["frame"] == int(row["frame"]) and r["marker"] == int(row["marker"])
        )
        assert math.hypot(got["x"] - float(row["x_m"]), got["y"] - float(row["y_m"])) < 0.01
