"""The numbers of the body-brain swap (§7.3): F, Delta, D and their standard deviations.

F[i, j] = f_ij, body i driven by brain j (the originals on the diagonal).
Delta[i, j] = delta_ij = f_ij - f_ii: body i keeps, its brain is swapped for brain j.
D[j, i] = d_ji = f_ji - f_ii: brain i keeps, its body is swapped for body j; so D is laid out
like F (row = body, column = brain), and column i holds brain i's changes.
sigma_delta_i = sqrt(E_j[(delta_ij - mu_delta_i)^2]) over all N brains j (j = i included, as
in the thesis's mu = 1/N sum_j), the population standard deviation; sigma_d_i likewise over the
bodies of column i. Subtracting f_ii shifts a row (column) by a constant, so sigma_delta_i is
the standard deviation of row i of F and sigma_d_i that of column i.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class SwapMatrices:
    """F, Delta, D and the per-body / per-brain standard deviations of one group."""

    f: FloatArray
    delta: FloatArray
    d: FloatArray
    sigma_delta: FloatArray  # per body i (fixed bodies, brains swapped)
    sigma_d: FloatArray  # per brain i (fixed brains, bodies swapped)

    @property
    def mean_sigma_delta(self) -> float:
        """Table 7.1, "Fixed Bodies (delta)": the mean over bodies of sigma_delta_i."""
        return float(np.mean(self.sigma_delta))

    @property
    def mean_sigma_d(self) -> float:
        """Table 7.1, "Fixed Brains (d)": the mean over brains of sigma_d_i."""
        return float(np.mean(self.sigma_d))

    @property
    def originals(self) -> FloatArray:
        """f_ii."""
        return np.diag(self.f).copy()


def swap_matrices(f: FloatArray) -> SwapMatrices:
    """Delta, D and the standard deviations of a square swap matrix F."""
    f = np.asarray(f, dtype=np.float64)
    if f.ndim != 2 or f.shape[0] != f.shape[1] or f.shape[0] < 1:
        raise ValueError(f"swap matrix: expected a square N x N array, got shape {f.shape}")
    if not np.all(np.isfinite(f)):
        raise ValueError("swap matrix: values must be finite")
    own = np.diag(f)
    delta = f - own[:, None]
    d = f - own[None, :]
    return SwapMatrices(f, delta, d, np.std(delta, axis=1), np.std(d, axis=0))


def valid_sigmas(m: SwapMatrices, valid: NDArray[np.bool_]) -> tuple[float, float]:
    """Table 7.1's two means with invalid pairings left out (each sigma over the valid ones)."""
    if valid.shape != m.f.shape:
        raise ValueError(f"swap matrix: valid mask {valid.shape} does not match F {m.f.shape}")
    keep = valid | np.eye(m.f.shape[0], dtype=bool)
    delta = np.where(keep, m.delta, np.nan)
    d = np.where(keep, m.d, np.nan)
    return float(np.mean(np.nanstd(delta, axis=1))), float(np.mean(np.nanstd(d, axis=0)))


def best_own_counts(f: FloatArray) -> tuple[int, int]:
    """(bodies whose own brain is their best, brains whose own body is their best); ties count."""
    own = np.diag(f)
    return int(np.sum(own >= f.max(axis=1))), int(np.sum(own >= f.max(axis=0)))
