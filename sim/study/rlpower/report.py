"""The `rlpower` report: Tables 4.3, 4.1, 4.5, 4.6 and Figures 4.2, 4.3, next to the thesis's."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from sim.study.plotting import BAND, mean_band, new_figure, p_text, run_mean, save
from sim.study.report_model import (
    Block,
    Bullets,
    Code,
    Figure,
    Paragraph,
    Report,
    Section,
    Table,
)
from sim.study.rlpower import thesis_numbers as thesis
from sim.study.rlpower.fidelity import fidelity_lines, fidelity_report
from sim.study.rlpower.params import RLPowerParams
from sim.study.stats import dunn_test, friedman, kruskal_wallis, mean_sd, paired_signed_ranks
from sim.study.tasks import TaskResult, compute_text

ALPHA = 0.05
SHAPES = (("spider", "spider"), ("gecko", "gecko"), ("snake", "snake"), ("baby", "baby"))


def _curves(
    params: RLPowerParams, results: dict[str, TaskResult], key: str
) -> dict[tuple[str, str], np.ndarray]:
    """A per-evaluation value, one row per run, per (robot, algorithm); NaN past a blow-up."""
    curves: dict[tuple[str, str], np.ndarray] = {}
    n = params.evaluations
    for robot in params.robots:
        for algorithm in params.algorithms:
            rows = []
            for run in range(params.runs):
                result = results[f"{robot}/{algorithm}/run{run}"]
                row = np.full(n, np.nan)
                values = [r[key] for r in result.records]
                row[: len(values)] = values
                rows.append(row)
            curves[(robot, algorithm)] = np.array(rows)
    return curves


def _grid_figure(
    params: RLPowerParams,
    series: dict[tuple[str, str], np.ndarray],
    x: np.ndarray,
    ylabel: str,
    xlabel: str,
    path: Path,
) -> None:
    shapes = [(label, [r for r in params.robots if r.startswith(p)]) for label, p in SHAPES]
    shapes = [(label, robots) for label, robots in shapes if robots]
    algorithms = params.algorithms
    figure, axes = new_figure(
        len(shapes), len(algorithms), 3.0 * len(algorithms), 2.4 * len(shapes)
    )
    for i, (label, robots) in enumerate(shapes):
        for j, algorithm in enumerate(algorithms):
            ax = axes[i][j]
            for robot in robots:
                mean_band(ax, x, series[(robot, algorithm)], label=robot)
            if i == 0:
                ax.set_title(f"Algorithm {algorithm}")
            if j == 0:
                ax.set_ylabel(f"{label}\n{ylabel}")
                ax.legend(fontsize=7)
            if i == len(shapes) - 1:
                ax.set_xlabel(xlabel)
            ax.grid(alpha=0.3)
    save(figure, path)


def epoch_diversity(
    params: RLPowerParams, results: dict[str, TaskResult]
) -> dict[tuple[str, str], np.ndarray]:
    """Mean control-point diversity M per epoch (equal slices of the run), one row per run."""
    curves = _curves(params, results, "diversity")
    slices = np.array_split(np.arange(params.evaluations), params.epochs)
    return {k: np.stack([run_mean(v[:, s].T) for s in slices], axis=1) for k, v in curves.items()}


@dataclass(frozen=True)
class _Bests:
    """Every run's best speed and evaluations to it, by (robot, algorithm); blown-up runs."""

    best: dict[tuple[str, str], list[float]]
    reach: dict[tuple[str, str], list[float]]
    broken: list[str]

    @classmethod
    def of(cls, params: RLPowerParams, results: dict[str, TaskResult]) -> _Bests:
        bests = cls({}, {}, [])
        for robot in params.robots:
            for algorithm in params.algorithms:
                for run in range(params.runs):
                    summary = results[f"{robot}/{algorithm}/run{run}"].summary
                    bests.best.setdefault((robot, algorithm), []).append(summary["best_cm_s"])
                    bests.reach.setdefault((robot, algorithm), []).append(
                        summary["evaluations_to_max"]
                    )
                    if summary["error"]:
                        bests.broken.append(f"{robot}/{algorithm}/run{run}: {summary['error']}")
        return bests


def _table_4_3(params: RLPowerParams, best: dict[tuple[str, str], list[float]]) -> Section:
    algorithms = params.algorithms
    header = (
        ["robot"] + [f"{a} mean (sd)" for a in algorithms] + [f"thesis {a}" for a in algorithms]
    )
    rows = []
    for robot in params.robots:
        row = [robot]
        means = {a: mean_sd(best[(robot, a)]) for a in algorithms}
        top = max(means, key=lambda a: means[a][0])
        for a in algorithms:
            cell = f"{means[a][0]:.2f} ({means[a][1]:.2f})"
            row.append(f"**{cell}**" if a == top else cell)
        for a in algorithms:
            published = thesis.TABLE_4_3.get(robot, {}).get(a)
            row.append(f"{published[0]:.2f}" if published else "-")
        rows.append(row)
    title = "Mean best speed (cm/s) and standard deviation (Table 4.3)"
    return Section(title, (Table.of(header, rows),))


def _table_4_1(params: RLPowerParams, best: dict[tuple[str, str], list[float]]) -> Section:
    others = [a for a in params.algorithms if a != "A"]
    rows = []
    improvements: dict[str, list[float]] = {a: [] for a in others}
    for robot in params.robots:
        base = float(np.mean(best[(robot, "A")]))
        row = [robot]
        for a in others:
            value = 100.0 * (float(np.mean(best[(robot, a)])) - base) / base if base else 0.0
            improvements[a].append(value)
            row.append(f"{value:+.1f}")
        rows.append(row)
    rows.append(["**average**"] + [f"**{np.mean(improvements[a]):+.1f}**" for a in others])
    rows.append(
        ["thesis average"]
        + [
            f"{thesis.TABLE_4_1_AVERAGE[a]:+.1f}" if a in thesis.TABLE_4_1_AVERAGE else "-"
            for a in others
        ]
    )
    title = "Improvement of the mean best speed over A, % (Table 4.1)"
    return Section(title, (Table.of(["robot", *others], rows),))


def _table_4_6(params: RLPowerParams, best: dict[tuple[str, str], list[float]]) -> Section:
    robots, algorithms = params.robots, params.algorithms
    groups = {a: [v for r in robots for v in best[(r, a)]] for a in algorithms}
    kw = kruskal_wallis(groups)
    dunn = dunn_test(groups, params.correction)
    text = (
        f"Best speeds of all runs of all robots per algorithm ({len(robots) * params.runs} each): "
        f"Kruskal-Wallis H = {kw.statistic:.2f}, p = {p_text(kw.p_value)} "
        f"(thesis: p = {p_text(thesis.KRUSKAL_P)}). Dunn's test, {params.correction}-"
        "corrected p values (thesis values in brackets):"
    )
    rows = []
    for i, a in enumerate(algorithms[:-1]):
        row = [f"Alg. {a}"]
        for b in algorithms[1:]:
            if algorithms.index(b) <= i:
                row.append("")
                continue
            p_pub = thesis.TABLE_4_6.get((a, b))
            extra = f" ({p_text(p_pub)})" if p_pub is not None else ""
            row.append(p_text(dunn[(a, b)]) + extra)
        rows.append(row)
    table = Table.of(["", *(f"Alg. {b}" for b in algorithms[1:])], rows)
    return Section("Kruskal-Wallis and Dunn's test (Table 4.6)", (Paragraph(text), table))


def _design_tests(params: RLPowerParams, best: dict[tuple[str, str], list[float]]) -> Section:
    """Friedman over robots and paired signed-rank tests on the common-random-number pairs."""
    robots, algorithms = params.robots, params.algorithms
    blocks = [[float(np.mean(best[(robot, a)])) for a in algorithms] for robot in robots]
    fried = friedman(blocks)
    # One pair per robot and run: the algorithms of a run share its seed (same initial
    # policy and noise stream).
    paired = {a: [v for r in robots for v in best[(r, a)]] for a in algorithms}
    tests = paired_signed_ranks(paired, params.correction)
    text = (
        "The thesis pooled all runs of all robots per algorithm (Kruskal-Wallis above), but "
        "the runs are blocked by robot and, here, paired by seed. Friedman's test over the "
        f"{len(robots)} robots (each robot's mean best speed per algorithm): "
        f"chi-square = {fried.statistic:.2f}, p = {p_text(fried.p_value)}. Wilcoxon's "
        f"signed-rank test on the {len(robots) * params.runs} (robot, run) pairs, "
        f"{params.correction}-corrected, and the median of the differences (cm/s):"
    )
    rows = []
    for (a, b), test in tests.items():
        differences = np.subtract(paired[b], paired[a])
        rows.append([f"{a} vs {b}", f"{float(np.median(differences)):+.3f}", p_text(test.p_value)])
    content: list[Block] = [
        Paragraph(text),
        Table.of(["pair", "median (second - first)", "p"], rows),
    ]
    if "A" in algorithms and "D" in algorithms:
        test = tests[("A", "D")]
        better = float(np.median(np.subtract(paired["D"], paired["A"]))) > 0.0
        verdict = "D beats A" if test.p_value < ALPHA and better else "no significant D > A"
        content.append(
            Paragraph(
                f"Verdict on ch. 4's headline (D, both extensions, beats the original A): "
                f"**{verdict}** (paired p = {p_text(test.p_value)}, alpha = {ALPHA})."
            )
        )
    return Section("Tests that respect the design", tuple(content))


def _mean_sd_cell(values: list[float], digits: int = 1) -> str:
    mean, sd = mean_sd(values)
    return f"{mean:.{digits}f} ({sd:.{digits}f})"


def _plausibility_section(params: RLPowerParams, results: dict[str, TaskResult]) -> Section | None:
    """How physical the evaluated gaits were, per algorithm (sim.twin.plausibility)."""
    keys = ("airborne_fraction", "max_core_height_m", "max_overshoot_deg", "slip_fraction")
    rows = []
    for algorithm in params.algorithms:
        records = [
            record
            for task_id, result in results.items()
            if task_id.split("/")[1] == algorithm
            for record in result.records
            if all(k in record for k in keys)
        ]
        if not records:
            continue
        rows.append(
            [
                algorithm,
                _mean_sd_cell([r["airborne_fraction"] for r in records], 4),
                f"{max(r['max_core_height_m'] for r in records):.3f}",
                f"{max(r['max_overshoot_deg'] for r in records):.2f}",
                _mean_sd_cell([r["slip_fraction"] for r in records], 3),
                str(len(records)),
            ]
        )
    if not rows:
        return None
    header = [
        "algorithm",
        "airborne fraction, mean (sd)",
        "max core height (m)",
        "max overshoot (deg)",
        "slip fraction, mean (sd)",
        "evaluations",
    ]
    title = "Plausibility of the evaluated gaits (sim.twin.plausibility)"
    return Section(title, (Table.of(header, rows),))


def _table_4_5(params: RLPowerParams, reach: dict[tuple[str, str], list[float]]) -> Section:
    robots, algorithms = params.robots, params.algorithms
    rows = [[robot] + [_mean_sd_cell(reach[(robot, a)]) for a in algorithms] for robot in robots]
    rows.append(
        ["**average**"]
        + [f"**{np.mean([np.mean(reach[(r, a)]) for r in robots]):.1f}**" for a in algorithms]
    )
    rows.append(
        ["thesis average (of 1000)"]
        + [
            f"{thesis.TABLE_4_5_AVERAGE[a]:.1f}" if a in thesis.TABLE_4_5_AVERAGE else "-"
            for a in algorithms
        ]
    )
    title = "Evaluations until the maximum speed was reached (Table 4.5; mean (sd) over runs)"
    return Section(title, (Table.of(["robot", *algorithms], rows),))


def _figures(params: RLPowerParams, results: dict[str, TaskResult], out: Path) -> list[Section]:
    """Figures 4.2 and 4.3, drawn into `out`."""
    x = np.arange(1, params.evaluations + 1)
    _grid_figure(
        params,
        _curves(params, results, "best_cm_s"),
        x,
        "best speed (cm/s)",
        "evaluation",
        out / "rlpower_fig4_2.png",
    )
    _grid_figure(
        params,
        epoch_diversity(params, results),
        np.arange(1, params.epochs + 1),
        "diversity M",
        "epoch",
        out / "rlpower_fig4_3.png",
    )
    return [
        Section(
            f"Mean best speed over evaluations (Figure 4.2; {BAND})",
            (Figure("Figure 4.2", "rlpower_fig4_2.png"),),
        ),
        Section(
            f"Control-point diversity per epoch (Figure 4.3; {params.epochs} equal epochs; {BAND})",
            (Figure("Figure 4.3", "rlpower_fig4_3.png"),),
        ),
    ]


def write_rlpower_report(
    params: RLPowerParams, results: dict[str, TaskResult], out: Path, command: str
) -> Path:
    """report.md, rlpower_fig4_2.png and rlpower_fig4_3.png in `out`."""
    out.mkdir(parents=True, exist_ok=True)
    robots, algorithms = params.robots, params.algorithms
    bests = _Bests.of(params, results)
    blocks: list[Block | None] = [
        Paragraph(f"Made by `{command}`." if command else ""),
        Paragraph(
            f"{len(robots)} robots x {len(algorithms)} algorithms x {params.runs} runs x "
            f"{params.evaluations} online evaluations of {params.evaluation_s:g} s "
            f"(RL PoWER settings {params.rlpower}, direct-brain path, plane world, no reset)."
        ),
        Paragraph(
            f"Servo model: `{params.servo}` (sim.world.servo_models); gait period "
            f"{params.gait_period_s:g} s per spline cycle. Compute: {compute_text(results)}."
        ),
        _table_4_3(params, bests.best),
        _table_4_1(params, bests.best) if "A" in algorithms else None,
        _table_4_6(params, bests.best) if len(algorithms) > 1 else None,
        _design_tests(params, bests.best) if len(algorithms) > 2 else None,
        _plausibility_section(params, results),
    ]
    if "A" in algorithms and all(r in thesis.TABLE_4_3 for r in robots):
        report = fidelity_report(robots, results, params.evaluations)
        lines = fidelity_lines(report, params.servo, params.gait_period_s)
        title = "The twin's algorithm A next to Table 4.3 (`sim fidelity`)"
        blocks.append(Section(title, (Code(tuple(lines)),)))
    blocks += [_table_4_5(params, bests.reach), *_figures(params, results, out)]
    if bests.broken:
        title = "Runs stopped by a physics blow-up (best so far counted)"
        blocks.append(Section(title, (Bullets(tuple(bests.broken)),)))
    title = "RL PoWER variants A-D in the twin (thesis ch. 4)"
    return Report(title, tuple(b for b in blocks if b is not None)).write(out)
