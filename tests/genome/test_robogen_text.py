"""RoboGen text format: reading, canonical writing, brain section, and every kind of bad input."""

from __future__ import annotations

import math

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from genome.body import Body, Part
from genome.formats.common import GenomeFileError
from genome.formats.robogen_text import parse_robogen, write_robogen
from genome.genome import Genome, RoboGenBrain
from genome.parts import PartType
from genome.validation import body_errors

STARFISH = (
    "0 CoreComponent Core 0\n"
    "\t0 ActiveHinge Hip1 1\n"
    "\t\t0 FixedBrick UpperLeg1 1\n"
    "\t\t\t0 ActiveHinge Knee1 0\n"
    "\t\t\t\t0 FixedBrick LowerLeg1 0\n"
    "\t1 ActiveHinge Hip2 3\n"
    "\t\t0 FixedBrick UpperLeg2 1\n"
    "\t2 ParametricJoint Bar 0 RED 0.05 30 90\n"
    "\t\t0 TouchSensor Touch 0\n"
)

LETTERS = (
    "0 E Core 0\n"
    "\t0 I Hip1 1\n"
    "\t\t0 F UpperLeg1 1\n"
    "\t\t\t0 I Knee1 0\n"
    "\t\t\t\t0 F LowerLeg1 0\n"
    "\t1 I Hip2 3\n"
    "\t\t0 F UpperLeg2 1\n"
    "\t2 B Bar 0 RED 0.05 30 90\n"
    "\t\t0 T Touch 0\n"
)

# RoboGen's layout: body, blank, hidden neurons, blank, weights, blank, params.
BRAIN = (
    "\n"
    "Hip1 Sigmoid\n"
    "\n"
    "Touch 0 Hip1 0 0.5\n"
    "Hip1 1 Knee1 0 -1.25\n"
    "\n"
    "Hip1 0 Oscillator 20 0 1\n"
    "Knee1 0 0.1\n"
)


def parse(text: str) -> Genome:
    return parse_robogen(text, "test.txt").genome


def error_of(text: str) -> GenomeFileError:
    with pytest.raises(GenomeFileError) as info:
        parse_robogen(text, "bad.txt")
    return info.value


def test_reads_the_tree_with_slots_orientations_colours_and_lines() -> None:
    parsed = parse_robogen(STARFISH, "starfish.txt")
    body = parsed.genome.body
    assert len(body) == 9
    assert body.root.type is PartType.CORE
    assert [s for s, _ in body.root.children] == [0, 1, 2]
    assert body.part("Hip2").orientation == 3
    assert body.part("Bar").colour == "RED"
    assert body.part("Hip1").colour is None
    assert parsed.line_of == {
        "Core": 1,
        "Hip1": 2,
        "UpperLeg1": 3,
        "Knee1": 4,
        "LowerLeg1": 5,
        "Hip2": 6,
        "UpperLeg2": 7,
        "Bar": 8,
        "Touch": 9,
    }
    assert parsed.genome.robogen_brain is None
    assert body_errors(body) == []


def test_parametric_joint_params_are_metres_and_degrees_in_the_file_radians_inside() -> None:
    bar = parse(STARFISH).body.part("Bar")
    assert bar.params == (0.05, math.radians(30), math.radians(90))
    assert "\t2 ParametricJoint Bar 0 RED 0.05 30 90\n" in write_robogen(parse(STARFISH))


def test_one_letter_codes_and_long_names_give_equal_bodies() -> None:
    assert parse(LETTERS).body == parse(STARFISH).body


def test_trailing_blanks_crlf_cr_and_bom_are_accepted() -> None:
    messy = "\ufeff" + STARFISH.replace("\n", "  \t\r\n")
    assert parse(messy).body == parse(STARFISH).body
    assert parse(STARFISH.replace("\n", "\r")).body == parse(STARFISH).body
    assert parse("\n\n" + STARFISH + "\n\n\n").body == parse(STARFISH).body


def test_colour_after_params_is_accepted_and_written_before_them() -> None:
    old = STARFISH.replace("Bar 0 RED 0.05 30 90", "Bar 0 0.05 30 90 red")
    assert parse(old).body == parse(STARFISH).body
    assert write_robogen(parse(old)) == write_robogen(parse(STARFISH))


def test_colour_words_and_hex_colours_are_normalised() -> None:
    body = parse("0 CoreComponent E0 0 blue\n\t0 FixedBrick F0 0 #A0B1C2\n").body
    assert body.root.colour == "BLUE"
    assert body.part("F0").colour == "#a0b1c2"


def test_canonical_output_is_byte_stable_and_reads_back_equal() -> None:
    for text in (STARFISH, LETTERS, STARFISH + BRAIN):
        genome = parse(text)
        written = write_robogen(genome)
        assert written.endswith("\n") and "\r" not in written
        assert write_robogen(parse(written)) == written
        assert parse(written) == genome


def test_children_are_written_in_slot_order_with_long_names() -> None:
    shuffled = "0 E E0 0\n\t3 F back 0\n\t0 F left 0\n\t\t2 I right 0\n\t\t1 I leftleft 0\n"
    assert write_robogen(parse(shuffled)) == (
        "0 CoreComponent E0 0\n"
        "\t0 FixedBrick left 0\n"
        "\t\t1 ActiveHinge leftleft 0\n"
        "\t\t2 ActiveHinge right 0\n"
        "\t3 FixedBrick back 0\n"
    )


def test_brain_section_is_read() -> None:
    brain = parse(STARFISH + BRAIN).robogen_brain
    assert brain == RoboGenBrain(
        hidden=(("Hip1", "Sigmoid"),),
        weights=(("Touch", 0, "Hip1", 0, 0.5), ("Hip1", 1, "Knee1", 0, -1.25)),
        params=(("Hip1", 0, "Oscillator", (20.0, 0.0, 1.0)), ("Knee1", 0, None, (0.1,))),
    )
    assert brain.hidden_count() == 1


def test_brain_section_is_written_back_in_robogen_layout() -> None:
    assert write_robogen(parse(STARFISH + BRAIN)) == STARFISH + BRAIN


def test_brain_lines_are_recognised_by_shape_without_the_empty_groups() -> None:
    # RoboGen's own example files leave the hidden and weight groups empty.
    params_only = STARFISH + "\n\n\nHip1 0 Oscillator 0.8 -0.8 1\nKnee1 0 oscillator 0.8 0.2 1\n"
    compact = STARFISH + "\nHip1 0 Oscillator 0.8 -0.8 1\nKnee1 0 Oscillator 0.8 0.2 1\n"
    assert parse(params_only).robogen_brain == parse(compact).robogen_brain
    brain = parse(compact).robogen_brain
    assert brain is not None and brain.params[1] == ("Knee1", 0, "Oscillator", (0.8, 0.2, 1.0))
    assert write_robogen(parse(compact)).endswith(
        "\n\n\n\nHip1 0 Oscillator 0.8 -0.8 1\n" + "Knee1 0 Oscillator 0.8 0.2 1\n"
    )


def test_an_empty_brain_is_not_written() -> None:
    genome = Genome(parse(STARFISH).body, robogen_brain=RoboGenBrain())
    assert write_robogen(genome) == write_robogen(parse(STARFISH))


def test_numbers_are_written_without_exponents() -> None:
    genome = parse(STARFISH + "\nHip1 0 Knee1 0 0.0000001\n")
    assert "Hip1 0 Knee1 0 0.0000001\n" in write_robogen(genome)


def test_validation_errors_can_be_pointed_at_their_line() -> None:
    parsed = parse_robogen(STARFISH.replace("0.05 30 90", "0.5 30 90"), "long.txt")
    (error,) = body_errors(parsed.genome.body)
    assert error.part_id == "Bar" and parsed.line_of[error.part_id] == 8


@pytest.mark.parametrize(
    ("text", "line", "words"),
    [
        ("", 1, "empty"),
        ("\n\t\n  \n", 1, "empty"),
        ("\t0 CoreComponent E0 0\n", 1, "missing root"),
        ("0 FixedBrick F0 0\n", 1, "root must be a CoreComponent"),
        ("1 CoreComponent E0 0\n", 1, "slot must be 0"),
        ("0 E E0 0\n\t0 F F0 0\n0 E E1 0\n", 3, "second root"),
        ("0 E E0 0\n\t0 F F0 0\n\t\t\t0 F F1 0\n", 3, "jumps from 1 to 3"),
        ("0 E E0 0\n\t\t0 F F0 0\n", 2, "jumps from 0 to 2"),
        ("0 E E0 0\n    0 F F0 0\n", 2, "tabs"),
        ("0 E E0 0\n\t 0 F F0 0\n", 2, "tabs"),
        ("0 E E0 0\n\t0 Brick F0 0\n", 2, "unknown part type"),
        ("0 E E0 0\n\t0 J W0 0\n", 2, "ActiveWheel is not built"),
        ("0 E E0 0\n\t0 ActiveWheel W0 0\n", 2, "ActiveWheel is not built"),
        ("0 E E0 0\n\t0 F F0 4\n", 2, "orientation"),
        ("0 E E0 0\n\t0 F F0 -1\n", 2, "orientation"),
        ("0 E E0 0\n\t0 F F0 x\n", 2, "orientation"),
        ("0 E E0 0\n\t0 F F0 0\n\t0 F F1 0\n", 3, "slot 0 of E0 is taken by F0 (line 2)"),
        ("0 E E0 0\n\t4 F F0 0\n", 2, "no slot 4"),
        ("0 E E0 0\n\t0 I I0 0\n\t\t1 F F0 0\n", 3, "ActiveHinge I0 has no slot 1"),
        ("0 E E0 0\n\t0 T T0 0\n\t\t0 F F0 0\n", 3, "slots: none"),
        ("0 E E0 0\n\t0 F E0 0\n", 2, "duplicate part id 'E0' (first on line 1)"),
        ("0 E E0 0\n\t0 F F0 0\n\t\t0 E E1 0\n", 3, "only be the root"),
        ("0 E E0 0\n\tx F F0 0\n", 2, "slot"),
        ("0 E E0 0\n\t0 F F0\n", 2, "expected"),
        ("0 E E0 0\n\t0 B J0 0 0.05 30\n", 2, "takes 3 parameters"),
        ("0 E E0 0\n\t0 B J0 0\n", 2, "takes 3 parameters"),
        ("0 E E0 0\n\t0 F F0 0 0.5\n", 2, "takes no parameters"),
        ("0 E E0 0\n\t0 B J0 0 0.05 3o 0\n", 2, "not a number"),
        ("0 E E0 0\n\t0 B J0 0 0.05 1.2.3 0\n", 2, "not a number"),
        ("0 E E0 0\n\t0 B J0 0 0.05 nan 0\n", 2, "not a finite number"),
        ("0 E E0 0\n\t0 B J0 0 0.05 0 inf\n", 2, "not a finite number"),
        ("0 E E0 0\n\t0 B J0 0 1e999 0 0\n", 2, "not a finite number"),
        ("0 E E0 0\n\t0 F F0 0 BLUE RED\n", 2, "second colour"),
        ("0 E E0 0\n\t0 F F0 0 BL-UE\n", 2, "not a colour"),
        ("0 E E0 0\n\t0 F F0 0\n\n\t0 F F1 0\n", 4, "blank line that ends the body"),
        ("0 E E0 0\n\t0 F F0 0\n\n1 F F1 0\n", 4, "blank line that ends the body"),
        ("0 E E0 0\n\nE0 Blob\n", 3, "unknown neuron type"),
        ("0 E E0 0\n\nX0 Sigmoid\n", 3, "no body part 'X0'"),
        ("0 E E0 0\n\nE0 0 X1 0 0.5\n", 3, "no body part 'X1'"),
        ("0 E E0 0\n\nE0 0 E0 0 heavy\n", 3, "weight"),
        ("0 E E0 0\n\nE0 x 0.5\n", 3, "io id"),
        ("0 E E0 0\n\nE0 0 Oscillator 1 nan 1\n", 3, "not a finite number"),
        ("0 E E0 0\n\nE0 0 E0 0 0.5 7\n", 3, "not a brain line"),
        ("0 E E0 0\n\n\tE0 0 0.5\n", 3, "not indented"),
    ],
)
def test_malformed_input_names_the_line(text: str, line: int, words: str) -> None:
    error = error_of(text)
    assert error.line == line
    assert words in error.message
    assert str(error).startswith(f"bad.txt:{line}: ")


VALID = STARFISH + BRAIN
VALID_LINES = VALID.split("\n")
GARBAGE = st.text(
    alphabet=st.sampled_from([*"\t 0123456789.-+eE#xRED FBIEJN\r\n_nanif", "\u00a0", "٣"]),
    max_size=30,
)


@st.composite
def mutated(draw: st.DrawFn) -> str:
    """A valid file with a few random line edits: delete, duplicate, swap, replace, splice."""
    lines = list(VALID_LINES)
    for _ in range(draw(st.integers(1, 4))):
        i = draw(st.integers(0, len(lines) - 1)) if lines else 0
        op = draw(st.sampled_from(["delete", "duplicate", "swap", "replace", "splice", "tab"]))
        if not lines:
            lines.append(draw(GARBAGE))
        elif op == "delete":
            del lines[i]
        elif op == "duplicate":
            lines.insert(i, lines[i])
        elif op == "swap":
            j = draw(st.integers(0, len(lines) - 1))
            lines[i], lines[j] = lines[j], lines[i]
        elif op == "replace":
            lines[i] = draw(GARBAGE)
        elif op == "splice":
            at = draw(st.integers(0, len(lines[i])))
            lines[i] = lines[i][:at] + draw(GARBAGE) + lines[i][at:]
        else:
            lines[i] = "\t" + lines[i]
    return "\n".join(lines)


def check_only_file_errors(text: str) -> None:
    try:
        genome = parse_robogen(text, "fuzz.txt").genome
    except GenomeFileError as error:
        assert error.line is not None and error.line >= 1
        assert error.line <= text.count("\n") + text.count("\r") + 1
        return
    written = write_robogen(genome)
    assert parse(written).body == genome.body


@settings(max_examples=400, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(mutated())
def test_fuzz_mutated_files_raise_only_genome_file_errors(text: str) -> None:
    check_only_file_errors(text)


@settings(max_examples=200, deadline=None)
@given(st.text(max_size=200))
def test_fuzz_arbitrary_text_raises_only_genome_file_errors(text: str) -> None:
    check_only_file_errors(text)


@settings(max_examples=200, deadline=None)
@given(
    st.floats(0.02, 0.1),
    st.floats(-math.pi / 2, math.pi / 2),
    st.floats(0.0, math.pi),
)
def test_parametric_params_round_trip_byte_stably(length: float, tilt: float, rot: float) -> None:
    bar = Part("Bar", PartType.PARAMETRIC_JOINT, 0, None, (length, tilt, rot))
    genome = Genome(Body(Part("E0", PartType.CORE, 0, None, (), ((0, bar),))))
    written = write_robogen(genome)
    again = parse(written)
    assert write_robogen(again) == written
    got = again.body.part("Bar").params
    assert got[0] == length
    assert math.degrees(abs(got[1] - tilt)) <= 5e-7 and math.degrees(abs(got[2] - rot)) <= 5e-7


def test_writing_rejects_ids_that_cannot_be_read_back() -> None:
    body = Body(Part("E0", PartType.CORE, 0, None, (), ((0, Part("a b", PartType.FIXED_BRICK)),)))
    with pytest.raises(ValueError, match="cannot be written"):
        write_robogen(Genome(body))
