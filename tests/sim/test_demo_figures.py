"""`make docs-check`: the docs' demo figures are written from a run's summary, and checked."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

from sim.demo_figures import (
    BLOCK,
    DOCS,
    ROOT,
    DemoFigures,
    DocsFiguresError,
    demo_arguments,
    rewrite,
    stale_docs,
)

SUMMARY = {
    "parent_names": ["spider", "gecko"],
    "fertile_at_s": {"spider": 939.4, "gecko": 841.2, "child-7ed05d04": None},
    "child_born_s": 942.0,
    "child_moved_m": 0.1234,
    "child_lived_s": 300.0,
}


def test_the_demo_command_is_read_from_the_makefile() -> None:
    args = demo_arguments(ROOT / "Makefile")
    assert "--seed" in args and "--out" not in args


def test_the_sentence_orders_parents_by_fertile_time() -> None:
    sentence = DemoFigures.from_summary(SUMMARY, 2).sentence()
    assert sentence == (
        "With seed 2 the gecko is fertile after 841 s and the spider is fertile after 939 s "
        "of simulated life; the child is born at 942 s and moves 0.12 m in its 300 s."
    )
    none = {**SUMMARY, "fertile_at_s": {"spider": None, "gecko": 841.2}, "child_born_s": None}
    assert (
        DemoFigures.from_summary(none, 2)
        .sentence()
        .endswith("the spider never turns fertile of simulated life; no child is made.")
    )


def test_a_summary_without_the_figures_is_refused() -> None:
    with pytest.raises(DocsFiguresError, match="child_born_s"):
        DemoFigures.from_summary({"parent_names": [], "fertile_at_s": {}}, 2)


def test_every_doc_quotes_the_demo_in_one_block() -> None:
    for doc in DOCS:
        assert len(BLOCK.findall((ROOT / doc).read_text())) == 1, doc
    with pytest.raises(DocsFiguresError, match=r"x\.md"):
        rewrite("no block here", "s", "x.md")


def test_check_finds_stale_figures_and_write_fixes_them(tmp_path: Path) -> None:
    for doc in DOCS:
        (tmp_path / doc).parent.mkdir(parents=True, exist_ok=True)
        shutil.copy(ROOT / doc, tmp_path / doc)
    changed = DemoFigures.from_summary({**SUMMARY, "child_born_s": 1234.0}, 2).sentence()
    assert stale_docs(tmp_path, changed, write=False) == [str(d) for d in DOCS]
    assert stale_docs(tmp_path, changed, write=True) == [str(d) for d in DOCS]
    assert stale_docs(tmp_path, changed, write=False) == []
    assert "born at 1234 s" in (tmp_path / "README.md").read_text()
