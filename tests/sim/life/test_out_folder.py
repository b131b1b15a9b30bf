"""A new life run into an old run's folder starts afresh: the old arena store is not restored."""

from __future__ import annotations

from pathlib import Path

from sim.life.run import RUN_FOLDERS, LifeOptions, LifeRun


def test_a_new_run_clears_what_the_last_run_made_and_nothing_else(tmp_path: Path) -> None:
    for name in RUN_FOLDERS:
        (tmp_path / name / "data").mkdir(parents=True)
        (tmp_path / name / "data" / "arena.sqlite3").write_text("an old run's store")
    (tmp_path / "notes.txt").write_text("the user's")
    said: list[str] = []
    LifeRun(LifeOptions(out=tmp_path), say=said.append)._clear_previous_run()
    assert not any((tmp_path / name).exists() for name in RUN_FOLDERS)
    assert (tmp_path / "notes.txt").read_text() == "the user's"
    assert said == [f"{tmp_path.resolve()}: cleared the previous run's {', '.join(RUN_FOLDERS)}"]
