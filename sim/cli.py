"""`python -m sim life|run|learn|study|...`: the PyBullet twin from the command line."""

from __future__ import annotations

import argparse
import json
import math
import sys
from collections.abc import Callable, Sequence
from pathlib import Path

import numpy as np

from firmware.config import ConfigError
from genome.body import BodyError
from genome.formats.common import GenomeFileError
from sim.media.video import VideoError
from sim.scenarios import (
    ALGORITHMS,
    BRAIN_KINDS,
    add_driven,
    brain_genome,
    named_genome,
    robot_config,
)
from sim.twin.controllers import EvaluationRecord, finite
from sim.twin.options import add_twin_options, positive_count, positive_number
from sim.world.physics import PhysicsSettings
from sim.world.stability import SimulationError

ERRORS = (
    GenomeFileError,
    BodyError,
    ConfigError,
    SimulationError,
    VideoError,
    ValueError,
    OSError,
)
VIDEO_FPS = 25.0
VIDEO_PROGRESS_S = 1.0  # a progress line per this much filmed simulation


def _physics(args: argparse.Namespace) -> PhysicsSettings:
    """The physics settings a command's --servo asks for."""
    return PhysicsSettings(servo=args.servo)


def cmd_run(args: argparse.Namespace) -> int:
    """Walk a robot with a brain, through its firmware (default) or directly; maybe film it."""
    from sim.media.render import chase_frame
    from sim.media.video import VideoWriter
    from sim.scenarios import run_world
    from sim.world.scene import World

    genome = named_genome(args.genome)
    name = genome.name or "robot"
    rng = np.random.default_rng(args.seed)
    brain = brain_genome(args.brain, genome, rng, args.gait_period)
    config = robot_config(genome, name, args.marker, brain=brain)
    video = VideoWriter(Path(args.video), VIDEO_FPS) if args.video else None
    visuals = "cad" if video is not None else "none"
    with World(arena=args.arena, settings=_physics(args), visuals=visuals) as world:
        driven = add_driven(world, genome, name, config, not args.direct, rng)
        start = driven.robot.fix(0.0)
        every = max(1, round(world.settings.control_hz / VIDEO_FPS))

        progress_every = round(VIDEO_PROGRESS_S * world.settings.control_hz)

        def film(w: World) -> None:
            if video is not None and w.ticks % every == 0:
                video.add(chase_frame(w, driven.robot))
            if video is not None and w.ticks % progress_every == 0:
                print(
                    f"video: {w.time:.0f} of {args.seconds:g} simulated s filmed",
                    file=sys.stderr,
                    flush=True,
                )

        if video is not None:
            video.add(chase_frame(world, driven.robot))
        try:
            run_world(world, [driven], args.seconds, on_tick=film)
        finally:
            if video is not None:
                video.close()
        end = driven.robot.fix(world.time)
        _, rotation = driven.robot.core_frame()
    distance = math.hypot(end.x - start.x, end.y - start.y)
    result = {
        "robot": name,
        "brain": args.brain,
        "firmware": not args.direct,
        "servo": args.servo,
        "seconds": args.seconds,
        "start": [round(start.x, 4), round(start.y, 4)],
        "end": [round(end.x, 4), round(end.y, 4)],
        "distance_m": round(distance, 4),
        "speed_m_s": round(distance / args.seconds, 5),
        "upright": bool(rotation[2, 2] > 0.5),
        "video": args.video,
    }
    if args.json:
        print(json.dumps(result))
    else:
        print(
            f"{name}: {args.brain} brain ({'firmware' if not args.direct else 'direct'}), "
            f"{args.seconds:g} s: moved {distance:.3f} m ({distance / args.seconds * 100:.2f} cm/s)"
            + (f"; video {args.video}" if args.video else "")
        )
    return 0


def cmd_learn(args: argparse.Namespace) -> int:
    """Onboard RL PoWER in the twin, online; one line per evaluation."""
    from sim.scenarios import learning_run

    genome = named_genome(args.genome)
    best = 0.0

    def show(record: EvaluationRecord) -> None:
        nonlocal best
        best = max(best, record.speed_m_s)
        if args.json:
            line = {
                "evaluation": record.index,
                "fitness": finite(record.fitness),
                "speed": round(record.speed_m_s, 6),
                "best_speed": round(best, 6),
                "displacement": round(record.displacement_m, 5),
                "path": round(record.path_m, 5),
                "duration": round(record.duration_s, 3),
                "t": round(record.ended_s, 3),
                "reason": record.reason,
                **(record.plausibility.to_json() if record.plausibility else {}),
            }
            print(json.dumps(line), flush=True)
        else:
            fitness = "-" if record.fitness is None else f"{record.fitness:.4f}"
            print(
                f"evaluation {record.index:4d}  fitness {fitness}  speed "
                f"{record.speed_m_s * 100:6.2f} cm/s  best {best * 100:6.2f} cm/s",
                flush=True,
            )

    learning_run(
        genome,
        args.algorithm,
        args.evaluations,
        args.eval_seconds,
        args.seed,
        show,
        arena=args.arena,
        settings=_physics(args),
        gait_period_s=args.gait_period,
    )
    return 0


def cmd_bench(args: argparse.Namespace) -> int:
    """Real-time factors and memory per robot."""
    from sim.bench import run_bench

    result = run_bench(args.seconds, args.crowd_seconds, _physics(args))
    if args.json:
        print(json.dumps(result.to_json()))
    else:
        for key, value in result.to_json().items():
            print(f"{key:22s} {value}")
    return 0


def cmd_servo_test(args: argparse.Namespace) -> int:
    """Measure a servo model on the one-hinge rig (sim.world.servo_test)."""
    from sim.world.servo_test import servo_test

    result = servo_test(args.servo)
    if args.json:
        print(json.dumps(result.to_json()))
        return 0
    sheet = result.datasheet or {}

    def versus(key: str, value: float, unit: str) -> str:
        if key not in sheet:
            return f"{value:.4g} {unit}"
        ratio = value / sheet[key]
        return f"{value:.4g} {unit} (datasheet {sheet[key]:.4g}, x{ratio:.3f})"

    print(f"servo {result.servo}" + (f" at {sheet['voltage_v']:g} V" if sheet else ""))
    print(f"  60 deg, horn free    {versus('no_load_60deg_s', result.no_load_60deg_s, 's')}")
    print(f"  whole step, latency  {result.step_60deg_s:.3f} s, {result.latency_s:.3f} s")
    speed = versus("no_load_speed_rad_s", result.no_load_speed_rad_s, "rad/s")
    print(f"  no-load speed        {speed}")
    print(f"  stall torque         {versus('stall_torque_nm', result.stall_torque_nm, 'N m')}")
    for point in result.torque_speed:
        print(f"  at {point.speed_rad_s:6.2f} rad/s       {point.torque_nm:.4f} N m")
    return 0


def cmd_urdf(args: argparse.Namespace) -> int:
    """Write a genome's URDF (and with --meshes the printed pieces' STLs)."""
    from sim.body.urdf import write_urdf

    meshes = Path(args.meshes) if args.meshes else None
    write_urdf(named_genome(args.genome), Path(args.output), _physics(args), meshes)
    print(f"wrote {args.output}" + (f" and meshes in {args.meshes}" if meshes else ""))
    return 0


def cmd_mjcf(args: argparse.Namespace) -> int:
    """Write a genome's MJCF scene (and with --meshes the printed pieces' STLs)."""
    from sim.body.mjcf import write_mjcf
    from sim.body.servo_actuator import servo_actuator

    meshes = Path(args.meshes) if args.meshes else None
    settings = _physics(args)
    write_mjcf(named_genome(args.genome), Path(args.output), settings, meshes)
    a = servo_actuator(settings)
    print(f"wrote {args.output}" + (f" and meshes in {args.meshes}" if meshes else ""))
    print(
        f"{a.servo} actuators: kp {a.kp_nm_per_rad:.4g} N m/rad, force limit "
        f"{a.force_limit_nm:.4g} N m, damping {a.damping_nm_s_per_rad:.4g} N m s/rad, "
        f"armature {a.armature_kg_m2:.4g} kg m^2, delay {a.delay_s:g} s"
    )
    return 0


def _add_export(
    sub: argparse._SubParsersAction[argparse.ArgumentParser],
    name: str,
    what: str,
    func: Callable[[argparse.Namespace], int],
) -> None:
    export = sub.add_parser(name, help=f"export a {what}")
    export.add_argument("genome", help="genome file or zoo name")
    export.add_argument("-o", "--output", required=True, help=f"{what} file to write")
    export.add_argument(
        "--meshes",
        metavar="DIR",
        help="write the printed pieces' STLs into DIR and use them as visuals (needs the CAD)",
    )
    add_twin_options(export, gait=False)
    export.set_defaults(func=func)


def cmd_stability(args: argparse.Namespace) -> int:
    """The stability sweep; exit status 1 if anything blew up or over 1 % overshot."""
    from sim.sweep import OVERSHOOT_LIMIT_DEG, OVERSHOOT_TARGET, stability_sweep

    report = stability_sweep(
        args.bodies, args.seconds, args.first_seed, not args.no_zoo, args.workers, _physics(args)
    )
    if args.json:
        print(json.dumps(report.to_json()))
    else:
        for failure in report.failures:
            print(f"FAIL {failure.name} (seed {failure.seed}): {failure.problem}")
        for over in report.overshooting:
            print(f"OVERSHOOT {over.name}: a hinge {over.max_overshoot_deg:.1f} deg past its limit")
        print(
            f"{report.bodies} bodies x {args.seconds:g} s on the {report.servo} servo: "
            f"{len(report.failures)} blew up; {len(report.overshooting)} of "
            f"{report.random_bodies} random bodies ({100 * report.overshoot_fraction:.1f} %) had "
            f"a hinge more than {OVERSHOOT_LIMIT_DEG:g} deg past a limit "
            f"({report.wall_s:.0f} s wall clock)"
        )
    return 1 if report.failures or report.overshoot_fraction > OVERSHOOT_TARGET else 0


def cmd_study(args: argparse.Namespace) -> int:
    """Run (or continue) a thesis study; exit status 2 while tasks are left (--max-tasks).

    With --interim nothing runs: the report of the runs finished so far goes to OUT/interim.
    """
    from sim.study.runner import run_study

    command = f"python -m sim study {args.name} --scale {args.scale}"
    for flag, value in (
        ("--backend", args.backend if args.backend != "local" else None),
        ("--address", args.address),
        ("--out", args.out),
        ("--workers", args.workers),
        ("--config", args.config),
    ):
        if value is not None:
            command += f" {flag} {value}"
    if args.interim:
        from sim.study.interim import interim_report

        config = Path(args.config) if args.config else None
        out = Path(args.out) if args.out else None
        report = interim_report(args.name, args.scale, out, config, command + " --interim")
        print(f"interim report {report}")
        return 0
    outcome = run_study(
        args.name,
        args.scale,
        args.backend,
        args.address,
        Path(args.out) if args.out else None,
        args.workers,
        args.max_tasks,
        Path(args.config) if args.config else None,
        command,
    )
    print(f"results {outcome.database}" + (f"; report {outcome.report}" if outcome.report else ""))
    return 0 if outcome.complete else 2


def cmd_export(args: argparse.Namespace) -> int:
    """A results store's tables as CSV or Parquet files (sim.study.export)."""
    from sim.study.export import export_results

    out = Path(args.out) if args.out else None
    for path in export_results(Path(args.results), args.format, out):
        print(path)
    return 0


def cmd_fidelity(args: argparse.Namespace) -> int:
    """RL PoWER A in the twin next to Table 4.3 (sim.study.rlpower.fidelity)."""
    from sim.study.rlpower.fidelity import fidelity_lines, fidelity_report
    from sim.study.runner import run_study
    from sim.study.store import stored_results

    if args.results:
        folder = Path(args.results)
    else:
        folder = Path(args.out)
        command = f"python -m sim fidelity --out {args.out}"
        outcome = run_study(
            "rlpower",
            args.scale,
            out=folder,
            workers=args.workers,
            config_file=Path(args.config) if args.config else None,
            command=command,
        )
        if not outcome.complete:
            return 2
    meta, results = stored_results(folder / "results.sqlite")
    if meta["study"] != "rlpower":
        raise ValueError(f"{folder}: results of study {meta['study']!r}, not rlpower")
    params = meta["params"]
    report = fidelity_report(params["robots"], results, params["evaluations"])
    if args.json:
        print(json.dumps(report.to_json()))
    else:
        for line in fidelity_lines(report, params["servo"], params["gait_period_s"]):
            print(line)
    return 0


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of `python -m sim`."""
    parser = argparse.ArgumentParser(prog="python -m sim", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True)
    from sim.life.cli import register as register_life

    register_life(sub)  # the main job first

    run = sub.add_parser("run", help="walk a robot with a brain")
    run.add_argument("genome", help="genome file or zoo name (e.g. spider9)")
    run.add_argument(
        "--brain",
        choices=BRAIN_KINDS,
        default="sine",
        help="sine (a travelling wave, default), spline (random control points), cpg (random)",
    )
    run.add_argument(
        "--seconds", type=positive_number, default=10.0, help="simulated seconds (default 10)"
    )
    run.add_argument("--video", help="write a video of the gait (.mp4 or .gif)")
    run.add_argument("--direct", action="store_true", help="brain straight to the joints")
    run.add_argument("--arena", action="store_true", help="the thesis arena, not a plane")
    run.add_argument("--seed", type=int, default=0, help="seed of a random brain (default 0)")
    run.add_argument("--marker", type=int, default=1, help="the robot's marker id (default 1)")
    run.add_argument("--json", action="store_true", help="one JSON object instead of a line")
    add_twin_options(run)
    run.set_defaults(func=cmd_run)

    learn = sub.add_parser("learn", help="onboard RL PoWER in the twin")
    learn.add_argument("genome", help="genome file or zoo name")
    learn.add_argument(
        "--algorithm", choices=ALGORITHMS, default="D", help="RL PoWER variant (default D)"
    )
    learn.add_argument(
        "--evaluations", type=positive_count, default=30, help="evaluation windows (default 30)"
    )
    learn.add_argument(
        "--eval-seconds", type=positive_number, default=30.0, help="seconds per window (default 30)"
    )
    learn.add_argument("--seed", type=int, default=0, help="the learner's seed (default 0)")
    learn.add_argument("--arena", action="store_true", help="the thesis arena, not a plane")
    learn.add_argument(
        "--json", action="store_true", help="one JSON line per evaluation (with plausibility)"
    )
    add_twin_options(learn)
    learn.set_defaults(func=cmd_learn)

    bench = sub.add_parser("bench", help="real-time factors")
    bench.add_argument(
        "--seconds",
        type=positive_number,
        default=30.0,
        help="simulated s per single run (default 30)",
    )
    bench.add_argument(
        "--crowd-seconds",
        type=positive_number,
        default=10.0,
        help="simulated s of the 30-robot world (default 10)",
    )
    bench.add_argument("--json", action="store_true", help="one JSON object")
    add_twin_options(bench, gait=False)
    bench.set_defaults(func=cmd_bench)

    servo = sub.add_parser("servo-test", help="measure a servo model on a one-hinge rig")
    servo.add_argument("--json", action="store_true", help="one JSON object")
    add_twin_options(servo, gait=False)
    servo.set_defaults(func=cmd_servo_test)

    _add_export(sub, "urdf", "URDF", cmd_urdf)
    _add_export(sub, "mjcf", "MJCF (MuJoCo scene)", cmd_mjcf)

    stability = sub.add_parser("stability", help="random bodies must not blow up")
    stability.add_argument("--bodies", type=int, default=1000, help="random bodies (default 1000)")
    stability.add_argument(
        "--seconds", type=positive_number, default=30.0, help="simulated s per body (default 30)"
    )
    stability.add_argument(
        "--first-seed", type=int, default=0, help="seed of the first random body (default 0)"
    )
    stability.add_argument(
        "--workers", type=positive_count, default=1, help="processes (default 1)"
    )
    stability.add_argument("--no-zoo", action="store_true", help="skip the zoo robots")
    stability.add_argument("--json", action="store_true", help="one JSON object")
    add_twin_options(stability, gait=False)
    stability.set_defaults(func=cmd_stability)

    fidelity = sub.add_parser(
        "fidelity", help="RL PoWER A on the ch. 4 robots next to the thesis's Table 4.3"
    )
    fidelity.add_argument("--json", action="store_true", help="one JSON object")
    fidelity.add_argument(
        "--results", help="an rlpower results folder to read instead of running (its A runs)"
    )
    fidelity.add_argument(
        "--out", default="study-out/rlpower-fidelity", help="results folder of the run"
    )
    fidelity.add_argument(
        "--scale", default="fidelity", help="scale of the rlpower config (default fidelity)"
    )
    fidelity.add_argument("--config", help="another rlpower config file")
    fidelity.add_argument(
        "--workers", type=positive_count, help="worker processes (default: all cores)"
    )
    fidelity.set_defaults(func=cmd_fidelity)

    from sim.study.export import FORMATS
    from sim.study.names import BACKENDS, STUDY_NAMES

    study = sub.add_parser(
        "study",
        help="run a thesis study (config files in sim/study/configs), or export its results",
    )
    studies = study.add_subparsers(
        dest="name", required=True, help="a study (thesis chapter), or export to tables"
    )
    for name in STUDY_NAMES:
        one = studies.add_parser(name, help=f"run study {name}")
        one.add_argument("--scale", default="ci", help="a scale of the config file (ci, paper...)")
        one.add_argument(
            "--backend",
            choices=BACKENDS,
            default="local",
            help="local (a process pool, default) or ray (a cluster)",
        )
        one.add_argument("--address", help="Ray cluster address (ray backend)")
        one.add_argument("--out", help="results folder (default study-out/NAME-SCALE)")
        one.add_argument(
            "--workers", type=positive_count, help="worker processes (default: all cores)"
        )
        one.add_argument("--max-tasks", type=positive_count, help="stop after this many new tasks")
        one.add_argument("--config", help="another config file for the study")
        one.add_argument(
            "--interim",
            action="store_true",
            help="run nothing: write the report of the runs finished so far to OUT/interim",
        )
        one.set_defaults(func=cmd_study)
    export = studies.add_parser(
        "export", help="a results store as CSV or Parquet tables (tasks, one per record kind)"
    )
    export.add_argument("results", help="a results folder, or its results.sqlite")
    export.add_argument("--format", choices=FORMATS, default="csv", help="csv (default) or parquet")
    export.add_argument("--out", help="folder of the tables (default: export/ beside the store)")
    export.set_defaults(func=cmd_export)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point; errors are one line naming what is wrong."""
    args = build_parser().parse_args(argv)
    try:
        status: int = args.func(args)
    except ERRORS as error:
        print(f"sim {args.command}: {error}", file=sys.stderr)
        return 1
    return status
