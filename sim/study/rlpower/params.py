"""Study `rlpower`'s parameters: one scale of configs/rlpower.toml, checked."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from firmware.learning.rlpower import VARIANTS, RLPowerConfig
from genome.zoo import CH4_SUITE
from sim.study.config import ScaleTable, StudyConfigError
from sim.study.params import JsonParams

ZOO_SUITE = CH4_SUITE
KEYS = (
    "robots",
    "gait_period_s",
    "algorithms",
    "runs",
    "evaluations",
    "evaluation_s",
    "settle_s",
    "seed",
    "epochs",
    "correction",
    "rlpower",
)
FIXED_RLPOWER = ("variant", "max_evaluations", "period_s")
CORRECTIONS = ("bonferroni", "holm", "none")


@dataclass(frozen=True)
class RLPowerParams(JsonParams):
    """One scale: robots x algorithms x runs of `evaluations` online evaluations."""

    robots: tuple[str, ...]
    servo: str
    gait_period_s: float
    algorithms: tuple[str, ...]
    runs: int
    evaluations: int
    evaluation_s: float
    settle_s: float
    seed: int
    epochs: int  # equal slices of a run (Figure 4.3)
    correction: str  # multiple-test correction of the report's tests
    rlpower: Mapping[str, Any]  # the learner's settings the file overrides

    def learner_config(self, algorithm: str) -> RLPowerConfig:
        """The learner of one algorithm (variant) at this scale."""
        return RLPowerConfig.from_json(
            {
                **self.rlpower,
                "variant": algorithm,
                "max_evaluations": self.evaluations,
                "period_s": self.gait_period_s,
            }
        )


def parse_params(table: ScaleTable) -> RLPowerParams:
    """Checked parameters of one scale."""
    table.check_keys(KEYS)
    overrides = table.get("rlpower", dict, {"initial_size": 2})
    for key in FIXED_RLPOWER:
        if key in overrides:
            where = f"{table.where}.rlpower.{key}"
            if key == "period_s":
                raise StudyConfigError(f"{where}: the gait period is the scale's gait_period_s")
            raise StudyConfigError(f"{where}: set by the study, not the file")
    evaluations = table.count("evaluations")
    try:
        RLPowerConfig.from_json({**overrides, "max_evaluations": evaluations})
    except ValueError as error:
        raise StudyConfigError(f"{table.where}.rlpower: {error}") from None
    params = RLPowerParams(
        robots=table.strings("robots", ZOO_SUITE),
        servo=table.servo(),
        gait_period_s=table.positive("gait_period_s"),
        algorithms=table.strings("algorithms", VARIANTS),
        runs=table.count("runs"),
        evaluations=evaluations,
        evaluation_s=table.positive("evaluation_s"),
        settle_s=table.number("settle_s", 1.0),
        seed=int(table.get("seed", int)),
        epochs=table.count("epochs", 10),
        correction=str(table.get("correction", str, "bonferroni")),
        rlpower=dict(overrides),
    )
    if params.correction not in CORRECTIONS:
        raise StudyConfigError(f"{table.where}.correction: bonferroni, holm or none")
    return params
