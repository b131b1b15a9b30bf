"""`sim fidelity`: the table's arithmetic on made-up results, and the command on a tiny run."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from genome.formats import read_genome
from sim.cli import main
from sim.study.rlpower import thesis_numbers as thesis
from sim.study.rlpower.fidelity import fidelity_lines, fidelity_report
from sim.study.tasks import TaskResult

FAMILIES = ["spider9", "spider13", "spider17", "gecko7", "gecko12", "gecko17"]
FAMILIES += ["snake5", "snake7", "snake9"]


def _results(speeds: dict[str, list[float]]) -> dict[str, TaskResult]:
    return {
        f"{robot}/A/run{i}": TaskResult(f"{robot}/A/run{i}", {"best_cm_s": v}, [], 1.0)
        for robot, values in speeds.items()
        for i, v in enumerate(values)
    }


def test_ratios_factor_and_mean_by_hand() -> None:
    speeds = {r: [thesis.TABLE_4_3[r]["A"][0]] * 2 for r in FAMILIES}
    speeds["spider9"] = [1.0, 2.0]  # mean 1.5 against 3.35: ratio 0.448, outside x2
    speeds["gecko7"] = [7.22, 7.22]  # ratio 2.0: just inside
    report = fidelity_report(FAMILIES, _results(speeds), 300)
    rows = {r.robot: r for r in report.rows}
    assert rows["spider9"].runs == 2 and rows["spider9"].twin_cm_s == pytest.approx(1.5)
    assert rows["spider9"].ratio == pytest.approx(1.5 / 3.35)
    assert not rows["spider9"].within_factor and rows["gecko7"].within_factor
    assert not report.all_within_factor
    expected_mean = (1.5 / 3.35 + 2.0 + 7 * 1.0) / 9
    assert report.mean_ratio == pytest.approx(expected_mean)
    # Table 4.3's own trends: spider -1, gecko -0.5, snake +0.5 -> "most shapes": holds.
    thesis_rhos = {t.shape: t.thesis_rho for t in report.trends}
    assert thesis_rhos == pytest.approx({"spider": -1.0, "gecko": -0.5, "snake": 0.5})
    assert report.smaller_faster_thesis
    lines = fidelity_lines(report, "revolve", 5.0)
    assert "spider9" in lines[2] and "(outside x2)" in lines[2]
    assert "holds in Table 4.3" in lines[-1]


def test_bigger_bodies_faster_everywhere_does_not_hold() -> None:
    speeds = {r: [float(len(read_genome(r).body))] for r in FAMILIES}  # more parts: faster
    report = fidelity_report(FAMILIES, _results(speeds), 10)
    assert all(t.twin_rho > 0 for t in report.trends)
    assert not report.smaller_faster_twin


def test_a_robot_without_runs_is_named() -> None:
    with pytest.raises(ValueError, match="no algorithm-A run of babyC"):
        fidelity_report(["babyC"], _results({"spider9": [1.0]}), 10)


TINY = """
study = "rlpower"
[scales.ci]
robots = ["snake5", "gecko7"]
algorithms = ["A"]
runs = 1
evaluations = 3
evaluation_s = 0.6
settle_s = 0.2
seed = 7
epochs = 2
servo = "revolve"
gait_period_s = 5.0
rlpower = { initial_size = 3, max_size = 100, growth_interval = 100 }
[scales.paper]
robots = ["snake5"]
algorithms = ["A"]
runs = 1
evaluations = 2
evaluation_s = 0.5
seed = 7
servo = "revolve"
gait_period_s = 5.0
"""


def test_the_command_runs_the_study_and_reads_it_back(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    config = tmp_path / "rl.toml"
    config.write_text(TINY)
    out = tmp_path / "fid"
    argv = ["fidelity", "--config", str(config), "--scale", "ci", "--out", str(out)]
    assert main([*argv, "--workers", "1", "--json"]) == 0
    report = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert [r["robot"] for r in report["rows"]] == ["snake5", "gecko7"]
    assert report["evaluations"] == 3
    for row in report["rows"]:
        assert row["ratio"] == pytest.approx(row["twin_cm_s"] / row["thesis_cm_s"])
    # The same table from the results folder, without running again.
    assert main(["fidelity", "--results", str(out)]) == 0
    text = capsys.readouterr().out
    assert "servo revolve, 5 s cycle" in text and "snake5" in text
