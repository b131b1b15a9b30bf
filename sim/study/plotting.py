"""Matplotlib on the Agg backend (no display) for the reports' figures, and p values as text."""

from __future__ import annotations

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


def p_text(p: float) -> str:
    """A p value as 3.5e-10 or 0.012."""
    return f"{p:.2e}" if p < 1e-3 else f"{p:.3f}"
