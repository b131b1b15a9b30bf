"""The rules a life run's robots live by, next to the thesis's ch. 5 (Table 5.3).

Two rule sets: `THESIS` is ch. 5 as written (`sim life --thesis-settings`), `STEERING` is
this run's default. Every difference between them is a departure from the thesis, listed with
its reason by `departures()`; `sim life --help`, the run's summary and sim/README.md show
that table, so it cannot drift from what the code does.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field

from firmware.config import FitnessConfig, NavigationConfig
from firmware.learning.rlpower import VARIANTS

# The parents' budget: one hour of simulated life (120 windows of 30 s). The thesis's robots
# crossed its arena after about 30 evaluations, 20-30 min (§5.4.2); Table 5.3 allows 1,000.
DEFAULT_MAX_SIM_S = 3600.0
DEFAULT_CHILD_S = 600.0  # how long the newborn learns (simulated s)


@dataclass(frozen=True)
class LifeRules:
    """What the parents' firmware and the arena's operator do in a life run."""

    name: str
    evaluation_s: float  # one RL PoWER evaluation window (s)
    fitness: FitnessConfig  # the robots' [fitness]
    reward_memory: float  # RL PoWER: ranked rewards fade by this per evaluation (1: thesis)
    variant: str  # RL PoWER variant (Table 5.3: B, two tournament parents)
    operator_rights: bool  # the operator sets a robot upright that lies on its side or back
    wait_for_mate_s: float | None  # how long a fertile robot stands still; None: until the end
    # the robots' [navigation] (off: the thesis's robots)
    navigation: NavigationConfig = field(default_factory=NavigationConfig)

    def __post_init__(self) -> None:
        if self.variant not in VARIANTS:
            raise ValueError(f"variant {self.variant!r} is not one of {', '.join(VARIANTS)}")
        if not 0.0 < self.reward_memory <= 1.0:
            raise ValueError(f"reward_memory = {self.reward_memory} must be in (0, 1]")
        if not (math.isfinite(self.evaluation_s) and self.evaluation_s > 0.0):
            raise ValueError(f"evaluation_s = {self.evaluation_s} must be > 0")
        wait = self.wait_for_mate_s
        if wait is not None and not (math.isfinite(wait) and wait >= 0.0):
            raise ValueError(f"wait_for_mate_s = {wait} must be >= 0")

    def replace(self, **changes: object) -> LifeRules:
        """These rules with some values changed (the command line's overrides)."""
        return dataclasses.replace(self, **changes)  # type: ignore[arg-type]

    def fitness_text(self) -> str:
        """The fitness in a few words."""
        f = self.fitness
        if f.form == "speed6":
            return "eq. 5.3: (100 x displacement / duration)^6"
        terms = [
            f"{weight:g} {name}"
            for weight, name in (
                (f.path, "path"),
                (f.displacement, "displacement"),
                (f.light, f"light {f.light_term}"),
                (f.towards_light, "m towards the LEDs (eq. 6.2, >= 0)"),
            )
            if weight
        ]
        return " + ".join(terms) or "0"

    def navigation_text(self) -> str:
        """How the robot gets to the LEDs, in a few words."""
        nav = self.navigation
        if nav.mode == "off":
            return "every window learns; the LEDs are found by the walk the fitness rewards"
        return (
            f"learns {nav.learn_windows} windows (and on until a gait walks "
            f"{1000 * nav.walk_m_s:g} mm/s), tries {nav.reversals} gaits backwards, then "
            f"walks its measured gaits towards the LEDs by the arena's pose (repertoire "
            f"planner; {nav.relearn_windows} more learning windows after {nav.stall_s:g} s "
            f"without getting on; up to {nav.headings} times {nav.heading_windows} windows "
            "learning a gait for a heading none of its gaits walks, ch. 6)"
        )

    def wait_text(self) -> str:
        """How long a fertile robot waits for a mate."""
        wait = self.wait_for_mate_s
        return "until the run ends" if wait is None else f"{wait:g} s, then walks on"


# Ch. 5 as written: Table 5.3 (30 s windows, variant B: two parents by binary tournament,
# splines 3 -> 20 points, variance 0.008 decaying by 0.98) with eq. 5.3's reward. The thesis
# names no operator help and no rule for how long a fertile robot waits.
THESIS = LifeRules(
    name="thesis ch. 5",
    evaluation_s=30.0,
    fitness=FitnessConfig(form="speed6"),
    reward_memory=1.0,
    variant="B",
    operator_rights=False,
    wait_for_mate_s=None,
)

# This run's default: the thesis's learner, windows and reward (eq. 5.3), then navigation to
# the LEDs with the gaits learned (firmware/navigation), and the operator.
STEERING = THESIS.replace(
    name="this run",
    navigation=NavigationConfig(mode="repertoire"),
    operator_rights=True,
)

NAVIGATION_REASON = (
    "an open-loop gait walks one way in the robot's own frame, so a robot gets to the corner "
    "only by choosing gaits by where they take it: learning in every window with eq. 5.3, 2 "
    "of 8 parents reached the LEDs in an hour (sim life --thesis-settings --seeds 1-4); "
    "with the walk towards the LEDs as the reward, 11 of 20 (sim life --seeds 1-10); with "
    "this navigation, 20 of 20 (16 of 20 before it learned headings; the same sweep; "
    "firmware/navigation/README.md)"
)
# Why each departure: what was measured (sim/README.md, "sim life", has the figures).
REASONS = {
    "navigation": NAVIGATION_REASON,
    "reward memory": "asked for on the command line",
    "operator help": "a robot on its side or back has its marker and photocell turned away, "
    "so it can be neither tracked nor made fertile (on the first twin, camera seed 1 failed "
    "without it); docs/arena-setup.md has the lab right it",
    "mate wait": "asked for on the command line",
}


def rows(ours: LifeRules, thesis: LifeRules = THESIS) -> list[tuple[str, str, str, str]]:
    """(setting, thesis, this run, reason) for each setting; the reason is '' where equal."""
    table = [
        (
            "evaluation",
            f"{thesis.evaluation_s:g} s",
            f"{ours.evaluation_s:g} s",
            thesis.evaluation_s == ours.evaluation_s,
        ),
        (
            "learner",
            f"RL PoWER {thesis.variant}",
            f"RL PoWER {ours.variant}",
            thesis.variant == ours.variant,
        ),
        (
            "fitness",
            thesis.fitness_text(),
            ours.fitness_text(),
            thesis.fitness == ours.fitness,
        ),
        (
            "navigation",
            thesis.navigation_text(),
            ours.navigation_text(),
            thesis.navigation == ours.navigation,
        ),
        (
            "reward memory",
            f"{thesis.reward_memory:g}",
            f"{ours.reward_memory:g}",
            thesis.reward_memory == ours.reward_memory,
        ),
        (
            "operator help",
            "rights fallen robots" if thesis.operator_rights else "none stated",
            "rights fallen robots" if ours.operator_rights else "none",
            thesis.operator_rights == ours.operator_rights,
        ),
        # The thesis does not say how long a fertile robot waits for a mate.
        (
            "mate wait",
            f"not stated ({thesis.wait_text()} here)",
            ours.wait_text(),
            thesis.wait_for_mate_s == ours.wait_for_mate_s,
        ),
    ]
    return [
        (name, theirs, mine, "" if same else REASONS.get(name, "asked for"))
        for name, theirs, mine, same in table
    ]


def departures_table(ours: LifeRules) -> list[str]:
    """The thesis-vs-run table as Markdown lines."""
    lines = [
        "| setting | thesis ch. 5 / Table 5.3 | " + ours.name + " | why |",
        "|---|---|---|---|",
    ]
    for name, theirs, mine, why in rows(ours):
        lines.append(f"| {name} | {theirs} | {mine} | {why or 'same'} |")
    return lines


def departures_text(ours: LifeRules) -> list[str]:
    """The same table for a terminal: one line per setting, departures marked."""
    lines = []
    for name, theirs, mine, why in rows(ours):
        if why:
            lines.append(f"  * {name}: thesis {theirs}; here {mine} ({why})")
        else:
            lines.append(f"    {name}: {mine} (the thesis's: {theirs})")
    return lines
