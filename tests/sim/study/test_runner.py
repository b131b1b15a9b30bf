"""The study runner: config checks, local and Ray give the same numbers, resume, reports, CLI."""

from __future__ import annotations

import sqlite3
from pathlib import Path

import pytest

from sim.cli import main
from sim.study.config import StudyConfigError, config_path, load_scale, task_seed
from sim.study.export import store_tables
from sim.study.export_columns import without_unit
from sim.study.names import STUDY_NAMES
from sim.study.registry import study_named
from sim.study.rlpower.params import parse_params as parse_rlpower
from sim.study.runner import run_study
from sim.study.store import ResultStore
from sim.study.tasks import TaskResult, compute_text

RLPOWER_TINY = """
study = "rlpower"
[scales.ci]
robots = ["snake5", "gecko7"]
algorithms = ["A", "D"]
runs = 2
evaluations = 4
evaluation_s = 0.6
settle_s = 0.2
seed = 7
epochs = 2
servo = "mg90s"
gait_period_s = 1.0
rlpower = { initial_size = 2, max_size = 3 }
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

ONLINE_TINY = """
study = "online-offline"
[scales.ci]
scenarios = ["offline-15+15", "offline-15+1", "online", "baseline-selection", "baseline-random"]
repetitions = 1
births = 6
population = 3
min_robots = 2
max_robots = 4
insertion_s = 0.4
evaluation_s = 0.8
birth_interval_s = 1.2
cull_interval_s = 2.4
diversity_every = 2
seed = 3
servo = "mg90s"
[scales.paper]
scenarios = ["online"]
repetitions = 1
births = 4
population = 3
seed = 3
servo = "revolve"
"""


def _config(tmp_path: Path, name: str, text: str) -> Path:
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path


def _numbers(results: dict[str, TaskResult]) -> dict[str, tuple[object, object]]:
    return {k: (r.summary, r.records) for k, r in results.items()}


def _stored(folder: Path, study: str, params_from: Path) -> dict[str, TaskResult]:
    definition = study_named(study)
    params = definition.parse(load_scale(params_from, study, "ci"))
    with ResultStore(
        folder / "results.sqlite", study, "ci", definition.params_json(params)
    ) as store:
        return store.results()


def test_local_and_ray_give_identical_numbers_and_a_report(tmp_path: Path) -> None:
    config = _config(tmp_path, "rl.toml", RLPOWER_TINY)
    local = run_study(
        "rlpower", "ci", "local", out=tmp_path / "local", workers=2, config_file=config
    )
    ray = run_study("rlpower", "ci", "ray", out=tmp_path / "ray", workers=2, config_file=config)
    assert local.complete and ray.complete and local.total_tasks == 8
    a = _stored(tmp_path / "local", "rlpower", config)
    b = _stored(tmp_path / "ray", "rlpower", config)
    assert _numbers(a) == _numbers(b)
    assert len(a["snake5/D/run1"].records) == 4
    # Same robot and run: A and D share the seed (common random numbers), runs differ.
    assert (
        a["snake5/A/run0"].records[0]["speed_cm_s"] == a["snake5/D/run0"].records[0]["speed_cm_s"]
    )
    assert a["snake5/A/run0"].records[0] != a["snake5/A/run1"].records[0]
    # Every task's CPU time is stored (a task steps physics, so it takes some).
    assert all(r.cpu_s is not None and r.cpu_s > 0.0 for r in (*a.values(), *b.values()))
    assert local.report is not None
    report = local.report.read_text(encoding="utf-8")
    assert "h of task time" in report and "h of CPU time" in report
    for heading in ("Table 4.3", "Table 4.1", "Table 4.6", "Table 4.5", "Figure 4.2", "Figure 4.3"):
        assert heading in report
    assert "Servo model: `mg90s`" in report and "gait period 1 s" in report
    assert "Plausibility of the evaluated gaits" in report
    assert (tmp_path / "local" / "rlpower_fig4_2.png").stat().st_size > 5000
    assert (tmp_path / "local" / "rlpower_fig4_3.png").stat().st_size > 5000


def test_an_interrupted_run_resumes_without_recomputing(tmp_path: Path) -> None:
    config = _config(tmp_path, "rl.toml", RLPOWER_TINY)
    first = run_study(
        "rlpower", "ci", out=tmp_path / "cut", workers=1, max_tasks=3, config_file=config
    )
    assert not first.complete and first.new_tasks == 3 and first.report is None
    database = tmp_path / "cut" / "results.sqlite"
    with sqlite3.connect(database) as db:
        before = dict(db.execute("SELECT task_id, finished_at FROM tasks").fetchall())
    second = run_study("rlpower", "ci", out=tmp_path / "cut", workers=2, config_file=config)
    assert second.complete and second.resumed_tasks == 3 and second.new_tasks == 5
    with sqlite3.connect(database) as db:
        after = dict(db.execute("SELECT task_id, finished_at FROM tasks").fetchall())
        records = db.execute("SELECT COUNT(*) FROM records").fetchone()[0]
    assert {k: after[k] for k in before} == before  # the finished ones were not redone
    assert records == 8 * 4
    whole = run_study("rlpower", "ci", out=tmp_path / "whole", workers=2, config_file=config)
    assert whole.complete
    assert _numbers(_stored(tmp_path / "cut", "rlpower", config)) == _numbers(
        _stored(tmp_path / "whole", "rlpower", config)
    )


def test_a_store_made_before_cpu_time_opens_and_records_it_from_then_on(tmp_path: Path) -> None:
    database = tmp_path / "old.sqlite"
    with sqlite3.connect(database) as db:
        db.executescript(
            "CREATE TABLE meta (key TEXT PRIMARY KEY, value TEXT NOT NULL);"
            "CREATE TABLE tasks (task_id TEXT PRIMARY KEY, seed INTEGER NOT NULL, summary TEXT"
            " NOT NULL, wall_s REAL NOT NULL, finished_at REAL NOT NULL);"
            "CREATE TABLE records (task_id TEXT NOT NULL, idx INTEGER NOT NULL, data TEXT NOT"
            " NULL, PRIMARY KEY (task_id, idx));"
            "INSERT INTO meta VALUES ('study', 'rlpower'), ('scale', 'ci'), ('params', '{}');"
            "INSERT INTO tasks VALUES ('old', 1, '{}', 2.5, 0.0);"
        )
    with ResultStore(database, "rlpower", "ci", {}) as store:
        store.add(2, TaskResult("new", {"x": 1}, [{"y": 2}], 3.0, 1.5))
        results = store.results()
    assert (results["old"].wall_s, results["old"].cpu_s) == (2.5, None)
    assert (results["new"].wall_s, results["new"].cpu_s) == (3.0, 1.5)
    assert results["new"].records == [{"y": 2}]
    assert compute_text(results) == "0.00 h of task time (3 s per task)"
    assert compute_text({"new": results["new"]}) == (
        "0.00 h of task time (3 s per task), 0.00 h of CPU time (2 s per task)"
    )


def test_online_offline_smoke_run_and_report(tmp_path: Path) -> None:
    config = _config(tmp_path, "oo.toml", ONLINE_TINY)
    outcome = run_study("online-offline", "ci", out=tmp_path / "oo", workers=2, config_file=config)
    assert outcome.complete and outcome.total_tasks == 5
    tables = {t.name: t for t in store_tables(tmp_path / "oo")}
    assert set(tables) == {"tasks", "births"}
    assert [without_unit(t.columns) for t in tables.values()] == [[], []]
    results = _stored(tmp_path / "oo", "online-offline", config)
    for task_id, result in results.items():
        assert result.records[-1]["birth"] == 6, task_id
        assert [r["birth"] for r in result.records] == list(range(1, 7))
        assert result.summary["final_diversity"] >= 0.0
    offline = results["offline-15+1/rep0"].records
    means = [r["mean"] for r in offline[3:]]
    assert means == sorted(means)  # elitist survival: the population mean never drops
    online = results["online/rep0"]
    assert 2 <= online.summary["final_population"] <= 5
    assert online.records[-1]["mature"] >= 1
    # The repetition's seed is shared: every scenario starts from the same random robots.
    first = {k: r.records[0]["fitness"] for k, r in results.items() if "offline" in k}
    assert len(set(first.values())) == 1
    assert outcome.report is not None
    text = outcome.report.read_text(encoding="utf-8")
    assert "Figure 3.1" in text and "Figure 3.2" in text
    assert (tmp_path / "oo" / "online_offline_fig3_2.png").stat().st_size > 5000


def test_config_errors_name_the_file_and_key(tmp_path: Path) -> None:
    bad = _config(tmp_path, "bad.toml", RLPOWER_TINY.replace("runs = 2", "runs = 2\nrnus = 3"))
    with pytest.raises(StudyConfigError, match=r"bad.toml: scales\.ci\.rnus: unknown key"):
        run_study("rlpower", "ci", out=tmp_path / "x", config_file=bad)
    wrong = _config(tmp_path, "w.toml", RLPOWER_TINY.replace('"gecko7"', '"gecko99"'))
    with pytest.raises(StudyConfigError, match=r"robots: expected one of .*, got 'gecko99'"):
        run_study("rlpower", "ci", out=tmp_path / "x", config_file=wrong)
    with pytest.raises(StudyConfigError, match="no scale 'huge'"):
        run_study(
            "rlpower",
            "huge",
            out=tmp_path / "x",
            config_file=_config(tmp_path, "ok.toml", RLPOWER_TINY),
        )


def test_a_results_folder_refuses_another_config(tmp_path: Path) -> None:
    config = _config(tmp_path, "rl.toml", RLPOWER_TINY)
    run_study("rlpower", "ci", out=tmp_path / "r", workers=1, max_tasks=1, config_file=config)
    other = _config(
        tmp_path, "rl2.toml", RLPOWER_TINY.replace("seed = 7\nepochs", "seed = 8\nepochs")
    )
    with pytest.raises(StudyConfigError, match="another params"):
        run_study("rlpower", "ci", out=tmp_path / "r", config_file=other)


def test_shipped_configs_parse_at_every_scale() -> None:
    for name in STUDY_NAMES:
        for scale in ("ci", "medium", "paper"):
            params = study_named(name).parse(load_scale(config_path(name), name, scale))
            assert study_named(name).tasks(params)
    paper = parse_rlpower(load_scale(config_path("rlpower"), "rlpower", "paper"))
    assert len(paper.robots) == 12 and paper.runs == 10 and paper.evaluations == 1000
    assert task_seed(1, "a") != task_seed(1, "b") and task_seed(1, "a") == task_seed(1, "a")


def test_cli_study_command(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    config = _config(tmp_path, "rl.toml", RLPOWER_TINY)
    out = tmp_path / "cli"
    args = ["study", "rlpower", "--config", str(config), "--out", str(out), "--workers", "2"]
    assert main([*args, "--max-tasks", "2"]) == 2
    assert main(args) == 0
    captured = capsys.readouterr()
    assert "report" in captured.out and "8/8 (100 %)" in captured.err
    assert "python -m sim study rlpower --scale ci" in (out / "report.md").read_text()
    bad = _config(tmp_path, "bad.toml", "study = 'rlpower'\n[scales")
    assert main(["study", "rlpower", "--config", str(bad), "--out", str(out)]) == 1
    assert "bad.toml" in capsys.readouterr().err
