"""`python -m sim fidelity`: the twin's RL PoWER A next to the thesis's Table 4.3.

The twin runs the ch. 4 suite with the thesis's settings as its simulator ran them (study
`rlpower`, scale `fidelity`: the `revolve` servo, a 5 s cycle, 30 s evaluations, algorithm A;
or the A runs of any finished `rlpower` results folder, `--results DIR`). Per robot: the mean
over runs of the best speed, the thesis's mean best speed, and their ratio. Targets: every
robot within a factor 2 of the thesis, the mean ratio within 0.67-1.5.

§4.6: "for most shapes, smaller bodies tend to move faster. The snake morphology, however does
move faster with larger shapes." A shape's trend is the sign of Spearman's rank correlation
between its robots' part counts and their speeds; the finding holds where most shapes
(spider, gecko, snake) have a negative trend, as Table 4.3's A column does (spider -1, gecko
-0.5, snake +0.5).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass

from scipy import stats

from genome.formats import read_genome
from sim.study.rlpower import thesis_numbers as thesis
from sim.study.tasks import TaskResult

ALGORITHM = "A"
FACTOR = 2.0
MEAN_RATIO_RANGE = (0.67, 1.5)
SHAPES = ("spider", "gecko", "snake")


@dataclass(frozen=True)
class FidelityRow:
    """One robot: the twin's mean best speed over its runs against Table 4.3's."""

    robot: str
    parts: int
    runs: int
    twin_cm_s: float
    thesis_cm_s: float
    ratio: float

    @property
    def within_factor(self) -> bool:
        """Within a factor 2 of the thesis either way."""
        return 1.0 / FACTOR <= self.ratio <= FACTOR


@dataclass(frozen=True)
class ShapeTrend:
    """Spearman's rho between part count and speed within one shape (negative: smaller faster)."""

    shape: str
    twin_rho: float
    thesis_rho: float


@dataclass(frozen=True)
class FidelityReport:
    """The table, its summary and §4.6's finding in the twin and in the thesis."""

    rows: tuple[FidelityRow, ...]
    trends: tuple[ShapeTrend, ...]
    evaluations: int

    @property
    def mean_ratio(self) -> float:
        """The mean of the per-robot ratios."""
        return sum(r.ratio for r in self.rows) / len(self.rows)

    @property
    def all_within_factor(self) -> bool:
        """Every robot within a factor 2."""
        return all(r.within_factor for r in self.rows)

    @property
    def mean_ratio_ok(self) -> bool:
        """The mean ratio within 0.67-1.5."""
        low, high = MEAN_RATIO_RANGE
        return low <= self.mean_ratio <= high

    @property
    def smaller_faster_twin(self) -> bool:
        """§4.6 in the twin: most shapes have a negative size-speed trend."""
        return _most_negative([t.twin_rho for t in self.trends])

    @property
    def smaller_faster_thesis(self) -> bool:
        """§4.6 in Table 4.3."""
        return _most_negative([t.thesis_rho for t in self.trends])

    def to_json(self) -> dict[str, object]:
        """For `--json`."""
        return {
            "evaluations": self.evaluations,
            "rows": [asdict(r) | {"within_factor_2": r.within_factor} for r in self.rows],
            "mean_ratio": round(self.mean_ratio, 3),
            "all_within_factor_2": self.all_within_factor,
            "mean_ratio_within_0.67_1.5": self.mean_ratio_ok,
            "trends": [asdict(t) for t in self.trends],
            "smaller_bodies_faster_twin": self.smaller_faster_twin,
            "smaller_bodies_faster_thesis": self.smaller_faster_thesis,
        }


def _most_negative(rhos: list[float]) -> bool:
    counted = [r for r in rhos if math.isfinite(r)]
    return bool(counted) and sum(r < 0.0 for r in counted) > len(counted) / 2


def _rho(parts: list[int], speeds: list[float]) -> float:
    if len(parts) < 2 or len(set(speeds)) < 2:
        return math.nan
    return float(stats.spearmanr(parts, speeds).statistic)


def fidelity_report(
    robots: Sequence[str], results: Mapping[str, TaskResult], evaluations: int
) -> FidelityReport:
    """The comparison from an rlpower study's results (its algorithm-A tasks)."""
    rows = []
    for robot in robots:
        prefix = f"{robot}/{ALGORITHM}/run"
        bests = [r.summary["best_cm_s"] for tid, r in results.items() if tid.startswith(prefix)]
        if not bests:
            raise ValueError(f"fidelity: no algorithm-{ALGORITHM} run of {robot} in the results")
        if robot not in thesis.TABLE_4_3:
            raise ValueError(f"fidelity: {robot} is not in Table 4.3")
        twin = sum(bests) / len(bests)
        published = thesis.TABLE_4_3[robot][ALGORITHM][0]
        parts = len(read_genome(robot).body)
        rows.append(FidelityRow(robot, parts, len(bests), twin, published, twin / published))
    trends = []
    for shape in SHAPES:
        family = [r for r in rows if r.robot.startswith(shape)]
        sizes = [r.parts for r in family]
        trends.append(
            ShapeTrend(
                shape,
                _rho(sizes, [r.twin_cm_s for r in family]),
                _rho(sizes, [r.thesis_cm_s for r in family]),
            )
        )
    return FidelityReport(tuple(rows), tuple(trends), evaluations)


def fidelity_lines(report: FidelityReport, servo: str, gait_period_s: float) -> list[str]:
    """The printed table."""
    lines = [
        f"RL PoWER {ALGORITHM}, {report.evaluations} evaluations, servo {servo}, "
        f"{gait_period_s:g} s cycle; thesis: Table 4.3 (10 runs, 1000 evaluations)",
        f"{'robot':10s} {'parts':>5s} {'runs':>4s} {'twin cm/s':>9s} {'thesis':>7s} {'ratio':>6s}",
    ]
    for r in report.rows:
        flag = "" if r.within_factor else "  (outside x2)"
        lines.append(
            f"{r.robot:10s} {r.parts:5d} {r.runs:4d} {r.twin_cm_s:9.2f} {r.thesis_cm_s:7.2f} "
            f"{r.ratio:6.2f}{flag}"
        )
    low, high = MEAN_RATIO_RANGE
    lines.append(
        f"mean ratio {report.mean_ratio:.2f} (target {low}-{high}: "
        f"{'met' if report.mean_ratio_ok else 'missed'}); every robot within x{FACTOR:g}: "
        f"{'yes' if report.all_within_factor else 'no'}"
    )
    trend = ", ".join(
        f"{t.shape} {t.twin_rho:+.2f} (thesis {t.thesis_rho:+.2f})" for t in report.trends
    )
    lines.append(f"size-speed rank correlation per shape: {trend}")
    lines.append(
        "§4.6 'smaller bodies tend to move faster': "
        f"{'holds' if report.smaller_faster_twin else 'does not hold'} in the twin, "
        f"{'holds' if report.smaller_faster_thesis else 'does not hold'} in Table 4.3"
    )
    return lines
