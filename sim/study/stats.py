"""Kruskal-Wallis (scipy) and Dunn's post-hoc test with Bonferroni or Holm correction.

Dunn (1964): rank all observations together (average ranks for ties); for groups i and j
z = (mean rank_i - mean rank_j) / sqrt((N (N + 1) / 12 - T / (12 (N - 1))) (1/n_i + 1/n_j)),
T = sum over tie groups of (t^3 - t); two-sided p = 2 (1 - Phi(|z|)), then corrected for the
m = k (k - 1) / 2 comparisons.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
from scipy import stats

CORRECTIONS = ("bonferroni", "holm", "none")


@dataclass(frozen=True)
class KruskalResult:
    """The H statistic and its p value."""

    statistic: float
    p_value: float


def kruskal_wallis(groups: Mapping[str, Sequence[float]]) -> KruskalResult:
    """Kruskal-Wallis H test over the groups (needs two groups, not all values equal)."""
    samples = [np.asarray(v, dtype=np.float64) for v in groups.values()]
    if len(samples) < 2 or any(s.size == 0 for s in samples):
        raise ValueError("kruskal-wallis: needs at least two non-empty groups")
    pooled = np.concatenate(samples)
    if np.all(pooled == pooled[0]):
        return KruskalResult(0.0, 1.0)
    result = stats.kruskal(*samples)
    return KruskalResult(float(result.statistic), float(result.pvalue))


def _adjust(p_values: list[float], correction: str) -> list[float]:
    m = len(p_values)
    if correction == "none":
        return list(p_values)
    if correction == "bonferroni":
        return [min(1.0, p * m) for p in p_values]
    if correction == "holm":
        order = sorted(range(m), key=lambda i: p_values[i])
        adjusted = [0.0] * m
        running = 0.0
        for rank, i in enumerate(order):
            running = max(running, min(1.0, (m - rank) * p_values[i]))
            adjusted[i] = running
        return adjusted
    raise ValueError(f"dunn correction {correction!r} is not one of {', '.join(CORRECTIONS)}")


def dunn_test(
    groups: Mapping[str, Sequence[float]], correction: str = "bonferroni"
) -> dict[tuple[str, str], float]:
    """Corrected two-sided p values of every pair (a, b), a before b in the groups' order."""
    names = list(groups)
    samples = [np.asarray(groups[n], dtype=np.float64) for n in names]
    if len(samples) < 2 or any(s.size == 0 for s in samples):
        raise ValueError("dunn: needs at least two non-empty groups")
    pooled = np.concatenate(samples)
    n_total = pooled.size
    ranks = stats.rankdata(pooled)
    _, tie_counts = np.unique(pooled, return_counts=True)
    ties = float(np.sum(tie_counts.astype(np.float64) ** 3 - tie_counts))
    variance = n_total * (n_total + 1) / 12.0 - ties / (12.0 * (n_total - 1))
    means: list[float] = []
    start = 0
    for sample in samples:
        means.append(float(np.mean(ranks[start : start + sample.size])))
        start += sample.size
    pairs: list[tuple[str, str]] = []
    raw: list[float] = []
    for i in range(len(names)):
        for j in range(i + 1, len(names)):
            scale = math.sqrt(variance * (1.0 / samples[i].size + 1.0 / samples[j].size))
            z = (means[i] - means[j]) / scale if scale > 0.0 else 0.0
            pairs.append((names[i], names[j]))
            raw.append(float(2.0 * stats.norm.sf(abs(z))))
    return dict(zip(pairs, _adjust(raw, correction), strict=True))
