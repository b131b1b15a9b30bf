"""`sim study NAME --interim`: the report of a running study's first complete runs."""

from __future__ import annotations

from pathlib import Path

import pytest

from sim.cli import main
from sim.study.interim import interim_report
from sim.study.runner import run_study
from tests.sim.study.test_runner import ONLINE_TINY, RLPOWER_TINY, _config


def _tables(report: Path) -> list[str]:
    """The report's lines but the two that say how it was made and what it cost."""
    return [
        line
        for line in report.read_text(encoding="utf-8").splitlines()
        if not line.startswith(("Made by", "Servo model"))
    ]


def test_the_interim_report_is_the_report_of_the_first_complete_runs(tmp_path: Path) -> None:
    config = _config(tmp_path, "rl.toml", RLPOWER_TINY)  # 2 robots x 2 algorithms x 2 runs
    out = tmp_path / "running"
    run_study("rlpower", "ci", out=out, workers=2, max_tasks=3, config_file=config)
    with pytest.raises(ValueError, match="the first run is not complete yet"):
        interim_report("rlpower", "ci", out, config)
    run_study("rlpower", "ci", out=out, workers=1, max_tasks=2, config_file=config)  # 5 of 8
    report = interim_report("rlpower", "ci", out, config, "the command")
    assert report.parent == out / "interim"
    text = report.read_text(encoding="utf-8")
    assert "the command (interim: the first 1 of 2 runs, 4 tasks)" in text
    assert "2 robots x 2 algorithms x 1 runs" in text
    # The same scale with one run, run to the end, reports the same numbers.
    one_run = _config(tmp_path, "one.toml", RLPOWER_TINY.replace("runs = 2", "runs = 1", 1))
    whole = run_study(
        "rlpower", "ci", out=tmp_path / "one", workers=2, config_file=one_run, command="one run"
    )
    assert whole.complete and whole.report is not None
    assert _tables(report) == _tables(whole.report)


def test_the_interim_command_and_its_errors(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    online = _config(tmp_path, "online.toml", ONLINE_TINY)
    argv = ["study", "online-offline", "--scale", "ci", "--config", str(online), "--interim"]
    assert main([*argv, "--out", str(tmp_path / "o")]) == 1
    assert "study online-offline: its tasks are not made in runs" in capsys.readouterr().err
    rl = _config(tmp_path, "rl.toml", RLPOWER_TINY)
    argv = ["study", "rlpower", "--scale", "ci", "--config", str(rl), "--interim"]
    assert main([*argv, "--out", str(tmp_path / "none")]) == 1
    assert "no results store (run the study first)" in capsys.readouterr().err
