"""Canonical JSON genomes: lossless, byte-stable, versioned, FILE:LINE errors."""

from __future__ import annotations

import json
import math

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from genome.body import Body, Part
from genome.formats.canonical_json import parse_json, write_json
from genome.formats.common import GenomeFileError
from genome.genome import Genome, Lineage, RoboGenBrain
from genome.parts import PartType
from tests.genome.format_strategies import edited, genomes


def sample() -> Genome:
    bar = Part("B0", PartType.PARAMETRIC_JOINT, 2, "#00ff00", (0.04, math.radians(30), 0.5))
    hinge = Part("I0", PartType.ACTIVE_HINGE, 1, "BLUE", (), ((0, bar),))
    brick = Part("F0", PartType.FIXED_BRICK, 0, None, (), ((1, Part("F1", PartType.FIXED_BRICK)),))
    core = Part("E0", PartType.CORE, 0, "RED", (), ((0, hinge), (2, brick)))
    return Genome(
        Body(core),
        "sample",
        {"splines": [[0.5, 0.75, 0.25]], "kind": "rlpower"},
        RoboGenBrain(
            (("E0", "Sigmoid"),),
            (("E0", 0, "I0", 0, 0.25),),
            (("I0", 0, "Oscillator", (1.0, 0.5, 2.0)), ("E0", 1, None, (0.1,))),
        ),
        Lineage(("mum", "dad"), 42, ("crossover", "mutate"), 2),
    )


TEXT = write_json(sample())


def error_of(text: str) -> GenomeFileError:
    with pytest.raises(GenomeFileError) as info:
        parse_json(text, "g.json")
    return info.value


def line_with(text: str, needle: str) -> int:
    return next(i for i, line in enumerate(text.splitlines(), 1) if needle in line)


def test_layout_is_canonical() -> None:
    data = json.loads(TEXT)
    assert (data["format"], data["version"], data["name"]) == ("tol-genome", 1, "sample")
    assert set(data) == {"format", "version", "name", "body", "brain", "robogen_brain", "lineage"}
    bar = data["body"]["children"]["0"]["children"]["0"]
    assert bar == {
        "id": "B0",
        "type": "ParametricJoint",
        "orientation": 2,
        "colour": "#00ff00",
        "params": {"length": 0.04, "tilt": math.radians(30), "rotation": 0.5},
        "children": {},
    }
    assert data["lineage"] == {
        "parents": ["mum", "dad"],
        "seed": 42,
        "operations": ["crossover", "mutate"],
        "generation": 2,
    }
    assert TEXT.endswith("}\n") and "\r" not in TEXT and '\n  "body": {\n' in TEXT
    assert json.dumps(data, sort_keys=True, indent=2) + "\n" == TEXT


def test_round_trip_and_byte_stability() -> None:
    parsed = parse_json(TEXT, "g.json")
    assert parsed.genome == sample()
    assert write_json(parsed.genome) == TEXT
    assert parsed.line_of["F1"] == line_with(TEXT, '"1": {')


def test_optional_fields_may_be_left_out() -> None:
    text = '{"format": "tol-genome", "version": 1, "body": {"id": "E", "type": "CoreComponent"}}'
    genome = parse_json(text).genome
    assert genome == Genome(Body(Part("E", PartType.CORE)))
    assert '"name": null' in write_json(genome) and '"brain"' not in write_json(genome)


@pytest.mark.parametrize(
    ("edit", "where", "words"),
    [
        (('"version": 1', '"version": 2'), None, "unsupported tol-genome version 2"),
        (('"version": 1', '"version": true'), None, "version True"),
        (('"format": "tol-genome"', '"format": "other"'), None, "not a tol-genome file"),
        (('"name": "sample"', '"name": "sample", "zz": 1, "aa": 2'), None, "'aa', 'zz'"),
        (('"id": "F1"', '"id": "F1", "mass": 3'), "F1", "unknown key in part: 'mass'"),
        (('"id": "F1"', '"id": "E0"'), "F1", "duplicate part id 'E0'"),
        (('"id": "F1"', '"id": "F 1"'), "F1", "white space"),
        (('"type": "FixedBrick"', '"type": "F"'), "F1", "unknown part type 'F'"),
        (('"orientation": 1', '"orientation": 4'), "I0", "orientation 4 not in 0-3"),
        (('"colour": "BLUE"', '"colour": "blue!"'), "I0", "not a colour"),
        (('"length": 0.04', '"length": NaN'), "B0", "finite number"),
        (('"length": 0.04', '"size": 0.04'), "B0", "params are length, tilt, rotation"),
        (('"1": {', '"7": {'), "F1", "FixedBrick has no slot '7'"),
        (('"generation": 2', '"generation": -1'), '"lineage": {', "lineage.generation"),
        (('"seed": 42', '"seed": 4.2'), '"lineage": {', "lineage.seed"),
        (('"kind": "rlpower"', '"kind": Infinity'), '"brain": {', "not a finite number"),
        (('"E0",\n        0,', '"E0",\n        "0",'), '"robogen_brain": {', "weights[0]"),
        (('"id": "F1"', '"id": "F1", "id": "F2"'), "F1", "duplicate key 'id'"),
    ],
)
def test_semantic_errors_name_the_line(
    edit: tuple[str, str], where: str | None, words: str
) -> None:
    old, new = edit
    assert old in TEXT
    err = error_of(TEXT.replace(old, new, 1))
    assert words in err.message, str(err)
    if where is None:
        expected = 1
    elif where.startswith('"'):
        expected = line_with(TEXT, where)
    else:
        expected = parse_json(TEXT).line_of[where]
    assert err.line == expected, str(err)


def test_decode_errors_give_the_json_line() -> None:
    lines = TEXT.splitlines()
    lines[6] = lines[6] + ","
    err = error_of("\n".join(lines))
    assert err.message.startswith("not valid JSON") and err.line is not None and err.line >= 7
    assert error_of("").line == 1
    assert "one JSON object" in error_of("[1, 2]\n").message
    assert "nested too deeply" in error_of("[" * 100_000 + "]" * 100_000).message


def test_deep_bodies_are_refused_cleanly() -> None:
    part = Part("x0", PartType.ACTIVE_HINGE)
    for k in range(1, 400):
        part = Part(f"x{k}", PartType.ACTIVE_HINGE, 0, None, (), ((0, part),))
    text = write_json(Genome(Body(Part("E", PartType.CORE, 0, None, (), ((0, part),)))))
    assert "nested deeper" in error_of(text).message


def test_writer_refuses_non_json_brains() -> None:
    with pytest.raises(ValueError, match=r"brain\.w: nan is not a finite number"):
        write_json(Genome(sample().body, brain={"w": float("nan")}))
    with pytest.raises(ValueError, match="tuple"):
        write_json(Genome(sample().body, brain={"w": (1, 2)}))


@settings(max_examples=150, deadline=None)
@given(genomes())
def test_any_genome_round_trips_byte_for_byte(genome: Genome) -> None:
    text = write_json(genome)
    again = parse_json(text, "g.json")
    assert again.genome == genome
    assert write_json(again.genome) == text
    assert set(again.line_of) == {p.id for p in genome.body.parts()}


@settings(max_examples=300, deadline=None)
@given(st.data())
def test_random_edits_give_a_genome_or_a_file_error_with_a_line(data: st.DataObject) -> None:
    text = data.draw(edited(TEXT))
    try:
        parsed = parse_json(text, "g.json")
    except GenomeFileError as err:
        assert err.line is not None and 1 <= err.line <= text.count("\n") + 1
    else:
        assert parsed.genome.body.root.id
