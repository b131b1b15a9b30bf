"""`python -m sim life`: arguments and the command (registered by sim.cli)."""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path
from typing import Any

from firmware.config import DEFAULT_WAIT_FOR_MATE_S
from sim.twin.options import add_twin_options

DEFAULT_OUT = Path("life-out")


def _seconds(text: str) -> float:
    value = float(text)
    if not (math.isfinite(value) and value > 0):
        raise argparse.ArgumentTypeError(f"{text}: must be a number of seconds > 0")
    return value


def _non_negative(text: str) -> float:
    value = float(text)
    if not (math.isfinite(value) and value >= 0):
        raise argparse.ArgumentTypeError(f"{text}: must be a number >= 0")
    return value


def register(sub: Any) -> None:
    """Add the `life` command to sim's subparsers."""
    life = sub.add_parser(
        "life",
        help="the main job: the whole Triangle of Life in the twin (learn, mate, build, birth)",
        description="Two robots (Listings 5.1/5.2) learn to walk to the LEDs with their real "
        "firmware, mate through the real arena server, and the child is built and born.",
    )
    life.add_argument("--out", type=Path, default=DEFAULT_OUT, help="folder for everything")
    life.add_argument("--seed", type=int, default=2, help="makes the run repeatable")
    life.add_argument(
        "--fast", action="store_true", help="ground-truth tracking instead of the camera"
    )
    life.add_argument("--json", action="store_true", help="last line: a JSON summary")
    life.add_argument(
        "--budget",
        type=_seconds,
        default=1200.0,
        help="compute seconds the parents have to make a child (default 1200)",
    )
    life.add_argument(
        "--max-sim",
        type=_seconds,
        default=3600.0,
        help="simulated seconds the parents have to make a child (default 3600)",
    )
    life.add_argument(
        "--eval-seconds", type=_seconds, default=20.0, help="evaluation window (default 20)"
    )
    life.add_argument(
        "--child-seconds",
        type=_seconds,
        default=300.0,
        help="simulated seconds the child learns after its birth (default 300)",
    )
    life.add_argument(
        "--start",
        choices=("far", "near", "mating-area"),
        default="far",
        help="far: > 2 m from the LEDs (default); near: about 1 m (shortened tests); "
        "mating-area: both parents start in the mating area (the walk there is skipped)",
    )
    life.add_argument(
        "--full-render-every",
        type=int,
        default=0,
        help="camera: re-render the whole scene every N frames (0: markers on a rendered arena)",
    )
    life.add_argument(
        "--light-weight",
        type=_non_negative,
        default=None,
        help="weight of the light gain in the fitness "
        "(default: sim.life.robot.LIFE_LIGHT_WEIGHT, 30)",
    )
    life.add_argument(
        "--wait-for-mate",
        type=_non_negative,
        default=None,
        help="simulated seconds a fertile robot stands still for a mate (default: until the "
        f"run ends; the firmware's own default is {DEFAULT_WAIT_FOR_MATE_S:g}; 0: it keeps "
        "walking)",
    )
    life.add_argument(
        "--reward-memory",
        type=float,
        default=None,
        help="RL PoWER: ranked rewards fade by this factor per evaluation, in (0, 1] "
        "(default: sim.life.robot.LIFE_REWARD_MEMORY; 1 = the thesis's learner)",
    )
    life.add_argument(
        "--variant",
        choices=("A", "B", "C", "D"),
        default="B",
        help="RL PoWER variant of the robots' learners (default B, the 2016 robots')",
    )

    add_twin_options(life)
    life.set_defaults(gait_period=None)  # the build packs' robot.toml unless asked
    life.set_defaults(func=cmd_life)


def cmd_life(args: argparse.Namespace) -> int:
    """Run the life cycle; 0 when a child was born, built and moved."""
    from sim.life.report import learning_plot, summary_json, summary_lines
    from sim.life.run import LifeOptions, LifeRun

    options = LifeOptions(
        out=args.out,
        seed=args.seed,
        fast=args.fast,
        budget_s=args.budget,
        max_sim_s=args.max_sim,
        evaluation_s=args.eval_seconds,
        child_s=args.child_seconds,
        start=args.start,
        full_render_every=max(0, args.full_render_every),
        wait_for_mate_s=args.wait_for_mate,
        **({} if args.light_weight is None else {"light_weight": args.light_weight}),
        variant=args.variant,
        **({} if args.reward_memory is None else {"reward_memory": args.reward_memory}),
        servo=args.servo,
        gait_period_s=args.gait_period,
    )
    run = LifeRun(options, lambda line: print(line, flush=True))
    status = run.run()
    plot = learning_plot(run, args.out / "learning-curves.png") if run.robots else None
    for line in summary_lines(run, plot):
        print(line)
    summary = summary_json(run, plot)
    (args.out / "summary.json").write_text(json.dumps(summary, indent=2) + "\n")
    if args.json:
        print(json.dumps(summary), flush=True)
    if status != 0:
        print(f"sim life: {run.failure}", file=sys.stderr)
    return status
