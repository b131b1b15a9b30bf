"""Matplotlib on the Agg backend (no display), and Markdown table helpers for the reports."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt


def new_figure(rows: int, columns: int, width: float, height: float) -> tuple[Any, Any]:
    """A figure and its grid of axes (always 2-D)."""
    figure, axes = plt.subplots(
        rows, columns, figsize=(width, height), squeeze=False, sharex=True, sharey=True
    )
    return figure, axes


def save(figure: Any, path: Path) -> None:
    """Write a PNG and free the figure."""
    figure.tight_layout()
    figure.savefig(path, dpi=110)
    plt.close(figure)


def markdown_table(header: Sequence[str], rows: Sequence[Sequence[str]]) -> str:
    """A GitHub-flavoured Markdown table."""
    lines = ["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"]
    lines += ["| " + " | ".join(row) + " |" for row in rows]
    return "\n".join(lines)


def p_text(p: float) -> str:
    """A p value as 3.5e-10 or 0.012."""
    return f"{p:.2e}" if p < 1e-3 else f"{p:.3f}"
