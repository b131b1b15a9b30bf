"""The zoo: every benchmark robot reads, is valid, has the size its name says, and round-trips."""

from __future__ import annotations

import itertools
import re
from pathlib import Path

import pytest

from genome import zoo
from genome.body import Body, Part
from genome.formats import read_zoo
from genome.formats.robogen_text import parse_robogen, write_robogen
from genome.parts import PartType
from genome.validation import body_errors

CH4 = [n for n in zoo.names() if not n.startswith("listing-")]
LISTINGS = ["listing-spider", "listing-gecko", "listing-child"]

# Total parts (core + bricks + hinges) of every robot; see genome/zoo/README.md.
PARTS = {
    "spider9": 17,
    "spider13": 25,
    "spider17": 33,
    "gecko7": 13,
    "gecko12": 23,
    "gecko17": 33,
    "snake5": 9,
    "snake7": 13,
    "snake9": 17,
    "babyA": 16,
    "babyB": 21,
    "babyC": 32,
    "listing-spider": 17,
    "listing-gecko": 13,
    "listing-child": 16,
}

# The listings as printed in thesis §5.6 (Listings 5.1-5.3), indentation lost in the text.
THESIS_LISTINGS = {
    "listing-spider": """0 CoreComponent E0 0 BLUE
0 ActiveHinge I0 1 BLUE
0 FixedBrick F0 0 BLUE
0 ActiveHinge I1 0 BLUE
0 FixedBrick F1 0 BLUE
1 ActiveHinge I2 1 BLUE
0 FixedBrick F2 0 BLUE
0 ActiveHinge I3 0 BLUE
0 FixedBrick F3 0 BLUE
2 ActiveHinge I4 0 BLUE
0 FixedBrick F4 0 BLUE
0 ActiveHinge I5 0 BLUE
0 FixedBrick F5 0 BLUE
3 ActiveHinge I6 0 BLUE
0 FixedBrick F6 0 BLUE
0 ActiveHinge I7 0 BLUE
0 FixedBrick F7 0 BLUE""",
    "listing-gecko": """0 CoreComponent E0 0 GREEN
0 ActiveHinge I0 1 GREEN
0 FixedBrick F0 0 GREEN
0 ActiveHinge I1 1 GREEN
0 FixedBrick F1 0 GREEN
1 ActiveHinge I2 1 GREEN
0 FixedBrick F2 0 GREEN
2 ActiveHinge I3 3 GREEN
0 FixedBrick F3 0 GREEN
1 ActiveHinge I4 1 GREEN
0 FixedBrick F4 0 GREEN
3 ActiveHinge I5 3 GREEN
0 FixedBrick F5 0 GREEN""",
    "listing-child": """0 CoreComponent E0 0 WHITE
0 ActiveHinge I0 1 GREEN
0 FixedBrick F0 0 GREEN
0 ActiveHinge I1 1 GREEN
0 FixedBrick F1 0 GREEN
1 ActiveHinge I2 1 GREEN
0 FixedBrick F2 0 GREEN
2 ActiveHinge I3 3 GREEN
0 FixedBrick F3 0 GREEN
1 ActiveHinge I4 3 GREEN
0 FixedBrick F4 0 GREEN
3 ActiveHinge I5 0 GREEN
0 ActiveHinge I6 1 GREEN
0 FixedBrick F5 1 BLUE
0 ActiveHinge I7 1 BLUE
0 FixedBrick F7 0 BLUE""",
}

Shape = tuple[PartType, int, tuple[tuple[int, "Shape"], ...]]


def shape(part: Part) -> Shape:
    """A subtree without ids and colours: types, orientations and slots only."""
    return (part.type, part.orientation, tuple((s, shape(c)) for s, c in part.children))


def test_names_are_exactly_the_files_shipped() -> None:
    shipped = {p.stem for p in Path(zoo.__file__).parent.glob("*.txt")}
    assert set(zoo.names()) == shipped
    assert len(zoo.names()) == 15 and len(CH4) == 12


def test_unknown_name_lists_the_known_ones() -> None:
    with pytest.raises(KeyError, match=r"spider9.*babyC.*listing-child"):
        zoo.path("spider8")


@pytest.mark.parametrize("name", zoo.names())
def test_robot_reads_validates_and_round_trips_byte_stably(name: str) -> None:
    text = zoo.path(name).read_text(encoding="utf-8")
    genome = read_zoo(name)
    assert genome.name == name
    assert body_errors(genome.body, zoo.ZOO_LIMITS) == []
    assert len(genome.body) == PARTS[name]
    assert write_robogen(genome) == text
    assert parse_robogen(write_robogen(genome)).genome.body == genome.body


@pytest.mark.parametrize("name", CH4)
def test_name_counts_core_and_bricks_which_is_hinges_plus_one(name: str) -> None:
    body = read_zoo(name).body
    blocks = body.count(PartType.CORE) + body.count(PartType.FIXED_BRICK)
    number = re.search(r"\d+$", name)
    if number is not None:
        assert blocks == int(number.group())
        assert body.count(PartType.ACTIVE_HINGE) + 1 == int(number.group())
    assert body.count(PartType.ACTIVE_HINGE) <= zoo.ZOO_LIMITS.servo_channels


@pytest.mark.parametrize(
    "name",
    ["spider9", "gecko7", "snake5", "snake7", "snake9", "babyA", "babyB", *LISTINGS],
)
def test_the_smaller_robots_also_meet_table_3_1(name: str) -> None:
    assert body_errors(read_zoo(name).body) == []


@pytest.mark.parametrize("name", LISTINGS)
def test_listings_keep_the_thesis_lines_and_colours_exactly(name: str) -> None:
    lines = zoo.path(name).read_text(encoding="utf-8").splitlines()
    assert [line.lstrip("\t") for line in lines] == THESIS_LISTINGS[name].splitlines()


def test_listing_colours_mark_heredity() -> None:
    child = read_zoo("listing-child").body
    colours = {p.id: p.colour for p in child.parts()}
    assert colours.pop("E0") == "WHITE"
    assert {i for i, c in colours.items() if c == "BLUE"} == {"F5", "I7", "F7"}
    assert set(colours.values()) == {"GREEN", "BLUE"}
    assert {p.colour for p in read_zoo("listing-spider").body.parts()} == {"BLUE"}
    assert {p.colour for p in read_zoo("listing-gecko").body.parts()} == {"GREEN"}


def test_listing_spider_is_the_shape_of_spider9() -> None:
    # Thesis Listing 5.1 and Revolve's spider9 are the same robot up to hip rotations.
    spider = read_zoo("listing-spider").body
    revolve = read_zoo("spider9").body
    assert len(spider) == len(revolve)
    assert spider.count(PartType.ACTIVE_HINGE) == revolve.count(PartType.ACTIVE_HINGE)


def test_families_grow_by_one_segment_per_limb() -> None:
    for family, sizes in (("spider", (9, 13, 17)), ("snake", (5, 7, 9))):
        limbs = [len(read_zoo(f"{family}{n}").body.root.children) for n in sizes]
        assert limbs == ([4, 4, 4] if family == "spider" else [2, 2, 2])
        for small, big in itertools.pairwise(sizes):
            small_root = read_zoo(f"{family}{small}").body.root
            big_root = read_zoo(f"{family}{big}").body.root
            for (_, a), (_, b) in zip(small_root.children, big_root.children, strict=True):
                assert b.size() == a.size() + 2


def replaced(body: Body, path: tuple[int, ...], donor: Part) -> Shape:
    return shape(body.replace_at(path, donor).root)


def test_babies_are_the_crossovers_the_thesis_names() -> None:
    gecko7, spider9 = read_zoo("gecko7").body, read_zoo("spider9").body
    baby_a = read_zoo("babyA").body
    # babyA: gecko7 whose core-slot-0 leg hinge carries a whole spider9 leg.
    # (All four spider9 legs are alike; the front one needs no side-face orientation shift.)
    assert replaced(gecko7, (0, 0), spider9.at((2,))) == shape(baby_a.root)

    spider13, snake7 = read_zoo("spider13").body, read_zoo("snake7").body
    baby_b = read_zoo("babyB").body
    snake_piece = snake7.at((2,)).with_child(0, snake7.at((2, 0)).with_child(0, None))
    # babyB: spider13 with one leg replaced by a snake7 hinge + brick.
    assert replaced(spider13, (3,), snake_piece) == shape(baby_b.root)

    gecko17, baby_c = read_zoo("gecko17").body, read_zoo("babyC").body
    path = (3, 0, 0, 0, 0, 0, 0, 0, 1, 0, 0, 0)  # gecko17 Leg111Joint's child
    assert gecko17.at(path).type is PartType.FIXED_BRICK
    assert baby_c.at(path).type is PartType.ACTIVE_HINGE  # "one more active hinge"
    assert replaced(gecko17, path, baby_c.at(path)) == shape(baby_c.root)
    assert {p.colour for p in baby_c.at(path).walk()} == {"YELLOW"}
