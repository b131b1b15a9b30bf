"""The commands the docs tell people to type, and whether each still exists as written.

A command is `python -m PKG ...` or `tol-PKG ...` in a fenced block (lines joined at `\\`)
or an inline code span. Its sub-commands are followed through argparse's own `--help`
(the `{a,b,c}` choices of each level); every option it is written with must appear in
that level's help. `make TARGET` must be a Makefile target.
"""

from __future__ import annotations

import contextlib
import importlib
import io
import re
import shlex
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass
from functools import cache
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
PACKAGES = ("genome", "firmware", "arena", "production", "sim")
FENCE = re.compile(r"^```[^\n]*\n(.*?)^```", re.MULTILINE | re.DOTALL)
SPAN = re.compile(r"(?<!`)`([^`]+)`(?!`)")
INVOCATION = re.compile(
    r"(?:python3? -m |(?<![\w-])tol-)(" + "|".join(PACKAGES) + r")(?=\s|$)(.*)", re.DOTALL
)
MAKE = re.compile(r"^make ([a-z][\w-]*)")
SEPARATORS = re.compile(r"\s(?:\||;|&&|>|2>|#).*", re.DOTALL)
OPTION = re.compile(r"(?<![\w-])(--?[a-zA-Z][\w-]*)")
CHOICES = re.compile(r"\{([\w,-]+)\}")


@dataclass(frozen=True)
class Command:
    """A documented command: the doc, the package and the words after it."""

    doc: str
    package: str
    words: tuple[str, ...]

    def __str__(self) -> str:
        return f"{self.doc}: {self.package} {' '.join(self.words)}"


def snippets(text: str) -> Iterator[str]:
    """Every fenced block's logical lines and every inline code span of a markdown text."""
    for block in FENCE.finditer(text):
        yield from block.group(1).replace("\\\n", " ").splitlines()
    outside = FENCE.sub("", text)
    for span in SPAN.finditer(outside):
        yield span.group(1).replace("\n", " ")


def commands(doc: str, text: str) -> Iterator[Command]:
    """The package commands written in a doc."""
    for snippet in snippets(text):
        for found in INVOCATION.finditer(snippet):
            rest = SEPARATORS.sub("", " " + found.group(2))
            try:
                words = shlex.split(rest, comments=False)
            except ValueError:
                words = rest.split()
            yield Command(doc, found.group(1), tuple(words))


def make_targets(text: str) -> Iterator[str]:
    """The `make TARGET` commands of a doc's code."""
    for snippet in snippets(text):
        found = MAKE.match(snippet.strip())
        if found:
            yield found.group(1)


@cache
def help_text(package: str, path: tuple[str, ...]) -> str:
    """`PKG PATH... --help` as argparse prints it (in-process, through the package's main)."""
    main: Callable[[Sequence[str]], int] = importlib.import_module(f"{package}.cli").main
    out = io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.suppress(SystemExit):
        main([*path, "--help"])
    return out.getvalue()


def choices(help_: str) -> set[str]:
    """The sub-commands a help text offers (its usage line's `{a,b,c}`)."""
    usage = help_.split("\n\n", 1)[0]
    found = CHOICES.search(usage)
    return set(found.group(1).split(",")) if found else set()


def options(help_: str) -> set[str]:
    return set(OPTION.findall(help_))


def problems(command: Command) -> list[str]:
    """What in a documented command no longer exists ([] when all of it does)."""
    path: list[str] = []
    written: list[str] = []
    descending = True
    for word in command.words:
        bare = word.strip("[]").split("=", 1)[0]
        if bare.startswith("-"):
            descending = False
            written.append(bare)
        elif descending and bare in choices(help_text(command.package, tuple(path))):
            path.append(bare)
        else:
            descending = False
    here = help_text(command.package, tuple(path))
    if not here:
        return [f"{command}: `{' '.join(path)} --help` printed nothing"]
    known = options(here)
    # A sub-command the doc writes as a word like NAME (`sim study NAME --scale`): an option
    # of any of the real sub-commands counts.
    for sub in choices(here):
        known |= options(help_text(command.package, (*path, sub)))
    return [f"{command}: no option {o} in `{' '.join(path)}`" for o in written if o not in known]


def documents() -> list[Path]:
    return [ROOT / "README.md", *sorted(ROOT.glob("*/README.md")), *sorted(ROOT.glob("docs/*.md"))]
