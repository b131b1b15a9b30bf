"""The `swap` report: the robots, Table 7.1, Figures 7.5 and 7.6, and distance vs fitness change."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy import stats

from genome.body import Body
from genome.tree_distance import tree_edit_distance
from sim.study.cpg_trials import servo_summary
from sim.study.evolution import EvolutionSettings
from sim.study.plotting import p_text, save
from sim.study.report_model import Block, Bullets, Figure, Paragraph, Report, Section, Table
from sim.study.stats import mean_sd
from sim.study.swap.figures import (
    GROUP_TITLES,
    figure_7_5,
    figure_7_6,
    figure_distance,
    figure_evolution,
    figure_learning,
    figure_robots,
    fitness_unit,
)
from sim.study.swap.matrices import (
    FloatArray,
    SwapMatrices,
    best_own_counts,
    swap_matrices,
    valid_sigmas,
)
from sim.study.swap.params import SwapParams, matrix_task_id
from sim.study.swap.run import genome_from_text, group_robots
from sim.study.tasks import TaskResult

# Table 7.1: mean standard deviation of Delta ("Fixed Bodies") and D ("Fixed Brains"), 25 robots
# per group. The thesis gives no unit; its speeds are taken to be cm/s.
TABLE_7_1 = {"random": {"delta": 0.71, "d": 0.97}, "evolved": {"delta": 0.91, "d": 0.98}}


def group_matrix(params: SwapParams, results: dict[str, TaskResult], group: str) -> FloatArray:
    """F of a group in the report's unit, from its matrix rows."""
    scale, _ = fitness_unit(params)
    rows = [results[matrix_task_id(group, i)].summary["fitness"] for i in range(params.robots)]
    return scale * np.array(rows, dtype=np.float64)


def valid_matrix(
    params: SwapParams, results: dict[str, TaskResult], group: str
) -> NDArray[np.bool_]:
    """Which pairings ran without a physics failure."""
    n = params.robots
    out = np.ones((n, n), dtype=bool)
    for i in range(n):
        for record in results[matrix_task_id(group, i)].records:
            out[i, record["brain"]] = not record["invalid"]
    return out


def distance_matrix(bodies: list[Body]) -> FloatArray:
    """Pairwise tree edit distances (Figure 7.6)."""
    n = len(bodies)
    out = np.zeros((n, n))
    for i in range(n):
        for j in range(i + 1, n):
            out[i, j] = out[j, i] = tree_edit_distance(bodies[i], bodies[j])
    return out


def distance_vs_change(m: SwapMatrices, ted: FloatArray) -> tuple[FloatArray, FloatArray]:
    """(TED(body i, body j), d_ij = f_ij - f_jj) for every brain j moved to another body i."""
    n = m.f.shape[0]
    pairs = [(i, j) for i in range(n) for j in range(n) if i != j]
    return (
        np.array([ted[i, j] for i, j in pairs], dtype=np.float64),
        np.array([m.d[i, j] for i, j in pairs], dtype=np.float64),
    )


def _spearman(x: FloatArray, y: FloatArray) -> tuple[float, float] | None:
    if x.size < 3 or np.ptp(x) == 0.0 or np.ptp(y) == 0.0:
        return None
    result = stats.spearmanr(x, y)
    return float(result.statistic), float(result.pvalue)


@dataclass(frozen=True)
class _Groups:
    """Each group's robots, labels, bodies, matrices, valid pairings and tree edit distances."""

    robots: dict[str, list[dict[str, Any]]]
    labels: dict[str, list[str]]
    bodies: dict[str, list[Body]]
    mats: dict[str, SwapMatrices]
    valid: dict[str, NDArray[np.bool_]]
    teds: dict[str, FloatArray]

    @classmethod
    def of(cls, params: SwapParams, results: dict[str, TaskResult]) -> _Groups:
        groups = params.groups
        robots: dict[str, list[dict[str, Any]]] = {}
        for group in groups:
            made = group_robots(params, results, group)
            if made is None:
                raise ValueError(f"swap report: the robots of group {group!r} are not all made")
            robots[group] = made
        bodies = {
            g: [genome_from_text(r["genome"], f"{g} robot {r['label']}").body for r in robots[g]]
            for g in groups
        }
        return cls(
            robots,
            {g: [r["label"] for r in robots[g]] for g in groups},
            bodies,
            {g: swap_matrices(group_matrix(params, results, g)) for g in groups},
            {g: valid_matrix(params, results, g) for g in groups},
            {g: distance_matrix(bodies[g]) for g in groups},
        )


def _intro(params: SwapParams, command: str) -> list[Block]:
    _, unit = fitness_unit(params)
    n, groups = params.robots, params.groups
    e = EvolutionSettings.from_json(params.evolution)
    blocks: list[Block] = [
        Paragraph(f"Made by `{command}`." if command else ""),
        Paragraph(
            f"Servo model: {servo_summary(params.servo)}. Gait: the CPG each CPPN writes for "
            "the body it drives (no fixed gait period)."
        ),
        Paragraph(
            f"{n} robots per group; every body plays every brain: {n} x {n} trials of "
            f"{params.evaluation_s:g} s (after a {params.settle_s:g} s settle) per group. "
            f"Fitness: straight-line speed ({unit}). A brain is a CPPN; on another body it "
            "writes that body's CPG (`cpg_from_cppn`), as in §7.3. f_ii is measured again in "
            "the matrix."
        ),
    ]
    hyperneat = e.hyperneat.population_size
    if "random" in groups:
        blocks.append(
            Paragraph(
                f"Group 1: random bodies drawn like an evolution's first generation "
                f"({e.min_parts}-{e.max_parts} parts, N({e.mu_parts:g}, "
                f"{e.sigma_parts:g}) parts wanted, >= {e.min_active_hinges} active "
                f"hinges), each brain the best of {e.budget} HyperNEAT evaluations on its "
                f"body ({hyperneat} CPPNs per generation, random minimal CPPNs to start)."
            )
        )
    if "evolved" in groups:
        blocks.append(
            Paragraph(
                f"Group 2: the fittest {n} of all robots born in {params.lineages} "
                f"{e.inheritance} lineages of {e.robots} robots x {e.generations} "
                f"generations (each robot learns for {e.budget} HyperNEAT evaluations, "
                f"seeded {e.scheme} from its parents; `sim.study.evolution`)."
            )
        )
    return blocks


def _table_7_1(params: SwapParams, data: _Groups) -> Section:
    _, unit = fitness_unit(params)
    groups, mats, valid = params.groups, data.mats, data.valid
    header = ["", *(f"{GROUP_TITLES[g]}" for g in groups), *(f"thesis, {g}" for g in groups)]
    rows = [
        ["Fixed bodies (sigma_delta, brains swapped)"]
        + [f"{mats[g].mean_sigma_delta:.3f}" for g in groups]
        + [f"{TABLE_7_1[g]['delta']:.2f}" for g in groups],
        ["Fixed brains (sigma_d, bodies swapped)"]
        + [f"{mats[g].mean_sigma_d:.3f}" for g in groups]
        + [f"{TABLE_7_1[g]['d']:.2f}" for g in groups],
        ["sigma_d / sigma_delta"]
        + [f"{mats[g].mean_sigma_d / mats[g].mean_sigma_delta:.2f}" for g in groups]
        + [f"{TABLE_7_1[g]['d'] / TABLE_7_1[g]['delta']:.2f}" for g in groups],
    ]
    without = {g: valid_sigmas(mats[g], valid[g]) for g in groups}
    any_invalid = any(not valid[g].all() for g in groups)
    if any_invalid:
        rows += [
            ["sigma_delta without invalid trials"]
            + [f"{without[g][0]:.3f}" for g in groups]
            + ["-" for _ in groups],
            ["sigma_d without invalid trials"]
            + [f"{without[g][1]:.3f}" for g in groups]
            + ["-" for _ in groups],
        ]
    note = (
        f"Values in {unit}; the thesis gives no unit (its speeds are taken to be cm/s) and used "
        "25 robots per group. sigma_delta_i is the population standard deviation over the N "
        "brains j of delta_ij = f_ij - f_ii for body i (j = i included, mu = 1/N sum_j, §7.3), "
        "sigma_d_i over the N bodies for brain i; the table averages them over i. A larger "
        "sigma_d means a brain's result depends more on the body it drives. "
        + (
            "A trial whose physics fails (see the end) counts as speed 0, as in learning; the "
            "last rows leave those pairings out."
            if any_invalid
            else "No trial's physics failed."
        )
    )
    title = "Table 7.1: mean standard deviation of the improvements"
    return Section(title, (Table.of(header, rows), Paragraph(note)))


def _group_robots(params: SwapParams, data: _Groups, group: str, out: Path) -> Section:
    """One group's robots: size, learned and measured f_ii, best partners; their top views."""
    scale, unit = fitness_unit(params)
    m, labels = data.mats[group], data.labels[group]
    header = [
        "robot",
        "parts",
        "active hinges",
        f"learned f ({unit})",
        f"f_ii again ({unit})",
        "best brain on this body",
        "best body for this brain",
        "sigma_delta",
        "sigma_d",
    ]
    rows = []
    for k, robot in enumerate(data.robots[group]):
        body = data.bodies[group][k]
        best_brain = int(np.argmax(m.f[k, :]))
        best_body = int(np.argmax(m.f[:, k]))
        rows.append(
            [
                robot["label"],
                str(len(body)),
                str(len(body.active_hinges())),
                f"{scale * robot['fitness']:.3f}",
                f"{m.f[k, k]:.3f}",
                f"{labels[best_brain]} ({m.f[k, best_brain]:.3f})",
                f"{labels[best_body]} ({m.f[best_body, k]:.3f})",
                f"{m.sigma_delta[k]:.3f}",
                f"{m.sigma_d[k]:.3f}",
            ]
        )
    gap = max(abs(scale * r["fitness"] - m.f[k, k]) for k, r in enumerate(data.robots[group]))
    figure = figure_robots(group, data.bodies[group], labels, m.originals)
    save(figure, out / f"swap_robots_{group}.png")
    return Section(
        f"{GROUP_TITLES[group]}: robots",
        (
            Table.of(header, rows),
            Paragraph(
                f"Largest |learned f - f_ii again|: {gap:.2e} {unit} (trials are deterministic: "
                "a fresh world per trial)."
            ),
            Figure(GROUP_TITLES[group], f"swap_robots_{group}.png"),
        ),
    )


def _mean_sd_cell(values: FloatArray, digits: int) -> str:
    mean, sd = mean_sd(values.tolist())
    return f"{mean:.{digits}f} ({sd:.{digits}f})"


def _matrices(
    params: SwapParams, results: dict[str, TaskResult], data: _Groups, out: Path
) -> Section:
    _, unit = fitness_unit(params)
    n = params.robots
    header = [
        "group",
        f"mean (sd) f_ii ({unit})",
        f"mean (sd) f_ij, i != j ({unit})",
        f"best pair ({unit})",
        "bodies best with own brain",
        "brains best in own body",
        "invalid trials",
    ]
    rows = []
    for g in params.groups:
        m = data.mats[g]
        off = m.f[~np.eye(n, dtype=bool)]
        i, j = np.unravel_index(int(np.argmax(m.f)), m.f.shape)
        own_body, own_brain = best_own_counts(m.f)
        invalid = sum(results[matrix_task_id(g, k)].summary["invalid"] for k in range(n))
        rows.append(
            [
                GROUP_TITLES[g],
                _mean_sd_cell(m.originals, 3),
                _mean_sd_cell(off, 3),
                f"body {data.labels[g][i]} + brain {data.labels[g][j]}: {m.f[i, j]:.3f}",
                f"{own_body} of {n}",
                f"{own_brain} of {n}",
                str(invalid),
            ]
        )
    groups = tuple(_group_robots(params, data, g, out) for g in params.groups)
    return Section("The swap matrices", (Table.of(header, rows), *groups))


def _distances(params: SwapParams, data: _Groups, out: Path) -> list[Section]:
    """Figure 7.6 and the correlation of a moved brain's change with the bodies' distance."""
    _, unit = fitness_unit(params)
    n, groups = params.robots, params.groups
    save(figure_7_6(groups, data.teds, data.labels), out / "swap_fig7_6.png")
    points = {g: distance_vs_change(data.mats[g], data.teds[g]) for g in groups}
    save(figure_distance(groups, points, unit), out / "swap_distance.png")
    header = [
        "group",
        "mean (sd) pairwise TED",
        "max TED",
        "mean TED / (parts_i + parts_j)",
        f"mean (sd) d_ij, i != j ({unit})",
        "Spearman rho (TED, d)",
        "p",
    ]
    rows = []
    for g in groups:
        upper = data.teds[g][np.triu_indices(n, 1)]
        parts = np.array([len(b) for b in data.bodies[g]], dtype=np.float64)
        sizes = parts[:, None] + parts[None, :]
        x, y = points[g]
        rho = _spearman(x, y)
        rows.append(
            [
                GROUP_TITLES[g],
                _mean_sd_cell(upper, 1),
                f"{np.max(upper):.0f}",
                f"{np.mean(upper / sizes[np.triu_indices(n, 1)]):.3f}",
                _mean_sd_cell(y, 3),
                f"{rho[0]:+.2f}" if rho else "-",
                p_text(rho[1]) if rho else "-",
            ]
        )
    return [
        Section(
            "Figure 7.6: tree edit distance between the bodies",
            (Figure("Figure 7.6", "swap_fig7_6.png"),),
        ),
        Section(
            "Does a brain lose more on a body less like its own?",
            (
                Paragraph(
                    "Each point: brain j moved from body j to body i (i != j); x = TED(body i, "
                    "body j), y = d_ij = f_ij - f_jj. Spearman's rank correlation over the "
                    "N(N-1) pairs (pairs share bodies and brains, so the p value is optimistic)."
                ),
                Table.of(header, rows),
                Figure("distance vs fitness change", "swap_distance.png"),
            ),
        ),
    ]


def _curves(
    params: SwapParams, results: dict[str, TaskResult], data: _Groups, out: Path
) -> list[Section]:
    """The learning curves of group 1 and the evolution runs of group 2."""
    scale, unit = fitness_unit(params)
    sections = []
    if "random" in params.groups:
        curves = []
        for k in range(params.robots):
            records = results[f"random/robot{k}"].records
            curves.append((data.labels["random"][k], [scale * r["best_fitness"] for r in records]))
        save(figure_learning(curves, unit), out / "swap_learning.png")
        learning = Figure("learning curves", "swap_learning.png")
        sections.append(Section("Group 1: learning the brains", (learning,)))
    if "evolved" in params.groups:
        save(figure_evolution(params, results), out / "swap_evolution.png")
        evolution = Figure("evolution", "swap_evolution.png")
        sections.append(Section("Group 2: the evolution runs", (evolution,)))
    return sections


def write_swap_report(
    params: SwapParams, results: dict[str, TaskResult], out: Path, command: str
) -> Path:
    """report.md and swap_*.png in `out`."""
    out.mkdir(parents=True, exist_ok=True)
    groups = params.groups
    _, unit = fitness_unit(params)
    data = _Groups.of(params, results)
    blocks: list[Block] = [
        *_intro(params, command),
        _table_7_1(params, data),
        _matrices(params, results, data, out),
    ]
    save(figure_7_5(groups, data.mats, data.labels, unit), out / "swap_fig7_5.png")
    heat_maps = (
        "Body on the x axis, brain on the y axis, both in decreasing order of f_ii (as in the "
        "thesis). Delta (brains swapped into a fixed body) and D (a fixed brain moved to other "
        "bodies) on a diverging scale around 0 (the thesis uses grey scales throughout)."
    )
    figure = Figure("Figure 7.5", "swap_fig7_5.png")
    blocks.append(
        Section("Figure 7.5: heat maps of F, Delta and D", (Paragraph(heat_maps), figure))
    )
    blocks += _distances(params, data, out)
    blocks += _curves(params, results, data, out)
    labels = data.labels
    errors = [
        f"{g} body {labels[g][r['body']]} + brain {labels[g][r['brain']]}: {r['error']}"
        for g in groups
        for k in range(params.robots)
        for r in results[matrix_task_id(g, k)].records
        if r["invalid"]
    ]
    if errors:
        blocks.append(Section("Invalid trials (counted as 0)", (Bullets(tuple(errors)),)))
    return Report("The body-brain swap in the twin (thesis ch. 7)", tuple(blocks)).write(out)
