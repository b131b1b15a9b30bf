"""Study `online-offline`'s parameters: one scale of configs/online_offline.toml, checked."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

from sim.study.config import ScaleTable, StudyConfigError
from sim.study.online_offline.gait_genes import GaitGenes
from sim.study.params import JsonParams

SCENARIOS = ("offline-15+15", "offline-15+1", "online", "baseline-selection", "baseline-random")
KEYS = (
    "scenarios",
    "repetitions",
    "births",
    "population",
    "tournament",
    "insertion_s",
    "evaluation_s",
    "birth_interval_s",
    "cull_interval_s",
    "cull_fraction",
    "min_robots",
    "max_robots",
    "purge_fraction",
    "birth_radius_m",
    "min_spacing_m",
    "diversity_every",
    "seed",
    "gait",
)
GAIT_KEYS = ("period_min_s", "period_max_s", "mutation_p", "mutation_sigma")


@dataclass(frozen=True)
class OnlineOfflineParams(JsonParams):
    """One scale: scenarios x repetitions of `births` births (thesis ch. 3, §3.5)."""

    scenarios: tuple[str, ...]
    servo: str
    repetitions: int
    births: int  # the initial population included
    population: int
    tournament: int
    insertion_s: float
    evaluation_s: float
    birth_interval_s: float  # online
    cull_interval_s: float  # online
    cull_fraction: float  # online: culled below this x the mature mean
    min_robots: int
    max_robots: int
    purge_fraction: float  # online: the share culled at max_robots
    birth_radius_m: float
    min_spacing_m: float
    diversity_every: int  # births between tree-edit-distance diversities
    seed: int
    gait: Mapping[str, float]  # GaitGenes overrides


def parse_params(table: ScaleTable) -> OnlineOfflineParams:
    """Checked parameters of one scale."""
    table.check_keys(KEYS)
    gait = table.get("gait", dict, {"period_min_s": 0.5})
    unknown = sorted(set(gait) - set(GAIT_KEYS))
    if unknown:
        raise StudyConfigError(f"{table.where}.gait: unknown key {unknown[0]!r}")
    try:
        GaitGenes(**{k: float(v) for k, v in gait.items()})
    except (TypeError, ValueError) as error:
        raise StudyConfigError(f"{table.where}.gait: {error}") from None
    params = OnlineOfflineParams(
        scenarios=table.strings("scenarios", SCENARIOS),
        servo=table.servo(),
        repetitions=table.count("repetitions"),
        births=table.count("births"),
        population=table.count("population", 15, low=2),
        tournament=table.count("tournament", 4),
        insertion_s=table.positive("insertion_s", 3.0),
        evaluation_s=table.positive("evaluation_s", 12.0),
        birth_interval_s=table.positive("birth_interval_s", 15.0),
        cull_interval_s=table.positive("cull_interval_s", 30.0),
        cull_fraction=table.positive("cull_fraction", 0.7),
        min_robots=table.count("min_robots", 8, low=2),
        max_robots=table.count("max_robots", 30, low=2),
        purge_fraction=table.positive("purge_fraction", 0.7),
        birth_radius_m=table.positive("birth_radius_m", 2.0),
        min_spacing_m=table.positive("min_spacing_m", 0.5),
        diversity_every=table.count("diversity_every", 5),
        seed=int(table.get("seed", int)),
        gait={k: float(v) for k, v in gait.items()},
    )
    if params.births <= params.population:
        raise StudyConfigError(f"{table.where}.births: must exceed the population")
    if not params.min_robots <= params.population <= params.max_robots:
        raise StudyConfigError(f"{table.where}: needs min_robots <= population <= max_robots")
    return params
