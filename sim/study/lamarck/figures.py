"""Figure and number helpers shared by the `lamarck` report sections."""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import matplotlib.pyplot as plt
import numpy as np
from scipy import stats

from sim.study.plotting import p_text  # also selects the Agg backend before any figure exists

CM = 100.0  # m/s -> cm/s
REGIME_COLOURS = {"lamarckian": "tab:purple", "darwinian": "tab:orange", "scratch": "tab:grey"}


def figure(rows: int, columns: int, width: float, height: float, share: bool = False) -> Any:
    """A figure and its 2-D grid of axes."""
    fig, axes = plt.subplots(
        rows, columns, figsize=(width, height), squeeze=False, sharex=share, sharey=share
    )
    return fig, axes


def ci95(values: Sequence[float]) -> float:
    """Half-width of the 95 % confidence interval of the mean (t distribution)."""
    array = np.asarray(values, dtype=np.float64)
    if array.size < 2:
        return 0.0
    return float(stats.t.ppf(0.975, array.size - 1) * np.std(array, ddof=1) / math.sqrt(array.size))


def number(value: float | None, digits: int = 3) -> str:
    """A number for a table; '-' for None or NaN."""
    if value is None or not math.isfinite(value):
        return "-"
    return f"{value:.{digits}f}"


def p_cell(value: float | None) -> str:
    """A p value for a table; '-' for None or NaN."""
    if value is None or not math.isfinite(value):
        return "-"
    return p_text(value)


def linear_fit(x: Sequence[float], y: Sequence[float], level: float = 0.9) -> dict[str, Any] | None:
    """Least-squares line, R^2, p of the slope and a prediction band (None if degenerate)."""
    xa, ya = np.asarray(x, dtype=np.float64), np.asarray(y, dtype=np.float64)
    if xa.size < 3 or np.all(xa == xa[0]):
        return None
    fit = stats.linregress(xa, ya)
    grid = np.linspace(float(xa.min()), float(xa.max()), 50)
    line = fit.intercept + fit.slope * grid
    residual = ya - (fit.intercept + fit.slope * xa)
    s = math.sqrt(float(np.sum(residual**2)) / (xa.size - 2))
    sxx = float(np.sum((xa - xa.mean()) ** 2))
    t = float(stats.t.ppf(0.5 + level / 2.0, xa.size - 2))
    half = t * s * np.sqrt(1.0 + 1.0 / xa.size + (grid - xa.mean()) ** 2 / sxx)
    return {
        "slope": float(fit.slope),
        "intercept": float(fit.intercept),
        "r2": float(fit.rvalue**2),
        "p": float(fit.pvalue),
        "grid": grid,
        "line": line,
        "low": line - half,
        "high": line + half,
    }


def scatter_with_fit(ax: Any, x: Sequence[float], y: Sequence[float], colour: str) -> None:
    """Points, the fitted line and its 90 % prediction band."""
    ax.scatter(x, y, s=12, alpha=0.6, color=colour)
    fit = linear_fit(x, y)
    if fit is not None:
        ax.plot(fit["grid"], fit["line"], color="black", linewidth=1)
        ax.fill_between(fit["grid"], fit["low"], fit["high"], color="grey", alpha=0.25)
        ax.set_title(f"R2 = {fit['r2']:.2f}, p = {p_text(fit['p'])}", fontsize=8)
    ax.grid(alpha=0.3)


def density(ax: Any, x: Sequence[float], y: Sequence[float], colour: str) -> None:
    """Kernel density contours of descriptor pairs (x, y in [0, 1]) with the points on top
    (points only when the kernel estimate is degenerate, e.g. all robots alike)."""
    xa, ya = np.asarray(x, dtype=np.float64), np.asarray(y, dtype=np.float64)
    if xa.size >= 4:
        try:
            kde = stats.gaussian_kde(np.vstack([xa, ya]))
            gx, gy = np.meshgrid(np.linspace(0.0, 1.0, 80), np.linspace(0.0, 1.0, 80))
            z = kde(np.vstack([gx.ravel(), gy.ravel()])).reshape(gx.shape)
            cmap = "Purples" if colour == REGIME_COLOURS["lamarckian"] else "Oranges"
            ax.contourf(gx, gy, z, levels=6, cmap=cmap)
        except (np.linalg.LinAlgError, ValueError):
            pass
    ax.scatter(xa, ya, s=8, color="black", alpha=0.6)
    ax.set_xlim(0.0, 1.0)
    ax.set_ylim(0.0, 1.0)
    ax.grid(alpha=0.3)
