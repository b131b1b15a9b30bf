"""The `lamarck` report, part `evolution`: Figures 9.5, 9.6, 10.7-10.12, 10.14 and Tables 9.1,
9.2, 10.1 from the lineages, next to the thesis's numbers and findings."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from sim.study.lamarck.evolution_runs import (
    Runs,
    advantage_robots,
    generation_robots,
    load_runs,
)
from sim.study.lamarck.figures import (
    CM,
    REGIME_COLOURS,
    figure,
    p_cell,
)
from sim.study.lamarck.params import LamarckParams
from sim.study.lamarck.report_descriptors import (
    correlation_section,
    descriptor_figures,
    descriptor_tables,
)
from sim.study.plotting import save
from sim.study.report_model import Block, Figure, Paragraph, Section, Table
from sim.study.stats import mean_sd, rank_sum
from sim.study.tasks import TaskResult


def _fitness_figure(params: LamarckParams, runs: Runs, path: Path) -> None:
    e = params.part_evolution()
    budgets, regimes = sorted(e.budgets), e.regimes
    fig, axes = figure(len(budgets), len(regimes), 4.2 * len(regimes), 2.6 * len(budgets))
    generations = list(range(1, e.generations + 1))
    for i, budget in enumerate(budgets):
        top = max(
            r.fitness for regime in regimes for run in runs[(regime, budget)] for r in run.robots()
        )
        for j, regime in enumerate(regimes):
            ax = axes[i][j]
            data = [
                [CM * r.fitness for r in generation_robots(runs[(regime, budget)], g)]
                for g in generations
            ]
            ax.boxplot(data, positions=generations, widths=0.6, showfliers=False)
            for g, values in zip(generations, data, strict=True):
                ax.scatter([g] * len(values), values, s=6, alpha=0.5, color=REGIME_COLOURS[regime])
            ax.set_ylim(0.0, 1.05 * CM * top if top > 0 else 1.0)
            ax.set_title(f"{regime}, {budget} evaluations", fontsize=9)
            ax.set_xlabel("generation")
            ax.set_ylabel("fitness (cm/s)")
            ax.grid(alpha=0.3)
    save(fig, path)


def _improvement_figure(params: LamarckParams, runs: Runs, path: Path) -> dict[int, list[float]]:
    e = params.part_evolution()
    generations = list(range(1, e.generations + 1))
    fig, axes = figure(1, 1, 5.5, 3.2)
    ax = axes[0][0]
    differences: dict[int, list[float]] = {}
    for budget in sorted(e.budgets):
        diff = []
        for g in generations:
            lam = [r.fitness for r in generation_robots(runs[("lamarckian", budget)], g)]
            dar = [r.fitness for r in generation_robots(runs[("darwinian", budget)], g)]
            diff.append(CM * (float(np.mean(lam)) - float(np.mean(dar))))
        differences[budget] = diff
        ax.plot(generations, diff, marker="o", label=f"{budget} evaluations")
    ax.axhline(0.0, color="black", linewidth=0.8)
    ax.set_xticks(generations)
    ax.set_xlabel("generation")
    ax.set_ylabel("Lamarckian - Darwinian mean fitness (cm/s)")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    save(fig, path)
    return differences


def _fitness_tables(params: LamarckParams, runs: Runs, both: bool) -> list[Block]:
    e = params.part_evolution()
    blocks: list[Block] = []
    for budget in sorted(e.budgets):
        header = ["generation"] + [f"{r} mean (sd)" for r in e.regimes]
        if both:
            header += ["L - D", "rank-sum p"]
        rows = []
        for g in range(1, e.generations + 1):
            row = [str(g)]
            values = {
                regime: [CM * r.fitness for r in generation_robots(runs[(regime, budget)], g)]
                for regime in e.regimes
            }
            for regime in e.regimes:
                mean, sd = mean_sd(values[regime])
                row.append(f"{mean:.2f} ({sd:.2f})")
            if both:
                lam, dar = values["lamarckian"], values["darwinian"]
                row.append(f"{np.mean(lam) - np.mean(dar):+.2f}")
                row.append(p_cell(rank_sum(lam, dar).p_value))
            rows.append(row)
        blocks += [
            Paragraph(f"Budget {budget} evaluations (fitness in cm/s, all lineages merged):"),
            Table.of(header, rows),
        ]
    return blocks


def _advantage_section(params: LamarckParams, runs: Runs, out: Path) -> list[Section]:
    """Figure 10.7 (advantage over learning from scratch) and its correlation section."""
    budgets = [
        b for b in sorted(params.part_evolution().advantage_budgets) if ("lamarckian", b) in runs
    ]
    if not budgets:
        return []
    fig, axes = figure(1, len(budgets), 4.6 * len(budgets), 3.2)
    rows = []
    for k, budget in enumerate(budgets):
        robots = [robot for robot, _ in advantage_robots(runs, budget)]
        inherited = np.array([r.curve for r in robots], dtype=np.float64) * CM
        scratch = np.array([r.scratch_curve for r in robots], dtype=np.float64) * CM
        x = np.arange(1, inherited.shape[1] + 1)
        ax = axes[0][k]
        for label, curves, colour in (
            ("Lamarckian (inherited CPPNs)", inherited, REGIME_COLOURS["lamarckian"]),
            ("from scratch (random CPPNs)", scratch, REGIME_COLOURS["scratch"]),
        ):
            mean = curves.mean(axis=0)
            ax.plot(x, mean, label=label, color=colour)
            ax.fill_between(
                x, mean - curves.std(axis=0), mean + curves.std(axis=0), color=colour, alpha=0.15
            )
        ax.set_title(f"{len(robots)} children, budget {budget}", fontsize=9)
        ax.set_xlabel("evaluation")
        ax.set_ylabel("best speed so far (cm/s)")
        ax.legend(fontsize=7)
        ax.grid(alpha=0.3)
        advantages = [CM * (r.advantage or 0.0) for r in robots]
        mean, sd = mean_sd(advantages)
        better = sum(1 for a in advantages if a > 0) / len(advantages)
        born = [
            CM * (r.born_fitness - (r.scratch_curve[min(9, len(r.scratch_curve) - 1)]))
            for r in robots
        ]
        rows.append(
            [
                str(budget),
                str(len(robots)),
                f"{mean:+.2f} ({sd:.2f})",
                f"{100 * better:.0f} %",
                f"{np.mean(born):+.2f}",
            ]
        )
    save(fig, out / "lamarck_fig10_7.png")
    header = [
        "budget",
        "children",
        "advantage mean (sd), cm/s",
        "children better than scratch",
        "born-with minus scratch after 1 HyperNEAT generation, cm/s",
    ]
    advantage = Section(
        "Lamarckian advantage over learning from scratch (Figure 10.7)",
        (
            Paragraph(
                "Every child of generation 2 on also learned from random CPPNs with the same "
                "budget (that learner takes no part in evolution). Advantage = best speed with "
                "the inherited CPPNs minus best speed from scratch, same body."
            ),
            Table.of(header, rows),
            Figure("Figure 10.7", "lamarck_fig10_7.png"),
            Paragraph(
                "Thesis (Fig. 10.7, one robot): the inherited CPPNs start far higher and stay "
                "ahead; for a few morphologies learning from scratch wins."
            ),
        ),
    )
    return [advantage, correlation_section(runs, budgets[-1], out)]


def _retention_section(params: LamarckParams, runs: Runs, budget: int, out: Path) -> list[Section]:
    """Figure 10.14: the parents' share of the best CPPN over generations (none without a
    generation 2)."""
    e = params.part_evolution()
    regimes = [r for r in ("lamarckian", "darwinian") if (r, budget) in runs]
    generations = list(range(2, e.generations + 1))
    if not generations:
        return []
    fig, axes = figure(2, 1, 5.5, 5.2)
    rows = []
    table: dict[tuple[str, int], tuple[float, float, float, float]] = {}
    for shift, regime in zip((-0.08, 0.08), regimes, strict=False):
        speed, retained = [], []
        for g in generations:
            robots = generation_robots(runs[(regime, budget)], g)
            s = mean_sd([CM * r.fitness for r in robots])
            q = mean_sd([100.0 * r.retention for r in robots if r.retention is not None])
            speed.append(s)
            retained.append(q)
            table[(regime, g)] = (*s, *q)
        x = np.array(generations) + shift
        colour = REGIME_COLOURS[regime]
        axes[0][0].errorbar(
            x,
            [m for m, _ in speed],
            yerr=[s for _, s in speed],
            marker="o",
            capsize=2,
            color=colour,
            label=regime,
        )
        axes[1][0].errorbar(
            x,
            [m for m, _ in retained],
            yerr=[s for _, s in retained],
            marker="o",
            capsize=2,
            color=colour,
            label=regime,
        )
    axes[0][0].set_ylabel("fitness (cm/s)")
    axes[1][0].set_ylabel("parental material in the best CPPN (%)")
    axes[1][0].set_xlabel("generation")
    for ax in (axes[0][0], axes[1][0]):
        ax.set_xticks(generations)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    save(fig, out / "lamarck_fig10_14.png")
    for g in generations:
        row = [str(g)]
        for regime in regimes:
            s_mean, s_sd, q_mean, q_sd = table[(regime, g)]
            row += [f"{s_mean:.2f} ({s_sd:.2f})", f"{q_mean:.1f} ({q_sd:.1f})"]
        rows.append(row)
    header = ["generation"]
    for regime in regimes:
        header += [f"{regime} fitness cm/s", f"{regime} retention %"]
    section = Section(
        f"Parental retention over generations (Figure 10.14; budget {budget})",
        (
            Paragraph(
                "Retention = share of the best CPPN's hidden nodes and connections inherited "
                "from the parents (mean (sd) over the robots of all lineages)."
            ),
            Table.of(header, rows),
            Figure("Figure 10.14", "lamarck_fig10_14.png"),
            Paragraph(
                "Thesis: parental material disappears much faster in the Darwinian runs; the "
                "Lamarckian runs are faster in every generation."
            ),
        ),
    )
    return [section]


def _improvement_section(params: LamarckParams, runs: Runs, out: Path) -> Section:
    """Figure 10.9: Lamarckian minus Darwinian mean fitness per generation."""
    generations = params.part_evolution().generations
    differences = _improvement_figure(params, runs, out / "lamarck_fig10_9.png")
    rows = [
        [
            str(b),
            *(f"{d:+.2f}" for d in diff),
            f"{np.mean(diff[1:]) if len(diff) > 1 else math.nan:+.2f}",
        ]
        for b, diff in differences.items()
    ]
    header = ["budget", *(f"g{g}" for g in range(1, generations + 1)), "mean g2+"]
    return Section(
        "Improvement of Lamarckian over Darwinian per generation (Figure 10.9)",
        (
            Paragraph(
                "Difference of the mean fitness (cm/s) of all robots of all lineages in a "
                "generation; positive = Lamarckian better. Generation 1 is shared, so its "
                "difference is 0."
            ),
            Table.of(header, rows),
            Figure("Figure 10.9", "lamarck_fig10_9.png"),
            Paragraph(
                "Thesis (1000 evaluations): clearly positive in the early generations, close to "
                "0 in the last ones (the Darwinian runs catch up)."
            ),
        ),
    )


def evolution_section(params: LamarckParams, results: dict[str, TaskResult], out: Path) -> Section:
    """Part `evolution` of the report (figures written to `out`)."""
    e = params.part_evolution()
    runs = load_runs(params, results)
    both = set(e.regimes) == {"lamarckian", "darwinian"}
    focus = max(e.budgets)
    intro = (
        f"{e.lineages} lineages x {e.robots} robots x {e.generations} generations, "
        f"regimes {', '.join(e.regimes)}, learning budgets {', '.join(map(str, e.budgets))} "
        f"evaluations of {params.evaluation_s:g} s, seeding {e.scheme}, "
        f"bodies of {e.min_parts}-{e.max_parts} parts (initial ones with at least "
        f"{e.min_active_hinges} active hinges). All regimes and budgets of a lineage start "
        "from the same generation 1."
    )
    _fitness_figure(params, runs, out / "lamarck_fig10_8.png")
    fitness = Section(
        "Fitness over generations (Figure 10.8)",
        (
            *_fitness_tables(params, runs, both),
            Figure("Figure 10.8", "lamarck_fig10_8.png"),
            Paragraph(
                "Thesis: the Lamarckian runs are faster, most clearly with the low and medium "
                "budgets (10 and 100 evaluations); with 1000 evaluations the gap is smaller."
            ),
        ),
    )
    blocks: list[Block] = [Paragraph(intro), fitness]
    if both:
        blocks.append(_improvement_section(params, runs, out))
        blocks += _advantage_section(params, runs, out)
        blocks += descriptor_tables(params, runs, focus)
    blocks += descriptor_figures(params, runs, focus, out)
    blocks += _retention_section(params, runs, focus, out)
    title = "Part evolution: Lamarckian against Darwinian evolution (ch. 9-10)"
    return Section(title, tuple(blocks))
