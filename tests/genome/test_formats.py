"""The format dispatcher: extensions, zoo names, validation as FILE:LINE, atomic writes."""

from __future__ import annotations

import os
import stat
import sys
from pathlib import Path

import pytest

from genome import zoo
from genome.body import Body, Part
from genome.formats import (
    FORMAT_BY_EXTENSION,
    format_genome,
    format_of,
    parse_text,
    read_genome,
    read_zoo,
    write_genome,
)
from genome.formats.common import GenomeFileError
from genome.genome import Genome, RoboGenBrain
from genome.parts import PartType
from genome.validation import Limits
from tests.genome.bodies import brick_ring, chain, leaf, spider9


def error_of(ref: str | Path) -> GenomeFileError:
    with pytest.raises(GenomeFileError) as info:
        read_genome(ref)
    return info.value


def test_extensions_name_the_formats() -> None:
    assert dict(FORMAT_BY_EXTENSION) == {
        ".txt": "txt",
        ".yaml": "yaml",
        ".yml": "yaml",
        ".json": "json",
    }
    assert format_of("a/b/Robot.YML") == "yaml"
    with pytest.raises(GenomeFileError, match=r"robot\.sdf:0: unknown genome file extension"):
        format_of("robot.sdf")
    with pytest.raises(ValueError, match="unknown genome format 'xml'"):
        parse_text("", "xml")


@pytest.mark.parametrize("ext", ["txt", "yaml", "yml", "json"])
def test_write_then_read_every_format(tmp_path: Path, ext: str) -> None:
    genome = Genome(spider9(), None if ext == "txt" else "spider")
    path = tmp_path / f"spider.{ext}"
    write_genome(genome, path)
    again = read_genome(path)
    assert again.body == genome.body and again.name == genome.name
    assert path.read_text() == format_genome(genome, FORMAT_BY_EXTENSION[f".{ext}"])
    assert [p.name for p in tmp_path.iterdir()] == [path.name]  # no temp file left
    assert stat.S_IMODE(path.stat().st_mode) == 0o644


def test_atomic_write_keeps_permissions_and_leaves_old_file_on_failure(tmp_path: Path) -> None:
    path = tmp_path / "g.json"
    write_genome(Genome(spider9()), path)
    os.chmod(path, 0o600)
    before = path.read_text()
    bad = Body(Part("E0", PartType.CORE, 0, None, (), ((9, leaf("F0")),)))
    with pytest.raises(GenomeFileError, match=r"g\.yaml:0: cannot write: .*no slot 9"):
        write_genome(Genome(bad), tmp_path / "g.yaml")
    write_genome(Genome(spider9(), "renamed"), path)
    assert path.read_text() != before and stat.S_IMODE(path.stat().st_mode) == 0o600
    with pytest.raises(GenomeFileError, match="cannot write"):
        write_genome(Genome(spider9()), tmp_path / "missing-dir" / "g.json")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["g.json"]


def test_text_yaml_json_text_conversion_keeps_the_body(tmp_path: Path) -> None:
    start = read_genome("babyC", zoo.ZOO_LIMITS)
    text = format_genome(start, "txt")
    via = parse_text(text, "txt").genome
    via = parse_text(format_genome(via, "yaml"), "yaml").genome
    via = parse_text(format_genome(via, "json"), "json").genome
    assert via.body == start.body
    assert format_genome(via, "txt") == text


def test_zoo_names_and_missing_files(tmp_path: Path) -> None:
    for name in zoo.names():
        genome = read_genome(name, zoo.ZOO_LIMITS)
        assert genome.body == read_zoo(name).body and genome.name == name
    err = error_of("not-a-robot")
    assert err.source == "not-a-robot" and "no zoo robot" in err.message and "spider9" in str(err)
    missing = tmp_path / "nope.txt"
    err = error_of(missing)
    assert str(err) == f"{missing}:0: no such file"
    err = error_of(tmp_path)  # a directory
    assert str(tmp_path) in str(err)


def test_undecodable_bytes_name_file_and_line(tmp_path: Path) -> None:
    path = tmp_path / "bad.txt"
    path.write_bytes(b"0 CoreComponent E0 0\n\t0 FixedBrick F\xff 0\n")
    err = error_of(path)
    assert (err.source, err.line) == (str(path), 2) and "not UTF-8" in err.message
    bom = tmp_path / "bom.json"
    bom.write_bytes(b"\xef\xbb\xbf" + format_genome(Genome(spider9()), "json").encode())
    assert read_genome(bom).body == spider9()


def test_self_intersection_is_reported_at_the_part_line(tmp_path: Path) -> None:
    path = tmp_path / "ring.yaml"
    write_genome(Genome(brick_ring()), path)
    err = error_of(path)
    assert "intersects" in err.message
    part_id = err.message.split(":")[0].removeprefix("part ")
    assert err.line is not None
    assert path.read_text().splitlines()[err.line - 1].strip() == f"id: {part_id}"
    assert read_genome(path, check=False).body == brick_ring()


def test_structural_error_gets_the_line_of_its_part(tmp_path: Path) -> None:
    path = tmp_path / "bar.json"
    bar = Part("B0", PartType.PARAMETRIC_JOINT, 0, None, (0.5, 0.0, 0.0))
    body = Body(
        Part("E0", PartType.CORE, 0, None, (), ((0, chain("I0", PartType.ACTIVE_HINGE, 0, bar)),))
    )
    write_genome(Genome(body), path)
    err = error_of(path)
    assert "length 0.5 m outside" in err.message
    assert err.line is not None and '"0": {' in path.read_text().splitlines()[err.line - 1]
    assert err.line == max(
        i for i, line in enumerate(path.read_text().splitlines(), 1) if '"0": {' in line
    )


def test_too_many_parts_is_a_whole_body_error(tmp_path: Path) -> None:
    tail = leaf("H30", PartType.ACTIVE_HINGE)
    for k in reversed(range(1, 30)):
        tail = chain(f"H{k}", PartType.ACTIVE_HINGE, 0, tail)
    path = tmp_path / "long.json"
    write_genome(Genome(Body(Part("E0", PartType.CORE, 0, None, (), ((0, tail),)))), path)
    err = error_of(path)
    assert str(err) == f"{path}:0: 31 parts, more than the maximum 30"
    assert (
        len(read_genome(path, Limits(max_parts=50, max_outputs=40, servo_channels=40)).body) == 31
    )


def test_hidden_neuron_limit(tmp_path: Path) -> None:
    brain = RoboGenBrain(tuple((f"F{s}", "Sigmoid") for s in range(4)) * 3)
    path = tmp_path / "brainy.json"
    write_genome(Genome(spider9(), robogen_brain=brain), path)
    assert "12 hidden neurons, more than 10" in str(error_of(path))
    assert read_genome(path, Limits(max_hidden=12)).robogen_brain == brain


def test_yaml_without_pyyaml_is_a_clear_error(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setitem(sys.modules, "yaml", None)
    monkeypatch.delitem(sys.modules, "genome.formats.revolve_yaml", raising=False)
    with pytest.raises(GenomeFileError, match=r"r\.yaml:0: YAML genomes need PyYAML"):
        parse_text("body: {}", "yaml", "r.yaml")
    with pytest.raises(ValueError, match="need PyYAML"):
        format_genome(Genome(spider9()), "yaml")
    assert parse_text(format_genome(Genome(spider9()), "json"), "json").genome.body == spider9()
