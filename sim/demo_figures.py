"""`make docs-check` / `make docs-update`: the docs' `make demo` figures, re-made by the command.

README.md and sim/README.md quote `make demo`'s timeline between `<!-- demo-figures -->` and
`<!-- /demo-figures -->`. This module runs the Makefile's own demo command (seed and start
as written there, output to a temporary folder, `--json`), writes the sentence from its
summary and either rewrites the blocks (`--write`) or exits 1 with the difference (`--check`).
Compute time is not quoted in the block: it differs between machines, the timeline does not.
"""

from __future__ import annotations

import argparse
import json
import re
import shlex
import subprocess
import sys
import tempfile
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
DOCS = (Path("README.md"), Path("sim/README.md"))
BLOCK = re.compile(r"(<!-- demo-figures -->)(.*?)(<!-- /demo-figures -->)", re.DOTALL)


class DocsFiguresError(RuntimeError):
    """The demo command, its summary or a doc's block is not as this module expects."""


def demo_arguments(makefile: Path) -> list[str]:
    """`sim life`'s arguments in the Makefile's `demo:` recipe, without `--out`."""
    recipe = re.search(r"^demo:.*\n\t(.*)$", makefile.read_text(), re.MULTILINE)
    if recipe is None:
        raise DocsFiguresError(f"{makefile}: no `demo:` target with a recipe line")
    words = shlex.split(recipe.group(1))
    if "-m" not in words or words[words.index("-m") + 1 : words.index("-m") + 3] != [
        "sim",
        "life",
    ]:
        raise DocsFiguresError(f"{makefile}: the demo recipe is not `python -m sim life`")
    args = words[words.index("-m") + 3 :]
    if "--out" in args:
        at = args.index("--out")
        del args[at : at + 2]
    return args


def run_demo(args: Sequence[str]) -> dict[str, Any]:
    """Run `sim life ARGS --json` in a temporary folder; its summary."""
    with tempfile.TemporaryDirectory(prefix="demo-figures-") as out:
        command = [sys.executable, "-m", "sim", "life", *args, "--out", out, "--json"]
        print("running: " + shlex.join(command[1:]), file=sys.stderr, flush=True)
        done = subprocess.run(command, cwd=ROOT, capture_output=True, text=True, check=False)
    lines = done.stdout.strip().splitlines()
    if not lines:
        raise DocsFiguresError(f"sim life printed nothing (exit {done.returncode}): {done.stderr}")
    summary: dict[str, Any] = json.loads(lines[-1])
    return summary


@dataclass(frozen=True)
class DemoFigures:
    """What the docs quote of a demo run: the parents' first fertile times, the child's."""

    seed: int
    fertile_s: Mapping[str, float | None]
    child_s: float | None
    child_moved_m: float | None
    child_lived_s: float | None

    @classmethod
    def from_summary(cls, summary: Mapping[str, Any], seed: int) -> DemoFigures:
        try:
            fertile = summary["fertile_at_s"]
            return cls(
                seed,
                {name: fertile[name] for name in summary["parent_names"]},
                summary["child_born_s"],
                summary["child_moved_m"],
                summary["child_lived_s"],
            )
        except KeyError as missing:
            raise DocsFiguresError(f"the demo's summary has no {missing}") from None

    def sentence(self) -> str:
        """The quoted figures as one sentence (the block's text)."""
        fertile = sorted(self.fertile_s.items(), key=lambda item: (item[1] is None, item[1]))
        parts = [
            f"the {name} {'never turns fertile' if t is None else f'is fertile after {t:.0f} s'}"
            for name, t in fertile
        ]
        text = f"With seed {self.seed} " + " and ".join(parts) + " of simulated life"
        if self.child_s is None:
            return text + "; no child is made."
        walk = (
            ""
            if self.child_moved_m is None or self.child_lived_s is None
            else f" and moves {self.child_moved_m:.2f} m in its {self.child_lived_s:.0f} s"
        )
        return text + f"; the child is born at {self.child_s:.0f} s{walk}."


def seed_of(args: Sequence[str]) -> int:
    """The `--seed` of the demo command (sim life's default, 2, when absent)."""
    return int(args[list(args).index("--seed") + 1]) if "--seed" in args else 2


def rewrite(text: str, sentence: str, where: str) -> str:
    """`text` with every demo-figures block holding `sentence`."""
    if BLOCK.search(text) is None:
        raise DocsFiguresError(f"{where}: no <!-- demo-figures --> block")
    return BLOCK.sub(lambda m: m.group(1) + sentence + m.group(3), text)


def stale_docs(root: Path, sentence: str, write: bool) -> list[str]:
    """The docs whose blocks differ from `sentence` (rewritten when `write`)."""
    stale = []
    for doc in DOCS:
        path = root / doc
        text = path.read_text()
        new = rewrite(text, sentence, str(doc))
        if new != text:
            stale.append(str(doc))
            if write:
                path.write_text(new)
    return stale


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m sim.demo_figures", description=__doc__)
    mode = parser.add_mutually_exclusive_group(required=True)
    mode.add_argument("--check", action="store_true", help="exit 1 when a doc's figures differ")
    mode.add_argument("--write", action="store_true", help="rewrite the docs' figures")
    parser.add_argument(
        "--summary",
        type=Path,
        help="a demo run's summary.json (e.g. demo-out/summary.json) instead of a new run",
    )
    args = parser.parse_args(argv)
    demo = demo_arguments(ROOT / "Makefile")
    summary = json.loads(args.summary.read_text()) if args.summary else run_demo(demo)
    sentence = DemoFigures.from_summary(summary, seed_of(demo)).sentence()
    print(f"make demo: {sentence}")
    stale = stale_docs(ROOT, sentence, args.write)
    for doc in stale:
        print(f"{doc}: {'rewritten' if args.write else 'differs from the run'}")
    return 1 if stale and args.check else 0


if __name__ == "__main__":
    raise SystemExit(main())
