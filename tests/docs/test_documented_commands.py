"""Every command the docs give still exists with the options they give it."""

from __future__ import annotations

import re

from tests.docs.documented_commands import (
    ROOT,
    Command,
    commands,
    documents,
    make_targets,
    problems,
)


def documented() -> list[Command]:
    return [
        command
        for doc in documents()
        for command in commands(str(doc.relative_to(ROOT)), doc.read_text())
    ]


def test_the_docs_give_many_commands() -> None:
    found = documented()
    assert len(found) > 40
    assert {c.package for c in found} == {"genome", "firmware", "arena", "production", "sim"}


def test_every_documented_option_exists() -> None:
    assert [p for command in documented() for p in problems(command)] == []


def test_a_removed_option_is_reported() -> None:
    text = (
        "Run `python -m sim life --seed 2 --no-such-flag` or\n\n```sh\n"
        "python -m arena calibrate floor f.png \\\n  --reference 40:0,0 --gone 3\n```\n"
    )
    found = list(commands("doc.md", text))
    assert [" ".join(c.words[:2]) for c in found] == ["calibrate floor", "life --seed"]
    reported = [p for command in found for p in problems(command)]
    assert len(reported) == 2
    assert "--gone" in reported[0] and "`calibrate floor`" in reported[0]
    assert "--no-such-flag" in reported[1] and "`life`" in reported[1]


def test_every_documented_make_target_exists() -> None:
    makefile = (ROOT / "Makefile").read_text()
    targets = set(re.findall(r"^([a-z][\w-]*):", makefile, re.MULTILINE))
    missing = {
        f"{doc.relative_to(ROOT)}: make {target}"
        for doc in documents()
        for target in make_targets(doc.read_text())
        if target not in targets
    }
    assert missing == set()
