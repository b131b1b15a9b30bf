"""Study `swap` (ch. 7): swap-matrix arithmetic, the two-stage run, resume, report, errors."""

from __future__ import annotations

import sqlite3
from pathlib import Path

import numpy as np
import pytest

from sim.study.config import StudyConfigError, load_scale
from sim.study.export import store_tables
from sim.study.export_columns import without_unit
from sim.study.runner import StudyOutcome, run_study
from sim.study.store import ResultStore
from sim.study.swap.matrices import best_own_counts, swap_matrices, valid_sigmas
from sim.study.swap.params import parse_params
from sim.study.tasks import TaskResult

TINY = """
study = "swap"
[scales.ci]
servo = "revolve"
groups = ["random", "evolved"]
robots = 3
evaluation_s = 0.6
settle_s = 0.2
seed = 11
evolution = { lineages = 2, robots = 2, generations = 2, budget = 3 }
[scales.paper]
servo = "revolve"
groups = ["random", "evolved"]
robots = 25
evaluation_s = 30.0
seed = 11
evolution = { lineages = 3, robots = 20, generations = 10, budget = 1000 }
"""


def _config(tmp_path: Path, text: str = TINY) -> Path:
    path = tmp_path / "swap.toml"
    path.write_text(text, encoding="utf-8")
    return path


def _stored(folder: Path, config: Path) -> dict[str, TaskResult]:
    params = parse_params(load_scale(config, "swap", "ci"))
    with ResultStore(folder / "results.sqlite", "swap", "ci", params.to_json()) as store:
        return store.results()


def _numbers(results: dict[str, TaskResult]) -> dict[str, tuple[object, object]]:
    return {k: (r.summary, r.records) for k, r in results.items()}


def _plausible(record: dict[str, object]) -> bool:
    """The four plausibility fields are there and sane."""
    airborne, height = record["airborne_fraction"], record["max_core_height_m"]
    overshoot, slip = record["max_overshoot_deg"], record["slip_fraction"]
    assert isinstance(airborne, float) and isinstance(slip, float)
    assert isinstance(height, float) and isinstance(overshoot, (int, float))
    return 0.0 <= airborne <= 1.0 and 0.0 <= slip <= 1.0 and height > 0.0 and overshoot >= 0.0


def test_delta_d_and_their_deviations_match_a_hand_computation() -> None:
    f = np.array([[3.0, 1.0, 2.0], [0.0, 2.0, 4.0], [1.0, 1.0, 1.0]])
    m = swap_matrices(f)
    # delta_ij = f_ij - f_ii (rows), d_ji = f_ji - f_ii (columns: brain i on body j).
    assert m.delta.tolist() == [[0.0, -2.0, -1.0], [-2.0, 0.0, 2.0], [0.0, 0.0, 0.0]]
    assert m.d.tolist() == [[0.0, -1.0, 1.0], [-3.0, 0.0, 3.0], [-2.0, -1.0, 0.0]]
    # Population standard deviations over all N (j = i included), as in §7.3.
    row0 = np.array([0.0, -2.0, -1.0])
    assert m.sigma_delta[0] == pytest.approx(np.sqrt(np.mean((row0 - row0.mean()) ** 2)))
    assert m.sigma_delta[2] == 0.0
    assert m.sigma_d.tolist() == pytest.approx([np.sqrt(14 / 9), np.sqrt(2 / 9), np.sqrt(14 / 9)])
    assert m.mean_sigma_delta == pytest.approx(np.mean(np.std(f, axis=1)))
    assert m.mean_sigma_d == pytest.approx(np.mean(np.std(f, axis=0)))
    assert m.originals.tolist() == [3.0, 2.0, 1.0]
    # Bodies 0 and 2 (a tie) are best with their own brain; brains 0 and 1 in their own body.
    assert best_own_counts(f) == (2, 2)
    with pytest.raises(ValueError, match="square"):
        swap_matrices(np.zeros((2, 3)))
    # Leaving out body 0 + brain 1: row 0 keeps delta [0, -1], column 1 keeps d [0, -1].
    valid = np.ones((3, 3), dtype=bool)
    valid[0, 1] = False
    delta_mean, d_mean = valid_sigmas(m, valid)
    assert delta_mean == pytest.approx((0.5 + m.sigma_delta[1] + m.sigma_delta[2]) / 3)
    assert d_mean == pytest.approx((m.sigma_d[0] + 0.5 + m.sigma_d[2]) / 3)


@pytest.fixture(scope="module")
def whole_run(tmp_path_factory: pytest.TempPathFactory) -> tuple[StudyOutcome, Path]:
    """The tiny study run once, uninterrupted, on 2 workers: (outcome, config)."""
    folder = tmp_path_factory.mktemp("swap")
    config = _config(folder)
    return run_study("swap", "ci", out=folder / "run", workers=2, config_file=config), config


def test_export_tables_name_every_column_with_its_unit(
    whole_run: tuple[StudyOutcome, Path],
) -> None:
    tables = {t.name: t for t in store_tables(whole_run[0].database)}
    assert set(tables) == {"tasks", "pairings", "source_learning", "source_robots"}
    assert [without_unit(t.columns) for t in tables.values()] == [[]] * 4
    assert {"fitness_m_s", "distance_m"} <= set(tables["pairings"].columns)


def test_two_stage_run_measures_every_pairing_and_reports(
    whole_run: tuple[StudyOutcome, Path],
) -> None:
    outcome, config = whole_run
    assert outcome.complete and outcome.total_tasks == 3 + 2 + 2 * 3
    folder = outcome.database.parent
    results = _stored(folder, config)
    for group, source in (("random", "robot"), ("evolved", "lineage")):
        assert {k for k in results if k.startswith(f"{group}/{source}")}
        robots = [results[f"{group}/body{i}"].summary for i in range(3)]
        assert [r["row"] for r in robots] == [0, 1, 2]
        for i, row in enumerate(robots):
            records = results[f"{group}/body{i}"].records
            assert len(row["fitness"]) == 3
            assert [(r["body"], r["brain"]) for r in records] == [(i, j) for j in range(3)]
            assert all(_plausible(r) for r in records)
    # f_ii again in a fresh trial equals what learning measured (deterministic trials).
    for i in range(3):
        learned = results[f"random/robot{i}"].summary["robot"]["fitness"]
        assert results[f"random/body{i}"].summary["fitness"][i] == learned
    # Group 2: the fittest 3 of all 2 x 2 x 2 robots born, each f_ii what evolution measured.
    born = [r for k in range(2) for r in results[f"evolved/lineage{k}"].records]
    assert len(born) == 8
    assert all(_plausible(r) for r in born)  # each robot's fitness-giving trial
    assert all(_plausible(r) for r in results["random/robot0"].records)  # every evaluation
    fittest = sorted((r["fitness"] for r in born), reverse=True)[:3]
    diagonal = [results[f"evolved/body{i}"].summary["fitness"][i] for i in range(3)]
    assert diagonal == fittest
    labels = [results[f"evolved/body{i}"].summary["label"] for i in range(3)]
    assert len(set(labels)) == 3
    assert outcome.report is not None
    text = outcome.report.read_text(encoding="utf-8")
    assert "Servo model: `revolve`" in text
    for heading in ("Table 7.1", "Figure 7.5", "Figure 7.6", "0.71", "0.97", "0.91", "0.98"):
        assert heading in text
    # The note under Table 7.1 points at the invalid-trial rows only when there are some.
    matrix_rows = [results[f"{g}/body{i}"].records for g in ("random", "evolved") for i in range(3)]
    invalid = any(r["invalid"] for row in matrix_rows for r in row)
    assert ("Invalid trials (counted as 0)" in text) == invalid
    assert ("No trial's physics failed." in text) == (not invalid)
    names = ("fig7_5", "fig7_6", "distance", "learning", "evolution", "robots_random")
    for name in (*names, "robots_evolved"):
        assert (folder / f"swap_{name}.png").stat().st_size > 5000


def test_interrupted_run_resumes_into_stage_two_with_the_same_numbers(
    tmp_path: Path, whole_run: tuple[StudyOutcome, Path]
) -> None:
    config = _config(tmp_path)
    first = run_study(
        "swap", "ci", out=tmp_path / "cut", workers=1, max_tasks=2, config_file=config
    )
    assert not first.complete and first.new_tasks == 2 and first.total_tasks == 5
    second = run_study(
        "swap", "ci", out=tmp_path / "cut", workers=2, max_tasks=4, config_file=config
    )
    # The rest of stage 1, then a first matrix row: stage 2 starts within the same run.
    assert not second.complete and second.new_tasks == 4 and second.total_tasks == 11
    with sqlite3.connect(tmp_path / "cut" / "results.sqlite") as db:
        done = {row[0] for row in db.execute("SELECT task_id FROM tasks")}
    assert len(done) == 6 and {"evolved/lineage0", "evolved/lineage1", "random/robot2"} <= done
    third = run_study("swap", "ci", out=tmp_path / "cut", workers=1, config_file=config)
    assert third.complete and third.resumed_tasks == 6 and third.new_tasks == 5
    # Interrupted twice, 1 and 2 workers: the same numbers as one uninterrupted run.
    whole, _ = whole_run
    assert _numbers(_stored(tmp_path / "cut", config)) == _numbers(
        _stored(whole.database.parent, config)
    )


def test_config_errors_name_the_file_and_key(tmp_path: Path) -> None:
    bad = _config(tmp_path, TINY.replace("robots = 3", "robots = 3\nrobot = 4"))
    with pytest.raises(StudyConfigError, match=r"swap.toml: scales\.ci\.robot: unknown key"):
        run_study("swap", "ci", out=tmp_path / "x", config_file=bad)
    bad = _config(tmp_path, TINY.replace('groups = ["random", "evolved"]', 'groups = ["odd"]', 1))
    with pytest.raises(
        StudyConfigError, match="groups: expected one of random, evolved, got 'odd'"
    ):
        run_study("swap", "ci", out=tmp_path / "x", config_file=bad)
    bad = _config(tmp_path, TINY.replace("budget = 3 }", "budget = 3, evaluation_s = 2.0 }", 1))
    with pytest.raises(StudyConfigError, match=r"evolution\.evaluation_s: set by the study"):
        run_study("swap", "ci", out=tmp_path / "x", config_file=bad)
    bad = _config(tmp_path, TINY.replace("budget = 3 }", "budget = 3, budgte = 2 }", 1))
    with pytest.raises(StudyConfigError, match=r"scales\.ci\.evolution\.budgte: unknown key"):
        run_study("swap", "ci", out=tmp_path / "x", config_file=bad)
    bad = _config(tmp_path, TINY.replace("robots = 3", "robots = 9"))
    with pytest.raises(StudyConfigError, match="fewer robots are born than the group needs"):
        run_study("swap", "ci", out=tmp_path / "x", config_file=bad)
    bad = _config(tmp_path, TINY.replace("robots = 3", "robots = 1"))
    with pytest.raises(StudyConfigError, match="robots: expected an integer >= 2"):
        run_study("swap", "ci", out=tmp_path / "x", config_file=bad)
    bad = _config(tmp_path, TINY.replace('servo = "revolve"\n', "", 1))
    with pytest.raises(
        StudyConfigError, match=r"swap.toml: scales\.ci\.servo: missing, expected one of"
    ):
        run_study("swap", "ci", out=tmp_path / "x", config_file=bad)
    # The servo is the scale's, for every trial: the evolution table cannot set another.
    bad = _config(tmp_path, TINY.replace("budget = 3 }", 'budget = 3, servo = "mg90s" }', 1))
    with pytest.raises(StudyConfigError, match=r"evolution\.servo: set by the study"):
        run_study("swap", "ci", out=tmp_path / "x", config_file=bad)


def test_the_scale_servo_reaches_every_task() -> None:
    from sim.study.config import ScaleTable
    from sim.study.evolution import EvolutionSettings
    from sim.study.swap.params import RowTask, SourceTask
    from sim.study.swap.run import followup_tasks, make_tasks

    table = ScaleTable(
        "swap",
        "t",
        {"servo": "revolve", "groups": ["random"], "robots": 2, "seed": 1, "evaluation_s": 1.0},
        "t",
    )
    params = parse_params(table)
    assert params.servo == "revolve"
    for task in make_tasks(params):
        settings = SourceTask.of_task(task).evolution
        assert settings == EvolutionSettings.from_json(params.evolution)
        assert settings.trial.physics.servo == "revolve"
    robot = {"label": "1", "genome": "", "cppn": {}, "fitness": 0.0}
    results = {
        f"random/robot{k}": TaskResult(f"random/robot{k}", {"robot": robot}, [], 0.0)
        for k in range(2)
    }
    rows = followup_tasks(params, results)
    assert len(rows) == 2
    assert all(RowTask.of_task(t).trial.physics.servo == "revolve" for t in rows)
