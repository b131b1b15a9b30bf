"""The life run's rules: the thesis's, this run's, and the table that tells them apart."""

from __future__ import annotations

from pathlib import Path

import pytest

from sim.life.cli import rules_of, seed_range
from sim.life.rules import STEERING, THESIS, departures_table, rows
from sim.life.sweep import SeedOutcome, summary_of, table_lines

README = Path(__file__).resolve().parents[3] / "sim" / "README.md"


def test_the_thesis_rules_are_table_5_3() -> None:
    assert THESIS.evaluation_s == 30.0 and THESIS.variant == "B"
    assert THESIS.fitness.form == "speed6" and THESIS.reward_memory == 1.0
    assert not THESIS.operator_rights
    assert all(why == "" for *_, why in rows(THESIS))  # the thesis departs from nothing


def test_every_departure_has_its_reason() -> None:
    departures = {name: why for name, _, _, why in rows(STEERING) if why}
    assert set(departures) == {"navigation", "operator help"}
    assert all(len(why) > 30 for why in departures.values())


def test_sim_readme_shows_todays_table() -> None:
    text = README.read_text()
    for line in departures_table(STEERING):
        assert line in text, line


def test_command_line_overrides_are_departures_too() -> None:
    class Args:
        thesis_settings = True
        eval_seconds = 20.0
        reward_memory = None
        variant = None
        wait_for_mate = None

    rules = rules_of(Args())  # type: ignore[arg-type]
    assert rules.fitness.form == "speed6" and rules.evaluation_s == 20.0
    assert [name for name, *_, why in rows(rules) if why] == ["evaluation"]
    with pytest.raises(ValueError, match="reward_memory"):
        STEERING.replace(reward_memory=0.0)


def test_seed_ranges() -> None:
    assert seed_range("1-3") == [1, 2, 3]
    assert seed_range("1,4-5,9") == [1, 4, 5, 9]
    for bad in ("3-1", "a", "1,1", ""):
        with pytest.raises(Exception, match="seed"):
            seed_range(bad)


def test_the_sweep_table_and_rate(tmp_path: Path) -> None:
    made = {
        "ok": True,
        "child_born_s": 1500.0,
        "fertile_at_s": {"listing-gecko": 900.0, "listing-spider": 1490.0},
        "sim_s": 1800.0,
    }
    missed = {
        "ok": False,
        "failure": "no child within the budget: listing-spider did not reach the LEDs",
        "fertile_at_s": {"listing-gecko": 2000.0, "listing-spider": None},
    }
    outcomes = [
        SeedOutcome(1, made, 0, 60.0, tmp_path / "1.log"),
        SeedOutcome(2, missed, 1, 70.0, tmp_path / "2.log"),
        SeedOutcome(3, None, -9, 5.0, tmp_path / "3.log"),
    ]
    summary = summary_of(outcomes, 80.0, "this run")
    assert summary["children"] == 1 and summary["success_rate"] == pytest.approx(1 / 3)
    assert summary["parents_reaching_the_leds"] == 3
    assert summary["median_time_to_the_leds_s"] == 1490.0
    lines = table_lines(outcomes)
    assert lines[2] == "| 1 | 1500 s | 900 s | 1490 s | - |"
    assert "did not reach the LEDs" in lines[3] and "no summary" in lines[4]
