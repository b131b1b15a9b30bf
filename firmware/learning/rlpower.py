"""RL PoWER gait learning on cyclic splines, variants A-D (see README.md)."""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from firmware.brains.gait_period import DEFAULT_PERIOD_S
from firmware.brains.json_fields import (
    as_float,
    as_float_rows,
    as_int,
    as_list,
    field,
    require_kind,
    require_object,
)
from firmware.brains.spline import SplinePolicy, resample_all
from firmware.learning.random_state import generator_from_state, generator_state, make_generator

STATE_KIND = "rlpower"
VARIANTS = ("A", "B", "C", "D")


@dataclass(frozen=True)
class RLPowerConfig:
    """RL PoWER settings; defaults are the thesis' chapter 4 values (see `proof_of_concept`)."""

    variant: str = "A"
    ranking_size: int = 10  # k
    variance: float = 0.008  # initial exploration variance sigma^2
    variance_decay: float = 0.98  # per evaluation
    initial_value: float = 0.5  # initial control points: initial_value + N(0, initial_sigma)
    initial_sigma: float = math.sqrt(0.008)  # the thesis says N(0, sigma): sigma = sqrt(variance)
    initial_size: int = 2
    max_size: int = 100
    max_evaluations: int = 1000
    growth_interval: int | None = None  # None: round(max_evaluations / (max_size - initial_size))
    epsilon: float = 1e-10
    tau: float = 0.2  # self-adaptation learning rate (C, D)
    period_s: float = DEFAULT_PERIOD_S  # gait period of the proposed splines
    reward_memory: float = 1.0  # ranked rewards are multiplied by this per evaluation
    # The thesis's simulator's start: random policies (initial_value + N(0, sigma)) until k are
    # ranked, and A/B's sigma decays only from then on (portaloffreedom/revolve-brain@acd6015
    # cpp/brain/RLPower.cpp L271-295).
    random_warmup: bool = False

    def __post_init__(self) -> None:
        if self.variant not in VARIANTS:
            raise ValueError(f"rlpower variant: {self.variant!r} is not one of A, B, C, D")
        as_int(self.ranking_size, "rlpower ranking_size", low=1)
        as_float(self.variance, "rlpower variance", low=0.0)
        as_float(self.variance_decay, "rlpower variance_decay", 0.0, 1.0)
        as_float(self.initial_value, "rlpower initial_value", 0.0, 1.0)
        as_float(self.initial_sigma, "rlpower initial_sigma", low=0.0)
        as_int(self.initial_size, "rlpower initial_size", low=1)
        as_int(self.max_size, "rlpower max_size", low=self.initial_size)
        as_int(self.max_evaluations, "rlpower max_evaluations", low=1)
        if self.growth_interval is not None:
            as_int(self.growth_interval, "rlpower growth_interval", low=1)
        as_float(self.epsilon, "rlpower epsilon", low=0.0, low_open=True)
        as_float(self.tau, "rlpower tau", low=0.0)
        as_float(self.period_s, "rlpower period_s", low=0.0, low_open=True)
        as_float(self.reward_memory, "rlpower reward_memory", 0.0, 1.0, low_open=True)
        if not isinstance(self.random_warmup, bool):
            raise ValueError(f"rlpower random_warmup: {self.random_warmup!r} is not true or false")

    @classmethod
    def proof_of_concept(cls, variant: str = "B") -> RLPowerConfig:
        """Table 5.3 (the 2016 robots): 2-parent tournaments, splines 3 -> 20, 1000 evaluations."""
        return cls(variant=variant, initial_size=3, max_size=20, max_evaluations=1000)

    @property
    def two_parents(self) -> bool:
        """Variants B and D: two tournament parents instead of all k."""
        return self.variant in ("B", "D")

    @property
    def self_adaptive(self) -> bool:
        """Variants C and D: one global step size, mutated before every new policy."""
        return self.variant in ("C", "D")

    def growth_every(self) -> int | None:
        """Evaluations between spline growths (None when the spline never grows)."""
        if self.max_size == self.initial_size:
            return None
        if self.growth_interval is not None:
            return self.growth_interval
        return max(1, round(self.max_evaluations / (self.max_size - self.initial_size)))

    def to_json(self) -> dict[str, Any]:
        """All settings as a JSON object."""
        return dataclasses.asdict(self)

    @classmethod
    def from_json(cls, data: Any, where: str = "rlpower config") -> RLPowerConfig:
        """Settings from a JSON object (missing keys take the defaults; unknown keys are errors)."""
        obj = require_object(data, where)
        names = {f.name for f in dataclasses.fields(cls)}
        unknown = sorted(set(obj) - names)
        if unknown:
            raise ValueError(f"{where}: unknown setting(s) {', '.join(unknown)}")
        try:
            return cls(**dict(obj))
        except (TypeError, ValueError) as error:
            raise ValueError(f"{where}: {error}") from None


@dataclass(frozen=True)
class RankedPolicy:
    """A ranked policy: its reward, its control points and the step size that created it."""

    reward: float
    policy: SplinePolicy
    sigma: float


def exploitation_mean(
    current: NDArray[np.float64],
    parents: Sequence[tuple[float, NDArray[np.float64]]],
    epsilon: float,
) -> NDArray[np.float64]:
    """current + sum_i R_i (P_i - current) / (eps + sum_i R_i) over (R_i, P_i) parents."""
    total = np.zeros_like(current)
    rewards = 0.0
    for reward, points in parents:
        rewards += reward
        total += reward * (points - current)
    result: NDArray[np.float64] = current + total / (rewards + epsilon)
    return result


def binary_tournament(count: int, rng: np.random.Generator) -> int:
    """Index of the winner among `count` ranked entries (best first): two distinct, lower wins."""
    if count < 1:
        raise ValueError("binary tournament: empty population")
    if count == 1:
        return 0
    a, b = rng.choice(count, size=2, replace=False)
    return int(min(a, b))


class RLPower:
    """RL PoWER learner over one cyclic spline per active hinge (Learner protocol)."""

    def __init__(
        self,
        hinge_count: int,
        rng: np.random.Generator | int,
        config: RLPowerConfig | None = None,
        initial: SplinePolicy | None = None,
    ) -> None:
        as_int(hinge_count, "rlpower hinge_count", low=1)
        self._config = config if config is not None else RLPowerConfig()
        self._rng = make_generator(rng)
        self._hinges = hinge_count
        self._evaluations = 0
        self._invalid = 0
        self._variance = self._config.variance
        self._ranking: list[RankedPolicy] = []
        self._best: tuple[SplinePolicy, float] | None = None
        self._parents: tuple[int, ...] = ()
        cfg = self._config
        if initial is None:
            shape = (hinge_count, cfg.initial_size)
            noise = self._rng.standard_normal(shape) * cfg.initial_sigma
            points = np.clip(cfg.initial_value + noise, 0.0, 1.0)
            self._current = SplinePolicy(points, cfg.period_s)
        else:
            if initial.hinge_count != hinge_count:
                raise ValueError(
                    f"rlpower initial: {initial.hinge_count} splines for {hinge_count} hinges"
                )
            if initial.period_s != cfg.period_s:
                raise ValueError(
                    f"rlpower initial: period {initial.period_s} s, config says {cfg.period_s} s"
                )
            self._current = initial
        self._sigma = math.sqrt(self._variance)

    @property
    def config(self) -> RLPowerConfig:
        """The settings."""
        return self._config

    @property
    def policy(self) -> SplinePolicy:
        """The policy to evaluate next."""
        return self._current

    @property
    def sigma(self) -> float:
        """The exploration step size that created the current policy."""
        return self._sigma

    @property
    def variance(self) -> float:
        """The decayed variance of the schedule (used by A and B)."""
        return self._variance

    @property
    def evaluations(self) -> int:
        """Number of valid evaluations told so far."""
        return self._evaluations

    @property
    def invalid_evaluations(self) -> int:
        """Number of evaluations discarded as invalid."""
        return self._invalid

    @property
    def done(self) -> bool:
        """Whether the configured number of evaluations is reached (learning may go on)."""
        return self._evaluations >= self._config.max_evaluations

    @property
    def ranking(self) -> tuple[RankedPolicy, ...]:
        """The k best policies so far, best first (re-interpolated to the current size)."""
        return tuple(self._ranking)

    @property
    def last_parents(self) -> tuple[int, ...]:
        """Ranking indices used by the last exploitation step (all k, or two tournament winners)."""
        return self._parents

    def ask(self) -> dict[str, Any]:
        """The current policy as a spline brain genome."""
        return self._current.to_json()

    def tell(self, fitness: float | None) -> None:
        """Reward (>= 0) of the current policy, or None to discard an invalid evaluation."""
        if fitness is None:
            self._invalid += 1
            return
        reward = as_float(fitness, "rlpower reward", low=0.0)
        cfg = self._config
        self._evaluations += 1
        if self._best is None or reward > self._best[1]:
            self._best = (self._current, reward)
        if cfg.reward_memory < 1.0:
            self._ranking = [
                RankedPolicy(p.reward * cfg.reward_memory, p.policy, p.sigma) for p in self._ranking
            ]
        self._rank(RankedPolicy(reward, self._current, self._sigma))

        every = cfg.growth_every()
        size = self._current.size
        if every is not None and size < cfg.max_size and self._evaluations % every == 0:
            self._grow(size + 1)

        # Every variant draws the same random numbers in the same order (tournaments, sigma
        # mutation, exploration noise) and uses what it needs: with one seed, A-D see common
        # random numbers and differ only in their operators.
        count = len(self._ranking)
        winners = (binary_tournament(count, self._rng), binary_tournament(count, self._rng))
        mutation = float(self._rng.standard_normal())
        warming_up = cfg.random_warmup and count < cfg.ranking_size
        if cfg.random_warmup and not warming_up:
            self._variance *= cfg.variance_decay  # the simulator decays sigma before its use
        # C/D: sigma' = sigma exp(tau N(0,1)) before each new policy (eq. 4.5; the simulator's
        # RLPower.cpp L264-270: one sigma for the run, not recombined from the parents).
        if cfg.self_adaptive:
            sigma = self._sigma * math.exp(cfg.tau * mutation)
        else:
            sigma = math.sqrt(self._variance)
        current = self._current.points
        if warming_up:
            self._parents = ()
            mean = np.full_like(current, cfg.initial_value)
        else:
            self._parents = winners if cfg.two_parents else tuple(range(count))
            parents = [self._ranking[i] for i in self._parents]
            mean = exploitation_mean(
                current, [(p.reward, p.policy.points) for p in parents], cfg.epsilon
            )
        noise = self._rng.standard_normal(current.shape) * sigma
        self._current = SplinePolicy(np.clip(mean + noise, 0.0, 1.0), cfg.period_s)
        self._sigma = sigma
        if not cfg.random_warmup:
            self._variance *= cfg.variance_decay

    def best(self) -> tuple[dict[str, Any], float] | None:
        """The best policy evaluated so far (as it was evaluated) and its reward."""
        if self._best is None:
            return None
        return self._best[0].to_json(), self._best[1]

    def _rank(self, entry: RankedPolicy) -> None:
        """Insert after the entries with an equal or better reward; keep the k best."""
        position = sum(1 for p in self._ranking if p.reward >= entry.reward)
        self._ranking.insert(position, entry)
        del self._ranking[self._config.ranking_size :]

    def _grow(self, size: int) -> None:
        """Re-interpolate the current and all ranked policies onto `size` control points."""
        resampled = resample_all([self._current, *(p.policy for p in self._ranking)], size)
        self._current = resampled[0]
        self._ranking = [
            RankedPolicy(p.reward, policy, p.sigma)
            for p, policy in zip(self._ranking, resampled[1:], strict=True)
        ]

    def state(self) -> dict[str, Any]:
        """Everything needed to resume, as a JSON-compatible object."""
        best = None
        if self._best is not None:
            best = {"reward": self._best[1], "points": self._best[0].points.tolist()}
        return {
            "kind": STATE_KIND,
            "config": self._config.to_json(),
            "hinge_count": self._hinges,
            "evaluations": self._evaluations,
            "invalid_evaluations": self._invalid,
            "variance": self._variance,
            "current": {"points": self._current.points.tolist(), "sigma": self._sigma},
            "ranking": [
                {"reward": p.reward, "points": p.policy.points.tolist(), "sigma": p.sigma}
                for p in self._ranking
            ],
            "best": best,
            "last_parents": list(self._parents),
            "rng": generator_state(self._rng),
        }

    @classmethod
    def from_state(cls, state: Any, where: str = "rlpower state") -> RLPower:
        """Restore a learner from `state()`; ValueError naming the bad field."""
        obj = require_object(state, where)
        require_kind(obj, STATE_KIND, where)
        config = RLPowerConfig.from_json(field(obj, "config", where), f"{where}.config")
        hinges = as_int(field(obj, "hinge_count", where), f"{where}.hinge_count", low=1)
        period = config.period_s

        def policy_at(data: Mapping[str, Any], place: str) -> SplinePolicy:
            rows = as_float_rows(field(data, "points", place), f"{place}.points", 0.0, 1.0)
            if len(rows) != hinges:
                raise ValueError(f"{place}.points: {len(rows)} splines for {hinges} hinges")
            return SplinePolicy(np.array(rows, dtype=np.float64), period)

        current_obj = require_object(field(obj, "current", where), f"{where}.current")
        current = policy_at(current_obj, f"{where}.current")
        learner = cls(
            hinges,
            generator_from_state(field(obj, "rng", where), f"{where}.rng"),
            config,
            initial=current,
        )
        learner._sigma = as_float(
            field(current_obj, "sigma", f"{where}.current"), f"{where}.current.sigma", low=0.0
        )
        learner._evaluations = as_int(
            field(obj, "evaluations", where), f"{where}.evaluations", low=0
        )
        learner._invalid = as_int(
            field(obj, "invalid_evaluations", where), f"{where}.invalid_evaluations", low=0
        )
        learner._variance = as_float(field(obj, "variance", where), f"{where}.variance", low=0.0)

        ranking: list[RankedPolicy] = []
        for i, item in enumerate(as_list(field(obj, "ranking", where), f"{where}.ranking")):
            place = f"{where}.ranking[{i}]"
            entry = require_object(item, place)
            policy = policy_at(entry, place)
            if policy.size != current.size:
                raise ValueError(f"{place}.points: size {policy.size}, current is {current.size}")
            reward = as_float(field(entry, "reward", place), f"{place}.reward", low=0.0)
            if ranking and reward > ranking[-1].reward:
                raise ValueError(f"{place}.reward: {reward} ranks above the entry before it")
            sigma = as_float(field(entry, "sigma", place), f"{place}.sigma", low=0.0)
            ranking.append(RankedPolicy(reward, policy, sigma))
        if len(ranking) > config.ranking_size:
            raise ValueError(f"{where}.ranking: {len(ranking)} entries, k = {config.ranking_size}")
        learner._ranking = ranking

        best_obj = obj.get("best")
        if best_obj is not None:
            place = f"{where}.best"
            best = require_object(best_obj, place)
            reward = as_float(field(best, "reward", place), f"{place}.reward", low=0.0)
            learner._best = (policy_at(best, place), reward)
        parents = as_list(obj.get("last_parents", []), f"{where}.last_parents")
        learner._parents = tuple(
            as_int(p, f"{where}.last_parents[{i}]", 0, max(len(ranking) - 1, 0))
            for i, p in enumerate(parents)
        )
        return learner
