"""Compute per simulated hour of `sim life`: the camera's ArUco tracking next to `--fast`.

The same seed runs twice at once, as the 10-seed sweep runs its seeds (two at a time on the
2 cores): `python -m sim life --seed S --max-sim M` with the overhead camera, and with
`--fast` (ground-truth poses to the arena). Each process's CPU time (user + system, its arena
server included) comes from its own resource usage; its simulated time from its `--json`
summary (`sim_s`; the runs end at the budget unless a child is born first, and then run the
child's learning too). Printed: wall and CPU seconds of each, CPU seconds per simulated hour,
and camera / fast. The two runs take different paths (the camera's fitnesses differ), so
compare the per-hour figures, not the totals.

Run: .venv/bin/python bench/life_bench.py [--seed 1] [--max-sim 900] [--json]
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any


def _start(seed: int, max_sim: float, fast: bool, out: Path) -> subprocess.Popen[bytes]:
    """One run, its output into OUT.log (a file: a pipe left unread would stall it)."""
    command = [sys.executable, "-m", "sim", "life", "--seed", str(seed), "--max-sim"]
    command += [repr(max_sim), "--json", "--out", str(out)]
    if fast:
        command.append("--fast")
    with out.with_suffix(".log").open("wb") as log:
        return subprocess.Popen(command, stdout=log, stderr=subprocess.STDOUT)


def _summary(output: str) -> dict[str, Any]:
    for line in reversed(output.splitlines()):
        if line.startswith("{"):
            summary: dict[str, Any] = json.loads(line)
            return summary
    raise SystemExit(f"life_bench: a run printed no JSON summary:\n{output[-2000:]}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--max-sim", type=float, default=900.0, help="the parents' budget (s)")
    parser.add_argument("--json", action="store_true", help="one JSON object")
    args = parser.parse_args()
    figures: dict[str, dict[str, float]] = {}
    with tempfile.TemporaryDirectory(prefix="life-bench-") as tmp:
        started = time.monotonic()
        runs = {
            kind: _start(args.seed, args.max_sim, kind == "fast", Path(tmp) / kind)
            for kind in ("camera", "fast")
        }
        for kind, run in runs.items():
            _, _, usage = os.wait4(run.pid, 0)  # its CPU time, and its arena server's
            run.returncode = 0  # reaped here; the run's own exit status is in its summary
            output = (Path(tmp) / f"{kind}.log").read_text(encoding="utf-8")
            sim_s = float(_summary(output)["sim_s"])
            cpu = usage.ru_utime + usage.ru_stime
            figures[kind] = {
                "sim_s": sim_s,
                "cpu_s": round(cpu, 1),
                "cpu_s_per_sim_hour": round(3600.0 * cpu / sim_s, 1),
            }
        wall = time.monotonic() - started
    ratio = figures["camera"]["cpu_s_per_sim_hour"] / figures["fast"]["cpu_s_per_sim_hour"]
    result = {
        "seed": args.seed,
        "max_sim_s": args.max_sim,
        **figures,
        "camera_over_fast": round(ratio, 2),
        "wall_s": round(wall, 1),
    }
    if args.json:
        print(json.dumps(result))
        return
    for kind, f in figures.items():
        print(
            f"{kind:>6}: {f['cpu_s']:7.1f} s CPU for {f['sim_s']:7.1f} simulated s = "
            f"{f['cpu_s_per_sim_hour']:6.1f} s per simulated hour"
        )
    print(f"camera / fast: {ratio:.2f}x (both at once, {wall:.0f} s of wall time)")


if __name__ == "__main__":
    main()
