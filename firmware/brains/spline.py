"""Cyclic spline brain: one periodic cubic spline per active hinge (thesis §4.2, §5.6 App. C).

Control points. A spline of size n has n free values alpha_0..alpha_{n-1} in [0, 1] at
t_i = i/n, plus the closing point t_n = 1 with alpha_n = alpha_0. Eq. 4.1/5.2 write
t_i = i/(n-1), but then the last free point already sits at t = 1 and the closing point would
either coincide with it (forcing alpha_{n-1} = alpha_0, so only n-1 values are free) or lie
outside [0, 1]. Figure 5.16 ("six control points, five freely defined, the sixth added")
describes n free points plus a closing one, which is t_i = i/n; chapter 8 writes it so, and
the 2016 robot code spaced n+1 points evenly over the period. So: t_i = i/n.

Output. The spline's value r at phase t (scaled to `period_s` seconds) becomes the hinge angle
clamp(2r - 1, -1, 1) * hinge range (FACTS §4). The brain samples the spline once into a cache
(100 samples, as the thesis' "interpolated spline size"), so a tick is a table lookup, with
optional linear interpolation between neighbouring samples.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.interpolate import CubicSpline

from firmware.brains.base import NO_SENSORS, SensorReadings
from firmware.brains.gait_period import DEFAULT_PERIOD_S
from firmware.brains.json_fields import (
    as_float,
    as_float_rows,
    field,
    require_kind,
    require_object,
)
from genome.parts import HINGE_RANGE_RAD

KIND = "spline"
DEFAULT_CACHE_SIZE = 100  # Table 5.3 "interpolated spline-size"


def control_times(size: int) -> NDArray[np.float64]:
    """Times t_0..t_n of a size-n spline: i/n for the free points, then 1 for the closing one."""
    if size < 1:
        raise ValueError(f"spline size: {size} < 1")
    return np.arange(size + 1, dtype=np.float64) / size


@dataclass(frozen=True, eq=False)
class SplinePolicy:
    """Control points (hinges x n, in [0, 1]) of one cyclic spline per hinge, and the period."""

    points: NDArray[np.float64]
    period_s: float = DEFAULT_PERIOD_S

    def __post_init__(self) -> None:
        try:
            points = np.array(self.points, dtype=np.float64)
        except (TypeError, ValueError) as error:
            raise ValueError(f"spline points: not a numeric hinges x n array ({error})") from None
        if points.ndim != 2 or points.shape[0] < 1 or points.shape[1] < 1:
            raise ValueError(
                f"spline points: expected hinges x n with both >= 1, got {points.shape}"
            )
        bad = np.argwhere(~np.isfinite(points) | (points < 0.0) | (points > 1.0))
        if bad.size:
            i, j = (int(k) for k in bad[0])
            raise ValueError(f"spline points[{i}][{j}]: {points[i, j]} outside [0, 1]")
        as_float(self.period_s, "spline period_s", low=0.0, low_open=True)
        points.flags.writeable = False
        object.__setattr__(self, "points", points)
        object.__setattr__(self, "period_s", float(self.period_s))

    @property
    def hinge_count(self) -> int:
        """Number of splines (active hinges)."""
        return int(self.points.shape[0])

    @property
    def size(self) -> int:
        """Number of free control points per spline (n)."""
        return int(self.points.shape[1])

    def spline(self) -> Any:
        """The periodic scipy CubicSpline over phase [0, 1], vector-valued (one value per hinge)."""
        closed = np.concatenate([self.points, self.points[:, :1]], axis=1)
        return CubicSpline(control_times(self.size), closed.T, bc_type="periodic", axis=0)

    def values(self, phase: ArrayLike) -> NDArray[np.float64]:
        """Spline values r (phases x hinges) at the given phases (taken modulo 1), not clamped."""
        wrapped = np.mod(np.asarray(phase, dtype=np.float64), 1.0)
        result: NDArray[np.float64] = np.asarray(self.spline()(wrapped), dtype=np.float64)
        return result

    def sample(self, count: int) -> NDArray[np.float64]:
        """Spline values at the `count` evenly spaced phases j/count (count x hinges)."""
        if count < 1:
            raise ValueError(f"spline sample count: {count} < 1")
        return self.values(np.arange(count, dtype=np.float64) / count)

    def resample(self, size: int) -> SplinePolicy:
        """The same curves re-interpolated onto `size` control points (values clipped to [0, 1])."""
        if size < 1:
            raise ValueError(f"spline size: {size} < 1")
        if size == self.size:
            return self
        points = np.clip(self.sample(size).T, 0.0, 1.0)
        return SplinePolicy(points, self.period_s)

    def to_json(self) -> dict[str, Any]:
        """The brain genome: {"kind": "spline", "period_s": ..., "points": [[...], ...]}."""
        return {"kind": KIND, "period_s": self.period_s, "points": self.points.tolist()}

    @classmethod
    def from_json(cls, data: Any, where: str = "brain") -> SplinePolicy:
        """Parse a spline brain genome; ValueError naming the bad field (brain.points[1][2])."""
        obj = require_object(data, where)
        require_kind(obj, KIND, where)
        period_s = as_float(
            obj.get("period_s", DEFAULT_PERIOD_S), f"{where}.period_s", low=0.0, low_open=True
        )
        points = as_float_rows(field(obj, "points", where), f"{where}.points", 0.0, 1.0)
        return cls(np.array(points, dtype=np.float64), period_s)

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, SplinePolicy):
            return NotImplemented
        return self.period_s == other.period_s and np.array_equal(self.points, other.points)

    def __hash__(self) -> int:
        return hash((self.period_s, self.points.shape, self.points.tobytes()))


def resample_all(policies: Sequence[SplinePolicy], size: int) -> list[SplinePolicy]:
    """`resample(size)` of policies of one shape and period, with a single spline fit."""
    if not policies:
        return []
    first = policies[0]
    if any(p.points.shape != first.points.shape or p.period_s != first.period_s for p in policies):
        raise ValueError("spline resample_all: policies differ in shape or period")
    if size < 1:
        raise ValueError(f"spline size: {size} < 1")
    if size == first.size:
        return list(policies)
    stacked = SplinePolicy(np.concatenate([p.points for p in policies], axis=0), first.period_s)
    points = np.clip(stacked.sample(size).T, 0.0, 1.0)
    hinges = first.hinge_count
    return [
        SplinePolicy(points[i * hinges : (i + 1) * hinges], first.period_s)
        for i in range(len(policies))
    ]


class SplineBrain:
    """Plays a SplinePolicy: hinge angle = clamp(2r - 1, -1, 1) * hinge range, r from a cache."""

    def __init__(
        self,
        policy: SplinePolicy,
        cache_size: int = DEFAULT_CACHE_SIZE,
        interpolate: bool = False,
        hinge_range_rad: float = HINGE_RANGE_RAD,
    ) -> None:
        if isinstance(cache_size, bool) or not isinstance(cache_size, int) or cache_size < 1:
            raise ValueError(f"spline cache_size: expected an integer >= 1, got {cache_size!r}")
        as_float(hinge_range_rad, "spline hinge_range_rad", low=0.0, low_open=True)
        self._policy = policy
        self._cache_size = cache_size
        self._interpolate = interpolate
        self._frequency_hz = 1.0 / policy.period_s
        r = policy.sample(cache_size)
        angles = np.clip(2.0 * r - 1.0, -1.0, 1.0) * hinge_range_rad
        self._angles: NDArray[np.float64] = np.ascontiguousarray(angles)
        # Difference to the next sample (wrapping), for linear interpolation.
        self._slopes: NDArray[np.float64] = np.roll(angles, -1, axis=0) - angles
        self._t0: float | None = None

    @property
    def policy(self) -> SplinePolicy:
        """The policy being played."""
        return self._policy

    @property
    def hinge_count(self) -> int:
        """Number of hinge targets per tick."""
        return self._policy.hinge_count

    @property
    def cache_size(self) -> int:
        """Number of cached samples per period."""
        return self._cache_size

    @property
    def cache(self) -> NDArray[np.float64]:
        """The cached hinge angles (cache_size x hinges, radians), read-only view."""
        view = self._angles.view()
        view.flags.writeable = False
        return view

    def reset(self) -> None:
        """Restart the gait: the next step's time becomes phase 0."""
        self._t0 = None

    def step(
        self, t: float, dt: float, sensors: SensorReadings = NO_SENSORS
    ) -> NDArray[np.float64]:
        """Hinge angles (rad) at time t; phase 0 is the time of the first step after reset()."""
        if self._t0 is None:
            self._t0 = t
        cycles = (t - self._t0) * self._frequency_hz
        position = (cycles - math.floor(cycles)) * self._cache_size
        index = int(position)
        fraction = position - index
        index %= self._cache_size
        if self._interpolate:
            result: NDArray[np.float64] = self._angles[index] + fraction * self._slopes[index]
            return result
        row: NDArray[np.float64] = self._angles[index].copy()
        return row


def time_reversed(genome: dict[str, Any]) -> dict[str, Any]:
    """A spline brain genome played backwards: alpha'_i = alpha_{-i mod n}, so the periodic
    spline through the points (uniform knots) becomes r'(t) = r(1 - t)."""
    policy = SplinePolicy.from_json(genome)
    n = policy.points.shape[1]
    points = policy.points[:, (-np.arange(n)) % n]
    return SplinePolicy(points, policy.period_s).to_json()
