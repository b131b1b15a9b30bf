"""`python -m sim`: learn lines, run with a video, URDF, bench, errors."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from sim.cli import main


def test_learn_json_prints_one_line_per_evaluation(capsys: pytest.CaptureFixture[str]) -> None:
    status = main(
        [
            "learn",
            "spider9",
            "--algorithm",
            "B",
            "--evaluations",
            "3",
            "--eval-seconds",
            "2",
            "--seed",
            "4",
            "--json",
        ]
    )
    assert status == 0
    lines = [json.loads(line) for line in capsys.readouterr().out.splitlines()]
    assert [line["evaluation"] for line in lines] == [0, 1, 2]
    plausibility = {"airborne_fraction", "max_core_height_m", "max_overshoot_deg", "slip_fraction"}
    for line in lines:
        assert {"evaluation", "fitness", "speed", "best_speed"} | plausibility <= set(line)
        assert line["speed"] >= 0 and line["fitness"] > 0
        assert 0.0 <= line["airborne_fraction"] <= 1.0 and 0.0 <= line["slip_fraction"] <= 1.0
        assert line["max_core_height_m"] > 0.0 and line["max_overshoot_deg"] >= 0.0
    assert lines[-1]["best_speed"] == max(line["speed"] for line in lines)


def test_servo_test_prints_the_rig_s_figures(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["servo-test", "--servo", "mg90s", "--json"]) == 0
    figures = json.loads(capsys.readouterr().out)
    assert figures["servo"] == "mg90s" and figures["datasheet"]["voltage_v"] == 5.0
    assert {"no_load_60deg_s", "stall_torque_nm", "no_load_speed_rad_s"} <= set(figures)
    assert len(figures["torque_speed"]) == 5
    assert main(["servo-test", "--servo", "revolve"]) == 0
    text = capsys.readouterr().out
    assert "servo revolve" in text and "stall torque" in text


def test_an_unknown_servo_is_refused_by_every_twin_command(
    capsys: pytest.CaptureFixture[str],
) -> None:
    for command in (["run", "spider9"], ["learn", "spider9"], ["servo-test"], ["life"]):
        with pytest.raises(SystemExit):
            main([*command, "--servo", "mg91"])
        assert "invalid choice: 'mg91'" in capsys.readouterr().err


@pytest.mark.parametrize("suffix", [".gif", ".mp4"])
def test_run_writes_a_video(
    suffix: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    video = tmp_path / f"gait{suffix}"
    status = main(
        ["run", "snake5", "--brain", "spline", "--seconds", "1", "--video", str(video), "--json"]
    )
    assert status == 0
    captured = capsys.readouterr()
    result = json.loads(captured.out.splitlines()[-1])
    assert result["firmware"] is True and result["upright"] is True
    assert video.stat().st_size > 1000
    assert "video: 1 of 1 simulated s filmed" in captured.err  # progress while filming
    if suffix == ".gif":
        from PIL import Image

        with Image.open(video) as gif:
            assert getattr(gif, "n_frames", 1) == 26  # one at t = 0, then 25 per second
    else:
        import cv2

        capture = cv2.VideoCapture(str(video))
        assert capture.get(cv2.CAP_PROP_FRAME_COUNT) == 26
        capture.release()


def test_run_direct_with_a_cpg(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["run", "gecko7", "--brain", "cpg", "--seconds", "2", "--direct", "--json"]) == 0
    result = json.loads(capsys.readouterr().out)
    assert result["firmware"] is False and result["distance_m"] >= 0


def test_urdf_command(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "spider.urdf"
    assert main(["urdf", "spider9", "-o", str(out)]) == 0
    assert out.read_text().startswith("<?xml")


def test_bench_json_last_line(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["bench", "--json", "--seconds", "1", "--crowd-seconds", "0.2"]) == 0
    result = json.loads(capsys.readouterr().out.splitlines()[-1])
    for key in ("rtf_firmware", "rtf_direct", "rtf_30_robots"):
        assert result[key] > 0
    # Memory growth can be 0 in a test worker that already holds freed memory from other tests.
    assert result["memory_per_robot_mb"] >= 0


def test_errors_are_one_line(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["run", "no-such-robot"]) == 1
    assert "no zoo robot of that name" in capsys.readouterr().err
    bad = tmp_path / "bad.txt"
    bad.write_text("0 CoreComponent Core 0\n\t7 ActiveHinge H 0\n")
    assert main(["urdf", str(bad), "-o", str(tmp_path / "x.urdf")]) == 1
    assert f"{bad}:2:" in capsys.readouterr().err
    assert main(["run", "spider9", "--video", str(tmp_path / "v.avi"), "--seconds", "1"]) == 1
    assert "video must end in" in capsys.readouterr().err


def test_commands_do_not_print_pybullet_s_banner() -> None:
    import subprocess
    import sys

    done = subprocess.run(
        [sys.executable, "-m", "sim", "servo-test", "--json"],
        capture_output=True,
        text=True,
        check=True,
    )
    assert "pybullet build time" not in done.stdout + done.stderr
    json.loads(done.stdout)  # stdout is the JSON object alone


def test_every_option_of_every_command_has_help() -> None:
    import argparse

    from sim.cli import build_parser

    parser = build_parser()
    group = parser._subparsers._group_actions[0]  # type: ignore[union-attr]
    commands: dict[str, argparse.ArgumentParser] = dict(group.choices)  # type: ignore[arg-type]
    assert next(iter(commands)) == "life"  # the main job first in `sim --help`
    missing = [
        f"{name} {action.option_strings or action.dest}"
        for name, sub in commands.items()
        for action in sub._actions
        if action.help is None and not isinstance(action, argparse._HelpAction)
    ]
    assert missing == []
