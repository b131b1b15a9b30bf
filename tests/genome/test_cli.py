"""The `python -m genome` commands, run as a user runs them."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from genome.formats import read_genome
from genome.zoo import ZOO_LIMITS

MEASURE_KEYS = {
    "parts",
    "active_hinges",
    "branching",
    "limbs",
    "length_of_limbs",
    "coverage",
    "joints",
    "proportion",
    "symmetry",
    "size",
}


def run(*args: str, cwd: Path | None = None) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "genome", *args],
        capture_output=True,
        text=True,
        cwd=cwd,
        timeout=120,
    )


def test_check_prints_one_line_per_valid_file_and_file_line_for_invalid(tmp_path: Path) -> None:
    bad = tmp_path / "bad.txt"
    bad.write_text("0 CoreComponent E0 0\n\t0 ActiveHinge I0 7\n")
    proc = run("check", "spider9", "gecko7", str(bad))
    assert proc.returncode == 1
    lines = proc.stdout.strip().splitlines()
    assert lines[0].startswith("spider9: ok, 17 parts")
    assert lines[1].startswith("gecko7: ok, 13 parts")
    assert lines[2].startswith(f"{bad}:2: ")
    assert run("check", "spider9").returncode == 0


def test_check_reports_the_line_of_a_self_intersecting_part(tmp_path: Path) -> None:
    ring = tmp_path / "ring.txt"
    ring.write_text(
        "0 CoreComponent E0 0\n"
        "\t0 FixedBrick F0 0\n"
        "\t\t1 FixedBrick F1 0\n"
        "\t\t\t1 FixedBrick F2 0\n"
        "\t\t\t\t1 FixedBrick F3 0\n"
    )
    proc = run("check", str(ring))
    assert proc.returncode == 1
    assert proc.stdout.startswith(f"{ring}:") and "intersect" in proc.stdout


def test_convert_round_trips_through_every_format(tmp_path: Path) -> None:
    for ext in ("yaml", "json", "txt"):
        out = tmp_path / f"babyC.{ext}"
        assert run("convert", "babyC", str(out)).returncode == 0
        assert read_genome(out, ZOO_LIMITS).body == read_genome("babyC").body


def test_measure_json_has_the_descriptors() -> None:
    proc = run("measure", "spider9", "snake5", "--json")
    assert proc.returncode == 0
    rows = [json.loads(line) for line in proc.stdout.splitlines()]
    assert len(rows) == 2
    assert rows[0].keys() >= MEASURE_KEYS
    assert rows[0]["parts"] == 17 and rows[1]["parts"] == 9


def test_distance_prints_an_integer() -> None:
    same = run("distance", "spider9", "spider9")
    assert same.returncode == 0 and same.stdout.strip() == "0"
    other = run("distance", "spider9", "snake9")
    assert int(other.stdout.strip()) > 0


def test_cross_and_random_are_seeded(tmp_path: Path) -> None:
    outs = []
    for k in range(2):
        out = tmp_path / f"child{k}.json"
        proc = run("cross", "listing-spider", "listing-gecko", "--seed", "5", "-o", str(out))
        if proc.returncode != 0:
            pytest.fail(proc.stderr)
        outs.append(out.read_text())
    assert outs[0] == outs[1]
    first = tmp_path / "r1.txt"
    again = tmp_path / "r2.txt"
    assert run("random", "--seed", "3", "-o", str(first)).returncode == 0
    assert run("random", "--seed", "3", "-o", str(again)).returncode == 0
    assert first.read_text() == again.read_text()
    assert run("check", str(first)).returncode == 0


def test_files_are_held_to_table_3_1_unless_flags_say_otherwise(tmp_path: Path) -> None:
    out = tmp_path / "babyC.txt"
    assert run("convert", "babyC", str(out)).returncode == 0
    proc = run("check", str(out))
    assert proc.returncode == 1 and "32 parts, more than the maximum 30" in proc.stdout
    assert run("check", str(out), "--max-parts", "50", "--max-outputs", "16").returncode == 0


def test_missing_file_and_unknown_zoo_name_are_clear_errors(tmp_path: Path) -> None:
    proc = run("check", str(tmp_path / "nope.txt"))
    assert proc.returncode == 1 and "nope.txt" in proc.stdout + proc.stderr
    assert "Traceback" not in proc.stderr
    proc = run("distance", "spider9", "not-a-robot")
    assert proc.returncode == 1 and "not-a-robot" in proc.stderr
    assert "Traceback" not in proc.stderr
