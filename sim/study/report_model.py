"""A study report's content as blocks (sections, paragraphs, tables, figures), rendered once
to Markdown.

A report builds its `Report` from results and writes it; the blocks say what the content
is, `markdown` alone says how it looks (a heading or block, then a blank line).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path


@dataclass(frozen=True)
class Paragraph:
    """A paragraph of Markdown text ("" gives an empty line)."""

    text: str


@dataclass(frozen=True)
class Table:
    """A table: a header and rows of cell text."""

    header: tuple[str, ...]
    rows: tuple[tuple[str, ...], ...]

    @classmethod
    def of(cls, header: Sequence[str], rows: Sequence[Sequence[str]]) -> Table:
        """A table from any sequences of text."""
        return cls(tuple(header), tuple(tuple(row) for row in rows))


@dataclass(frozen=True)
class Figure:
    """A PNG next to report.md."""

    caption: str
    file: str


@dataclass(frozen=True)
class Code:
    """Preformatted lines (a program's output)."""

    lines: tuple[str, ...]


@dataclass(frozen=True)
class Bullets:
    """A bulleted list."""

    items: tuple[str, ...]


@dataclass(frozen=True)
class Section:
    """A titled part of a report and its blocks."""

    title: str
    blocks: tuple[Block, ...] = ()


Block = Paragraph | Table | Figure | Code | Bullets | Section


@dataclass(frozen=True)
class Report:
    """A whole report: its title and blocks."""

    title: str
    blocks: tuple[Block, ...]

    def markdown(self) -> str:
        """The report as Markdown."""
        return "\n".join([f"# {self.title}", "", *markdown_lines(self.blocks)])

    def write(self, out: Path) -> Path:
        """`out`/report.md."""
        path = out / "report.md"
        path.write_text(self.markdown(), encoding="utf-8")
        return path


def markdown_table(header: Sequence[str], rows: Sequence[Sequence[str]]) -> str:
    """A GitHub-flavoured Markdown table."""
    lines = ["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"]
    lines += ["| " + " | ".join(row) + " |" for row in rows]
    return "\n".join(lines)


def markdown_lines(blocks: Sequence[Block], level: int = 2) -> list[str]:
    """The lines of `blocks`, each followed by an empty line; sections at heading `level`."""
    lines: list[str] = []
    for block in blocks:
        if isinstance(block, Section):
            lines += [f"{'#' * level} {block.title}", ""]
            lines += markdown_lines(block.blocks, level + 1)
            continue
        if isinstance(block, Paragraph):
            lines.append(block.text)
        elif isinstance(block, Table):
            lines.append(markdown_table(block.header, block.rows))
        elif isinstance(block, Figure):
            lines.append(f"![{block.caption}]({block.file})")
        elif isinstance(block, Code):
            lines += ["```", *block.lines, "```"]
        else:
            lines += [f"- {item}" for item in block.items]
        lines.append("")
    return lines
