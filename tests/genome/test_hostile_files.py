"""Hostile genome files are refused at FILE:LINE, not expanded or converted (issue: alias
bombs hung `genome check` for minutes; 5000-digit numbers gave a traceback)."""

from __future__ import annotations

from pathlib import Path

import pytest

from genome.cli import main as genome_cli
from genome.formats import read_genome
from genome.formats.common import GenomeFileError

HUGE = "9" * 5000


def alias_bomb() -> str:
    """About 4 KB of YAML whose last alias expands to 9^9 strings, inside a valid genome."""
    lines = ["body:", "  id: C", "  type: Core", "brain:", "  l0: &l0 [x, x, x, x, x, x, x, x, x]"]
    for level in range(1, 10):
        lines.append(f"  l{level}: &l{level} [" + ", ".join([f"*l{level - 1}"] * 9) + "]")
    return "\n".join(lines) + "\n"


@pytest.mark.parametrize(
    ("name", "text", "line", "words"),
    [
        ("bomb.yaml", alias_bomb(), 6, "aliases (*l0) are not allowed"),
        ("int.yaml", f"body:\n  id: C\n  type: Core\n  orientation: {HUGE}\n", 4, "too long"),
        (
            "int.json",
            '{"format": "tol-genome", "version": 1,\n "body": {"id": "C", "type": "Core",\n'
            f' "orientation": {HUGE}}}}}\n',
            3,
            "too long for a number",
        ),
        ("float.json", '{"format": "tol-genome",\n "version": 1.' + HUGE + "}\n", 2, "too long"),
        ("param.txt", f"0 CoreComponent C 0 {HUGE}\n", 1, "too long for a number"),
        ("orientation.txt", f"0 CoreComponent C 0\n\t0 ActiveHinge H {HUGE}\n", 2, "not 0, 1"),
        ("weight.txt", f"0 CoreComponent C 0\n\nC 0 C 1 {HUGE}\n", 3, "too long"),
    ],
)
def test_hostile_files_are_refused_at_their_line(
    tmp_path: Path, name: str, text: str, line: int, words: str
) -> None:
    path = tmp_path / name
    path.write_text(text)
    with pytest.raises(GenomeFileError) as caught:
        read_genome(path)
    assert caught.value.line == line, str(caught.value)
    assert words in caught.value.message, str(caught.value)
    assert len(str(caught.value)) < 200 + len(str(path))  # the number is not echoed in full


def test_genome_check_reports_a_bomb_in_one_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    path = tmp_path / "bomb.yaml"
    path.write_text(alias_bomb())
    assert genome_cli(["check", str(path)]) != 0
    out = capsys.readouterr()
    assert f"{path}:6: not valid YAML: aliases (*l0) are not allowed" in out.out + out.err
