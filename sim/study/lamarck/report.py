"""The `lamarck` report: one section per part that ran (see lamarck_report_*)."""

from __future__ import annotations

from pathlib import Path

from sim.study.cpg_trials import servo_summary
from sim.study.lamarck.params import LamarckParams
from sim.study.lamarck.report_evolution import evolution_section
from sim.study.lamarck.report_learners import learners_section
from sim.study.lamarck.report_offspring import offspring_section
from sim.study.report_model import Block, Bullets, Paragraph, Report, Section
from sim.study.tasks import TaskResult


def write_lamarck_report(
    params: LamarckParams, results: dict[str, TaskResult], out: Path, command: str
) -> Path:
    """report.md and lamarck_*.png in `out`."""
    out.mkdir(parents=True, exist_ok=True)
    wall = sum(r.wall_s for r in results.values())
    gait = "Gait: the CPGs the learners write have no fixed period"
    if "learners" in params.parts:
        period = params.part_learners().gait_period_s
        gait += f"; the splines (MPO-SPL, CPPN-SPL) play one cycle every {period:g} s"
    blocks: list[Block] = [
        Paragraph(f"Made by `{command}`." if command else ""),
        Paragraph(f"Servo model: {servo_summary(params.servo)}. {gait}."),
        Paragraph(
            f"{len(results)} tasks, {wall / 60:.1f} min of task time. Every evaluation is an "
            f"isolated trial of {params.evaluation_s:g} s after a {params.settle_s:g} s "
            "settle (fresh plane world, body at the origin); fitness = straight-line speed. "
            f"HyperNEAT: {params.hyperneat['population_size']} CPPNs per robot, Table 10.2 "
            "mutation settings."
        ),
    ]
    sections = (
        ("learners", learners_section),
        ("offspring", offspring_section),
        ("evolution", evolution_section),
    )
    for part, section in sections:
        if part in params.parts:
            blocks.append(section(params, results, out))
    invalid = [
        f"{task}: {r.summary['invalid']} invalid evaluations"
        for task, r in sorted(results.items())
        if r.summary.get("invalid")
    ]
    if invalid:
        blocks.append(Section("Trials that failed (scored 0)", (Bullets(tuple(invalid)),)))
    title = "Lifetime learning, Lamarckian and Darwinian evolution in the twin (thesis ch. 8-10)"
    return Report(title, tuple(blocks)).write(out)
