"""RL PoWER: the update by hand, variants A-D, spline growth, learning, checkpoint/resume."""

from __future__ import annotations

import dataclasses
import json
import math
from typing import Any

import numpy as np
import pytest

from firmware.brains.spline import SplinePolicy, control_times
from firmware.learning.base import Learner
from firmware.learning.rlpower import (
    RLPower,
    RLPowerConfig,
    binary_tournament,
    exploitation_mean,
)

# Three ranked policies of one hinge with two control points, and their rewards.
P1, R1 = [0.8, 0.2], 3.0
P2, R2 = [0.2, 0.5], 2.0
P3, R3 = [0.5, 0.8], 1.0


def target(size: int) -> np.ndarray:
    t = control_times(size)[:-1]
    return np.array([0.5 + 0.3 * np.sin(2 * np.pi * t), 0.5 + 0.3 * np.cos(2 * np.pi * t)])


def distance(points: np.ndarray) -> float:
    return float(np.sqrt(np.mean((points - target(points.shape[1])) ** 2)))


def reward(policy: dict[str, Any]) -> float:
    """Synthetic reward: high when the control points match a target gait shape."""
    return (1.0 / (0.01 + distance(np.array(policy["points"])))) ** 2


def hand_state(current: list[float], ranking: list[tuple[float, list[float]]]) -> RLPower:
    """A learner (1 hinge, 2 points, k = 3, no exploration, no growth) in a given state."""
    config = RLPowerConfig(ranking_size=3, variance=0.0, initial_size=2, max_size=2)
    state = RLPower(1, 0, config).state()
    state["current"] = {"points": [current], "sigma": 0.0}
    state["ranking"] = [{"reward": r, "points": [p], "sigma": 0.0} for r, p in ranking]
    return RLPower.from_state(json.loads(json.dumps(state)))


def test_exploitation_by_hand() -> None:
    current = np.array([0.5, 0.5])
    # P_i - current: [0.3, -0.3], [-0.3, 0.0], [0.0, 0.3]
    # times R_i:     [0.9, -0.9], [-0.6, 0.0], [0.0, 0.3]   sum: [0.3, -0.6]
    # / (eps + 6):   [0.05, -0.1]  ->  next = [0.55, 0.4]
    parents = [(R1, np.array(P1)), (R2, np.array(P2)), (R3, np.array(P3))]
    np.testing.assert_allclose(exploitation_mean(current, parents, 1e-10), [0.55, 0.4], atol=1e-9)
    # All rewards zero: stay at the current policy (eq. 4.3 alone would give 0).
    zero = [(0.0, np.array(P1)), (0.0, np.array(P2))]
    np.testing.assert_allclose(exploitation_mean(current, zero, 1e-10), current)


def test_learner_update_by_hand() -> None:
    # Ranked: P1 (R 3), P2 (R 2); the current policy P3 is evaluated with R 1 and joins them.
    learner = hand_state(P3, [(R1, P1), (R2, P2)])
    learner.tell(R3)
    # next = P3 + [3 (P1 - P3) + 2 (P2 - P3) + 1 (P3 - P3)] / 6
    #      = [0.5, 0.8] + ([0.9, -1.8] + [-0.6, -0.6] + [0, 0]) / 6
    #      = [0.5, 0.8] + [0.05, -0.4] = [0.55, 0.4]
    np.testing.assert_allclose(learner.ask()["points"], [[0.55, 0.4]], atol=1e-9)
    assert [p.reward for p in learner.ranking] == [3.0, 2.0, 1.0]
    assert learner.last_parents == (0, 1, 2)


def test_ranking_keeps_the_k_best() -> None:
    # k = 3 and full: a worse policy (R 0.5) is dropped at once, the ranking is unchanged.
    learner = hand_state([0.1, 0.1], [(R1, P1), (R2, P2), (R3, P3)])
    learner.tell(0.5)
    assert [p.reward for p in learner.ranking] == [3.0, 2.0, 1.0]
    # next = weighted mean of P1..P3 = [(2.4 + 0.4 + 0.5) / 6, (0.6 + 1.0 + 0.8) / 6]
    np.testing.assert_allclose(learner.ask()["points"], [[0.55, 0.4]], atol=1e-9)
    # A better one (R 2.5) pushes out the worst.
    learner.tell(2.5)
    assert [p.reward for p in learner.ranking] == [3.0, 2.5, 2.0]


def test_reward_memory_lets_new_rewards_displace_stale_ones() -> None:
    # Memory 0.5: the ranked 3, 2, 1 fade to 1.5, 1.0, 0.5 before R 1.2 is ranked, so it
    # enters second; without memory it would have entered third and pushed out R 1.
    learner = hand_state([0.1, 0.1], [(R1, P1), (R2, P2), (R3, P3)])
    state = learner.state()
    state["config"]["reward_memory"] = 0.5
    fading = RLPower.from_state(json.loads(json.dumps(state)))
    fading.tell(1.2)
    assert [p.reward for p in fading.ranking] == pytest.approx([1.5, 1.2, 1.0])
    learner.tell(1.2)
    assert [p.reward for p in learner.ranking] == [3.0, 2.0, 1.2]
    with pytest.raises(ValueError, match="reward_memory"):
        RLPowerConfig(reward_memory=0.0)


def test_update_moves_towards_good_policies() -> None:
    learner = hand_state([0.5, 0.5], [(10.0, [0.9, 0.9])])
    learner.tell(1e-6)
    points = np.array(learner.ask()["points"])
    assert np.all(points > 0.89)


def test_initial_policy_is_half_plus_noise() -> None:
    learner = RLPower(3, 7)
    points = learner.policy.points
    assert points.shape == (3, 2)
    expected = np.clip(
        0.5 + np.random.default_rng(7).standard_normal((3, 2)) * math.sqrt(0.008), 0, 1
    )
    np.testing.assert_allclose(points, expected)


def test_exploration_noise_has_the_configured_variance() -> None:
    # One ranked policy at 0.5 everywhere: next = 0.5 + N(0, 0.008); 400 points estimate it.
    config = RLPowerConfig(variance=0.008, initial_size=200, max_size=200, initial_sigma=0.0)
    learner = RLPower(2, 3, config)
    learner.tell(1.0)
    deviation = np.asarray(learner.ask()["points"]) - 0.5
    assert np.var(deviation) == pytest.approx(0.008, rel=0.2)
    assert learner.variance == pytest.approx(0.008 * 0.98)


def test_a_and_c_differ_only_in_the_step_size() -> None:
    # With no exploration noise A and C propose the same policies (same exploitation means).
    base = RLPowerConfig(variance=0.0, initial_size=3, max_size=5, growth_interval=4)
    runs = {}
    for variant in "AC":
        learner = RLPower(2, 11, dataclasses.replace(base, variant=variant))
        proposals = []
        for _ in range(15):
            proposals.append(learner.ask())
            learner.tell(reward(learner.ask()))
        runs[variant] = proposals
    assert runs["A"] == runs["C"]
    # With noise, A follows the decaying schedule and C self-adapts its sigma.
    a = RLPower(2, 11, RLPowerConfig(variant="A"))
    c = RLPower(2, 11, RLPowerConfig(variant="C"))
    assert a.ask() == c.ask()  # same initial policy
    a_sigmas, c_sigmas = [], []
    for _ in range(10):
        a.tell(reward(a.ask()))
        c.tell(reward(c.ask()))
        a_sigmas.append(a.sigma)
        c_sigmas.append(c.sigma)
    schedule = [math.sqrt(0.008 * 0.98**i) for i in range(10)]
    np.testing.assert_allclose(a_sigmas, schedule)
    assert not np.allclose(c_sigmas, schedule)
    assert len(set(c_sigmas)) == 10


def test_self_adaptive_sigma_is_one_global_step_size_mutated_each_time() -> None:
    # C: sigma' = sigma exp(tau N(0,1)), the run's one sigma (eq. 4.5 and the thesis's
    # simulator); the sigmas that made the ranked policies play no part.
    config = RLPowerConfig(variant="C", ranking_size=3, initial_size=2, max_size=2, tau=0.2)
    state = RLPower(1, 5, config).state()
    state["current"] = {"points": [P3], "sigma": 0.04}
    state["ranking"] = [
        {"reward": R1, "points": [P1], "sigma": 0.10},
        {"reward": R2, "points": [P2], "sigma": 0.01},
    ]
    learner = RLPower.from_state(state)
    rng = np.random.default_rng()
    rng.bit_generator.state = state["rng"]
    learner.tell(R3)
    # The replica draws what the learner drew: two (unused) tournaments, then N(0,1).
    binary_tournament(3, rng)
    binary_tournament(3, rng)
    assert learner.sigma == pytest.approx(0.04 * math.exp(0.2 * rng.standard_normal()))
    noise = rng.standard_normal((1, 2)) * learner.sigma
    np.testing.assert_allclose(
        learner.ask()["points"], np.clip(np.array([[0.55, 0.4]]) + noise, 0, 1)
    )


@pytest.mark.parametrize("variant", ["A", "C"])
def test_random_warmup_draws_fresh_policies_until_k_are_ranked(variant: str) -> None:
    # The thesis's simulator: the first k policies are initial_value + N(0, sigma), clipped;
    # A's schedule starts once k are ranked and decays sigma before using it.
    config = RLPowerConfig(
        variant=variant,
        ranking_size=4,
        variance=0.09,
        variance_decay=0.81,
        initial_value=0.4,
        initial_sigma=0.3,
        initial_size=3,
        max_size=3,
        random_warmup=True,
    )
    learner = RLPower(2, 21, config)
    rng = np.random.default_rng()
    rng.bit_generator.state = learner.state()["rng"]
    sigma = 0.3
    for told in range(1, 7):
        before = learner.policy.points
        learner.tell(float(told))
        count = min(told, 4)
        binary_tournament(count, rng)
        binary_tournament(count, rng)
        mutation = rng.standard_normal()
        warming_up = count < 4
        if variant == "C":
            sigma *= math.exp(0.2 * mutation)
        elif not warming_up:
            sigma *= 0.9
        assert learner.sigma == pytest.approx(sigma)
        noise = rng.standard_normal((2, 3)) * sigma
        if warming_up:
            assert learner.last_parents == ()
            expected = np.clip(0.4 + noise, 0, 1)
        else:
            ranked = [(p.reward, p.policy.points) for p in learner.ranking]
            assert learner.last_parents == (0, 1, 2, 3)
            expected = np.clip(exploitation_mean(before, ranked, 1e-10) + noise, 0, 1)
        np.testing.assert_allclose(learner.policy.points, expected)


def test_random_warmup_round_trips_and_is_checked() -> None:
    config = RLPowerConfig(random_warmup=True)
    assert RLPowerConfig.from_json(config.to_json()) == config
    with pytest.raises(ValueError, match="rlpower random_warmup: 'yes' is not true or false"):
        RLPowerConfig(random_warmup="yes")  # type: ignore[arg-type]


def test_b_and_d_pick_two_parents_by_tournament() -> None:
    config = RLPowerConfig(variance=0.0, initial_sigma=0.3, initial_size=2, max_size=2)
    runs = {}
    for variant in "BD":
        learner = RLPower(1, 3, dataclasses.replace(config, variant=variant))
        # Fill the ranking with 10 distinct policies and rewards.
        seed_rng = np.random.default_rng(99)
        state = learner.state()
        state["ranking"] = [
            {"reward": float(10 - i), "points": [seed_rng.random(2).tolist()], "sigma": 0.0}
            for i in range(10)
        ]
        learner = RLPower.from_state(state)
        parents_seen: set[int] = set()
        proposals = []
        for _ in range(150):
            current = learner.policy.points
            learner.tell(0.01 * reward({"points": [[0.5, 0.5], [0.5, 0.5]]}))
            assert len(learner.last_parents) == 2
            parents = [learner.ranking[i] for i in learner.last_parents]
            expected = exploitation_mean(
                current, [(p.reward, p.policy.points) for p in parents], 1e-10
            )
            np.testing.assert_allclose(learner.policy.points, np.clip(expected, 0, 1))
            parents_seen.update(learner.last_parents)
            proposals.append(learner.ask())
        # The worst ranked policy loses every tournament; the others all win sometimes.
        assert parents_seen == set(range(9))
        runs[variant] = proposals
    assert runs["B"] == runs["D"]  # without noise, D's self-adaptation changes nothing else


def test_binary_tournament_draws_two_distinct_and_takes_the_better() -> None:
    for seed in range(20):
        winner = binary_tournament(10, np.random.default_rng(seed))
        a, b = np.random.default_rng(seed).choice(10, size=2, replace=False)
        assert a != b and winner == min(a, b)
    assert binary_tournament(1, np.random.default_rng(0)) == 0


def test_spline_growth_reinterpolates_current_and_ranked_policies() -> None:
    config = RLPowerConfig(initial_size=4, max_size=6, growth_interval=3)
    learner = RLPower(2, 21, config)
    sizes = []
    for evaluation in range(1, 12):
        before = [p.policy for p in learner.ranking]
        current = learner.policy
        if evaluation % 3 == 0:
            # Smooth current policy, so the growth's effect is visible in isolation.
            state = learner.state()
            t = control_times(current.size)[:-1]
            state["current"]["points"] = [(0.5 + 0.2 * np.sin(2 * np.pi * t)).tolist()] * 2
            learner = RLPower.from_state(state)
        learner.tell(reward(learner.ask()))
        sizes.append(learner.policy.size)
        if evaluation % 3 == 0 and evaluation <= 6:
            # Old ranked policies are the same curves on one more control point.
            grown = [p.policy for p in learner.ranking if p.policy.size == current.size + 1]
            assert len(grown) == len(learner.ranking)
            for old in before:
                resampled = old.resample(current.size + 1)
                assert resampled in grown
                gap = np.abs(resampled.sample(200) - old.sample(200)).max()
                assert gap < 0.1
    assert sizes == [4, 4, 5, 5, 5, 6, 6, 6, 6, 6, 6]


def test_growth_interval_from_the_thesis() -> None:
    assert RLPowerConfig().growth_every() == 10  # round(1000 / (100 - 2))
    poc = RLPowerConfig.proof_of_concept()
    assert (poc.variant, poc.initial_size, poc.max_size) == ("B", 3, 20)
    assert poc.growth_every() == 59  # round(1000 / 17)
    assert RLPowerConfig(initial_size=5, max_size=5).growth_every() is None


@pytest.mark.parametrize("variant", ["A", "B", "C", "D"])
def test_each_variant_learns_a_synthetic_gait_shape(variant: str) -> None:
    starts, ends = [], []
    for seed in range(4):
        config = RLPowerConfig(variant=variant, initial_size=3, max_size=8, max_evaluations=150)
        learner = RLPower(2, seed, config)
        starts.append(distance(learner.policy.points))
        for _ in range(150):
            learner.tell(reward(learner.ask()))
        best = learner.best()
        assert best is not None
        ends.append(distance(np.array(best[0]["points"])))
        assert learner.done
    # A/B shrink their sigma on a schedule (about 0.3 and 0.1 of the start distance here); C/D's
    # one sigma random-walks (eq. 4.5), so they get less close (about 0.55).
    assert np.mean(ends) < 0.7 * np.mean(starts)


def run(
    variant: str, evaluations: int, learner: RLPower | None = None, seed: int = 4
) -> tuple[RLPower, list[dict[str, Any]]]:
    config = RLPowerConfig(variant=variant, initial_size=2, max_size=6, growth_interval=4)
    learner = learner or RLPower(2, seed, config)
    proposals = []
    for i in range(evaluations):
        proposals.append(learner.ask())
        if i % 7 == 3:
            learner.tell(None)  # an invalid evaluation in between
            assert learner.ask() == proposals[-1]
        learner.tell(reward(learner.ask()))
    return learner, proposals


@pytest.mark.parametrize("variant", ["A", "B", "C", "D"])
def test_checkpoint_resume_gives_the_same_proposals(variant: str) -> None:
    _, straight = run(variant, 20)
    first, proposals = run(variant, 10)
    restored = RLPower.from_state(json.loads(json.dumps(first.state())))
    assert restored.state() == first.state()
    _, rest = run(variant, 10, restored)
    assert proposals + rest == straight
    assert restored.best() == run(variant, 20)[0].best()


def test_invalid_evaluation_changes_nothing() -> None:
    learner = RLPower(2, 8)
    learner.tell(1.0)
    before = learner.state()
    learner.tell(None)
    after = learner.state()
    assert after.pop("invalid_evaluations") == 1
    before.pop("invalid_evaluations")
    assert after == before
    assert learner.evaluations == 1


def test_bad_input_is_a_clear_error() -> None:
    learner = RLPower(1, 0)
    with pytest.raises(ValueError, match="reward"):
        learner.tell(-1.0)
    with pytest.raises(ValueError, match="reward"):
        learner.tell(math.inf)
    with pytest.raises(ValueError, match="variant"):
        RLPowerConfig(variant="E")
    with pytest.raises(ValueError, match="hinge_count"):
        RLPower(0, 0)
    with pytest.raises(ValueError, match="splines for 2 hinges"):
        RLPower(2, 0, initial=SplinePolicy(np.full((1, 3), 0.5)))
    state = learner.state()
    state["ranking"] = [{"reward": "high", "points": [[0.5, 0.5]], "sigma": 0.1}]
    with pytest.raises(ValueError, match=r"rlpower state\.ranking\[0\]\.reward"):
        RLPower.from_state(state)
    state = learner.state()
    state["config"]["ranking_sise"] = 3
    with pytest.raises(ValueError, match="unknown setting"):
        RLPower.from_state(state)
    state = learner.state()
    state["rng"] = {"bit_generator": "XYZ"}
    with pytest.raises(ValueError, match=r"rlpower state\.rng\.bit_generator"):
        RLPower.from_state(state)


def test_learner_protocol() -> None:
    learner: Learner = RLPower(3, 0)
    assert learner.best() is None
    assert learner.ask() == learner.ask()
    assert learner.ask()["kind"] == "spline"
    learner.tell(2.0)
    best = learner.best()
    assert best is not None and best[1] == 2.0
