"""Revolve YAML genomes: slot and orientation mapping, colours, round trips, FILE:LINE errors."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from genome.body import Body, Part
from genome.formats.common import GenomeFileError
from genome.formats.revolve_yaml import parse_revolve_yaml, write_revolve_yaml
from genome.genome import Genome, Lineage, RoboGenBrain
from genome.geometry import poses
from genome.parts import PartType
from tests.genome.format_strategies import edited, genomes

# A spider in the shape of Revolve's example files (Core / ActiveHinge / FixedBrick, RGB).
SPIDER = """\
---
id: my_spider
body:
  id          : Core
  type        : Core
  params:
    red: 0.04
    green: 0.26
    blue: 0.72
  children    :
    0:
      id          : FrontJoint
      type        : ActiveHinge
      orientation : 90
      children    :
        1:
          id          : Front
          type        : FixedBrick
          orientation : -90
    1:
      slot        : 0
      id          : BackJoint
      type        : ActiveHinge
      children    :
        1:
          id          : Back
          type        : FixedBrick
    2:
      id          : RightJoint
      type        : ActiveHinge
      params:
        red: 0.98
        green: 0.98
        blue: 0.98
      children    :
        1:
          id          : Right
          type        : FixedBrick
          children:
            2:
              id: RightRight
              type: FixedBrick
            3:
              id: RightLeft
              type: FixedBrick
    3:
      id          : LeftJoint
      type        : ActiveHinge
brain:
  type: cppn-cpg
  controller:
    init_neuron_state: 0.707
"""


def parse(text: str) -> Genome:
    return parse_revolve_yaml(text, "t.yaml").genome


def error_of(text: str) -> GenomeFileError:
    with pytest.raises(GenomeFileError) as info:
        parse_revolve_yaml(text, "t.yaml")
    return info.value


def test_core_slots_map_to_robogen_numbering_and_real_faces() -> None:
    body = parse(SPIDER).body
    core = body.root
    assert {s: c.id for s, c in core.children} == {
        0: "LeftJoint",
        1: "RightJoint",
        2: "FrontJoint",
        3: "BackJoint",
    }
    at = {p.part_id: p.position for p in poses(body)}
    assert at["RightJoint"][0] > 0 and abs(at["RightJoint"][1]) < 1e-9  # +x
    assert at["LeftJoint"][0] < 0  # -x
    assert at["FrontJoint"][1] < 0  # -y
    assert at["BackJoint"][1] > 0  # +y


def test_a_hinge_on_revolve_slot_2_lands_on_core_slot_1() -> None:
    text = (
        "body:\n  id: C\n  type: Core\n  children:\n    2:\n      id: H\n      type: ActiveHinge\n"
    )
    core = parse(text).body.root
    assert [(s, c.id, c.type) for s, c in core.children] == [(1, "H", PartType.ACTIVE_HINGE)]


def test_brick_children_opposite_right_and_left() -> None:
    right = parse(SPIDER).body.part("Right")
    assert {s: c.id for s, c in right.children} == {1: "RightLeft", 2: "RightRight"}
    # Facing +x (away from the core), right is -y and left is +y.
    at = {p.part_id: p.position for p in poses(parse(SPIDER).body)}
    assert at["RightRight"][1] < at["Right"][1] < at["RightLeft"][1]
    hinge = parse(SPIDER).body.part("FrontJoint")
    assert [(s, c.id) for s, c in hinge.children] == [(0, "Front")]


def test_orientation_degrees_colours_and_name() -> None:
    genome = parse(SPIDER)
    assert genome.name == "my_spider"
    assert genome.body.part("FrontJoint").orientation == 1
    assert genome.body.part("Front").orientation == 3  # -90 degrees
    assert genome.body.part("BackJoint").orientation == 0
    assert genome.body.root.colour == "BLUE"  # 0.04 0.26 0.72 is the palette's blue
    assert genome.body.part("RightJoint").colour == "WHITE"
    assert genome.body.part("Back").colour is None
    assert genome.brain == {
        "revolve": {"type": "cppn-cpg", "controller": {"init_neuron_state": 0.707}}
    }
    for degrees, k in ((0, 0), (90, 1), (180, 2), (270, 3), (-90, 3), (-180, 2), (450, 1)):
        text = SPIDER.replace("orientation : 90", f"orientation : {degrees}", 1)
        assert parse(text).body.part("FrontJoint").orientation == k


def test_line_map_points_at_each_part() -> None:
    parsed = parse_revolve_yaml(SPIDER, "t.yaml")
    lines = SPIDER.splitlines()
    for part_id, line in parsed.line_of.items():
        assert lines[line - 1].replace(" ", "").endswith(f"id:{part_id}")
    assert len(parsed.line_of) == 10


def test_written_yaml_reads_back_the_same_and_is_stable() -> None:
    genome = parse(SPIDER)
    text = write_revolve_yaml(genome)
    assert parse(text) == genome
    assert write_revolve_yaml(parse(text)) == text
    assert "red: 0.0392" in text and "orientation: 270" in text


def test_extras_travel_in_the_tol_section() -> None:
    body = parse(SPIDER).body
    genome = Genome(
        body,
        "g",
        {"revolve": {"type": "cpg"}, "splines": [[0.5, 0.25], [1.0]]},
        RoboGenBrain((("Core", "Sigmoid"),), (("Core", 0, "RightJoint", 0, 0.5),), ()),
        Lineage(("a", "b"), 7, ("crossover",), 3),
    )
    text = write_revolve_yaml(genome)
    assert "\nbrain:\n  type: cpg\n" in text and "\ntol:\n" in text
    assert parse(text) == genome


def test_parametric_joint_angles_are_degrees_in_the_file() -> None:
    text = (
        "body:\n  id: C\n  type: Core\n  children:\n    0:\n      id: B\n"
        "      type: ParametricJoint\n      params: {length: 0.04, tilt: 30, rotation: 90}\n"
    )
    bar = parse(text).body.part("B")
    assert bar.params[0] == 0.04
    assert math.isclose(bar.params[1], math.radians(30))
    assert math.isclose(bar.params[2], math.radians(90))
    again = write_revolve_yaml(parse(text))
    assert "tilt: 30.0" in again and "rotation: 90.0" in again
    partial = text.replace("{length: 0.04, tilt: 30, rotation: 90}", "{tilt: 10}")
    assert parse(partial).body.part("B").params == (0.05, math.radians(10), 0.0)


@pytest.mark.parametrize(
    ("text", "line", "words"),
    [
        ("body:\n  id: C\n  type: Core\n  children: [\n", 5, "not valid YAML"),
        ("body: {id: C, type: Core\n", 2, "not valid YAML"),
        ("", 1, "empty"),
        ("id: x\n", 1, "no body"),
        ("body:\n  id: C\n  type: Wheel\n", 3, "unknown part type 'Wheel'"),
        ("body:\n  id: C\n  type: Core\n  colour: red\n", 4, "unknown key 'colour'"),
        ("body:\n  type: Core\n", 2, "needs an id"),
        ("body:\n  id: C\n  type: Core\n  orientation: 45\n", 4, "multiple of 90"),
        ("body:\n  id: C\n  type: Core\n  orientation: east\n", 4, "must be a number"),
        ("body:\n  id: C\n  type: Core\n  children:\n    4:\n      id: H\n", 6, "slot 4"),
        (
            "body:\n  id: C\n  type: Core\n  children:\n    1:\n      id: B\n      type: FixedBrick"
            "\n      children:\n        0:\n          id: X\n          type: FixedBrick\n",
            10,
            "0 is the face toward its parent",
        ),
        (
            "body:\n  id: C\n  type: Core\n  children:\n    1:\n      id: H\n      slot: 2\n"
            "      type: ActiveHinge\n",
            7,
            "slot 2 unsupported",
        ),
        (
            "body:\n  id: C\n  type: Core\n  children:\n    1:\n      id: C\n"
            "      type: ActiveHinge\n",
            6,
            "duplicate part id 'C' (first on line 2)",
        ),
        ("body:\n  id: C\n  id: D\n  type: Core\n", 3, "duplicate key 'id'"),
        ("body:\n  id: C\n  type: Core\n  params: {red: 0.5}\n", 4, "red, green and blue"),
        (
            "body:\n  id: C\n  type: Core\n  params: {red: 2, green: 0, blue: 0}\n",
            4,
            "red 2 outside 0..1",
        ),
        ("body:\n  id: C\n  type: Core\n  params: {length: 0.05}\n", 4, "unknown key 'length'"),
        ("body:\n  id: two words\n  type: Core\n", 2, "white space"),
        ("body:\n  id: C\n  type: Core\nextra: 1\n", 4, "unknown key 'extra'"),
        ("body:\n  id: C\n  type: !!python/object:os.system x\n", 3, "unknown part type"),
        ("body:\n  id: C\n  type: Core\n  orientation: !!python/name:os.system\n", 4, "YAML"),
        ("body:\n  id: C\n  type: Core\nbrain: [1, 2]\n", 4, "brain must be a mapping"),
        ("body:\n  id: C\n  type: Core\ntol: {lineage: {seed: x}}\n", 4, "lineage.seed"),
        ("body:\n  id: C\n  type: Core\n\x00\n", 4, "not YAML text"),
        ("--- 1\n--- 2\n", 2, "not valid YAML"),
    ],
)
def test_errors_name_the_line(text: str, line: int, words: str) -> None:
    err = error_of(text)
    assert err.line == line, str(err)
    assert words in err.message, str(err)
    assert str(err).startswith(f"t.yaml:{line}: ")


def test_aliases_are_refused_at_their_line() -> None:
    text = "body: &a\n  id: C\n  type: Core\n  children:\n    1: *a\n"
    err = error_of(text)
    assert err.line == 5 and "aliases (*a) are not allowed" in err.message
    brain = "body:\n  id: C\n  type: Core\nbrain: &b\n  self: *b\n"
    err = error_of(brain)
    assert err.line == 5 and "aliases (*b) are not allowed" in err.message


def test_writer_refuses_what_revolve_cannot_hold() -> None:
    bad_slot = Body(Part("C", PartType.CORE, 0, None, (), ((5, Part("H", PartType.ACTIVE_HINGE)),)))
    with pytest.raises(ValueError, match="no slot 5"):
        write_revolve_yaml(Genome(bad_slot))
    with pytest.raises(ValueError, match="not JSON data"):
        write_revolve_yaml(Genome(parse(SPIDER).body, brain={"x": {1, 2}}))


@settings(max_examples=150, deadline=None)
@given(genomes())
def test_round_trip_keeps_the_whole_genome(genome: Genome) -> None:
    text = write_revolve_yaml(genome)
    again = parse(text)
    assert again.body == genome.body or _close(again.body, genome.body)
    assert (again.name, again.brain, again.robogen_brain, again.lineage) == (
        genome.name,
        genome.brain,
        genome.robogen_brain,
        genome.lineage,
    )
    assert write_revolve_yaml(again) == text


def _close(a: Body, b: Body) -> bool:
    """Same tree, parameters equal to float precision (degrees in the file)."""
    pa, pb = list(a.parts()), list(b.parts())
    return len(pa) == len(pb) and all(
        (x.id, x.type, x.orientation, x.colour) == (y.id, y.type, y.orientation, y.colour)
        and np.allclose(x.params, y.params, rtol=0, atol=1e-12)
        for x, y in zip(pa, pb, strict=True)
    )


@settings(max_examples=300, deadline=None)
@given(st.data())
def test_random_edits_give_a_genome_or_a_file_error_with_a_line(data: st.DataObject) -> None:
    text = data.draw(edited(SPIDER))
    try:
        parsed = parse_revolve_yaml(text, "t.yaml")
    except GenomeFileError as err:
        assert err.line is not None and err.line >= 1
        assert err.line <= text.count("\n") + 2
    else:
        assert parsed.genome.body.root.id


def test_unicode_line_breaks_in_brain_strings_survive() -> None:
    # Found by hypothesis: NEL, LS and PS came back as spaces when PyYAML wrote unicode.
    from genome.body import Body, Part
    from genome.formats.revolve_yaml import parse_revolve_yaml, write_revolve_yaml
    from genome.genome import Genome
    from genome.parts import PartType

    brain = {"note": "a\x85b\u2028c\u2029d é"}
    genome = Genome(Body(Part("E0", PartType.CORE)), brain=brain)
    again = parse_revolve_yaml(write_revolve_yaml(genome)).genome
    assert again.brain == brain
