"""Cyclic spline policy and brain: periodicity, continuity, hinge range, cache, JSON."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from firmware.brains.base import Brain
from firmware.brains.spline import (
    SplineBrain,
    SplinePolicy,
    control_times,
    resample_all,
)
from genome.parts import HINGE_RANGE_RAD


def random_policy(seed: int, hinges: int = 3, size: int = 7, period_s: float = 1.3) -> SplinePolicy:
    return SplinePolicy(np.random.default_rng(seed).random((hinges, size)), period_s)


def smooth_policy(size: int) -> SplinePolicy:
    t = control_times(size)[:-1]
    rows = [0.5 + 0.3 * np.sin(2 * np.pi * t), 0.5 + 0.2 * np.cos(4 * np.pi * t + 0.3)]
    return SplinePolicy(np.array(rows))


def test_control_times_are_i_over_n_plus_the_closing_point() -> None:
    assert control_times(4).tolist() == [0.0, 0.25, 0.5, 0.75, 1.0]
    with pytest.raises(ValueError, match="size"):
        control_times(0)


def test_spline_passes_through_its_control_points() -> None:
    policy = random_policy(1)
    values = policy.values(control_times(policy.size)[:-1])
    np.testing.assert_allclose(values.T, policy.points, atol=1e-12)
    # The closing point repeats the first one.
    np.testing.assert_allclose(policy.values([1.0])[0], policy.points[:, 0], atol=1e-12)


def test_spline_is_periodic_and_smooth_across_the_wrap() -> None:
    policy = random_policy(2)
    phases = np.random.default_rng(3).random(50)
    np.testing.assert_allclose(policy.values(phases), policy.values(phases + 1.0), atol=1e-12)
    spline = policy.spline()
    # Value, first and second derivative agree at both ends of the period.
    for order in (0, 1, 2):
        np.testing.assert_allclose(spline(0.0, order), spline(1.0, order), atol=1e-9)
    # No jump: just before and just after the wrap the values are close.
    before, after = policy.values([1.0 - 1e-6]), policy.values([1e-6])
    np.testing.assert_allclose(before, after, atol=1e-4)


def test_brain_is_periodic_in_time() -> None:
    policy = random_policy(4, period_s=0.8)
    for interpolate in (False, True):
        brain = SplineBrain(policy, cache_size=64, interpolate=interpolate)
        brain.step(0.0, 0.02)  # phase origin
        for t in np.random.default_rng(5).random(30) * 3.0:
            a = brain.step(float(t), 0.02)
            b = brain.step(float(t) + policy.period_s, 0.02)
            c = brain.step(float(t) + 5 * policy.period_s, 0.02)
            np.testing.assert_allclose(a, b, atol=1e-9)
            np.testing.assert_allclose(a, c, atol=1e-9)


def test_outputs_stay_within_the_hinge_range_even_when_the_spline_overshoots() -> None:
    # Alternating extremes make the cubic overshoot [0, 1] between the points.
    policy = SplinePolicy(
        np.array([[0.0, 1.0, 0.0, 1.0, 1.0, 0.0], [1.0, 1.0, 0.0, 0.0, 1.0, 0.0]])
    )
    values = policy.sample(400)
    assert values.max() > 1.0 and values.min() < 0.0
    for interpolate in (False, True):
        brain = SplineBrain(policy, cache_size=100, interpolate=interpolate)
        angles = np.array([brain.step(t, 0.01) for t in np.arange(0.0, 2.0, 0.0037)])
        assert np.all(np.abs(angles) <= HINGE_RANGE_RAD + 1e-12)
        assert math.isclose(angles.max(), HINGE_RANGE_RAD)  # clamped, not wrapped
        assert math.isclose(angles.min(), -HINGE_RANGE_RAD)


def test_value_maps_onto_the_hinge_range_as_2r_minus_1() -> None:
    for r, expected in ((0.5, 0.0), (1.0, HINGE_RANGE_RAD), (0.0, -HINGE_RANGE_RAD), (0.75, 0.5)):
        brain = SplineBrain(SplinePolicy(np.full((2, 3), r)))
        scale = HINGE_RANGE_RAD if r == 0.75 else 1.0
        np.testing.assert_allclose(brain.step(0.37, 0.02), [expected * scale] * 2, atol=1e-12)
    narrow = SplineBrain(SplinePolicy(np.full((1, 2), 1.0)), hinge_range_rad=0.5)
    assert math.isclose(float(narrow.step(0.0, 0.02)[0]), 0.5)


def test_cache_size_is_honoured() -> None:
    policy = random_policy(6, period_s=2.0)
    brain = SplineBrain(policy, cache_size=37)
    assert brain.cache.shape == (37, policy.hinge_count)
    brain.step(0.0, 0.01)
    seen = {tuple(brain.step(t, 0.001)) for t in np.arange(0.0, 4.0, 0.001)}
    assert len(seen) == 37
    # Sample j sits at phase j / size.
    for j in (0, 5, 36):
        np.testing.assert_allclose(brain.step(j * 2.0 / 37 + 1e-9, 0.01), brain.cache[j])
    expected = np.clip(2 * policy.sample(37) - 1, -1, 1) * HINGE_RANGE_RAD
    np.testing.assert_allclose(brain.cache, expected)
    with pytest.raises(ValueError, match="cache_size"):
        SplineBrain(policy, cache_size=0)


def test_interpolation_lies_between_neighbouring_samples() -> None:
    policy = random_policy(7, period_s=1.0)
    brain = SplineBrain(policy, cache_size=10, interpolate=True)
    brain.step(0.0, 0.01)
    halfway = brain.step(0.35, 0.01)  # between samples 3 and 4
    np.testing.assert_allclose(halfway, (brain.cache[3] + brain.cache[4]) / 2, atol=1e-12)
    wrap = brain.step(0.95, 0.01)  # between the last sample and the first
    np.testing.assert_allclose(wrap, (brain.cache[9] + brain.cache[0]) / 2, atol=1e-12)


def test_reset_restarts_the_gait_at_phase_zero() -> None:
    brain = SplineBrain(random_policy(8), cache_size=50)
    first = brain.step(10.0, 0.02)
    later = brain.step(10.3, 0.02)
    brain.reset()
    np.testing.assert_allclose(brain.step(42.0, 0.02), first)
    np.testing.assert_allclose(brain.step(42.3, 0.02), later)
    np.testing.assert_allclose(first, brain.cache[0])


def test_brain_satisfies_the_protocol() -> None:
    brain: Brain = SplineBrain(random_policy(9, hinges=8))
    assert brain.hinge_count == 8
    assert brain.step(0.0, 0.02).shape == (8,)


def test_resample_keeps_the_curve() -> None:
    policy = smooth_policy(8)
    grown = policy.resample(9)
    assert grown.points.shape == (2, 9)
    error = np.abs(grown.sample(200) - policy.sample(200)).max()
    assert error < 0.01
    assert policy.resample(8) is policy
    # Growing to many points keeps the curve almost exactly.
    assert np.abs(policy.resample(60).sample(200) - policy.sample(200)).max() < 0.005


def test_resample_all_matches_one_by_one() -> None:
    policies = [random_policy(s, hinges=2, size=5) for s in range(4)]
    together = resample_all(policies, 6)
    for single, batched in zip(policies, together, strict=True):
        np.testing.assert_allclose(batched.points, single.resample(6).points, atol=1e-12)
    with pytest.raises(ValueError, match="differ"):
        resample_all([random_policy(1, size=5), random_policy(2, size=6)], 7)


def test_json_round_trip() -> None:
    policy = random_policy(10)
    data = json.loads(json.dumps(policy.to_json()))
    assert data["kind"] == "spline" and data["period_s"] == 1.3
    assert SplinePolicy.from_json(data) == policy
    assert hash(SplinePolicy.from_json(data)) == hash(policy)
    assert policy != random_policy(11)


@pytest.mark.parametrize(
    ("data", "message"),
    [
        ({"kind": "cpg", "points": [[0.5]]}, r"brain\.kind"),
        ({"kind": "spline"}, r"brain\.points: missing"),
        ({"kind": "spline", "points": [[0.5, 1.2]]}, r"brain\.points\[0\]\[1\]: 1\.2 outside"),
        ({"kind": "spline", "points": [[0.5, 0.2], [0.1]]}, r"brain\.points\[1\]: 1 values"),
        ({"kind": "spline", "points": [[0.5, "x"]]}, r"brain\.points\[0\]\[1\]: expected a number"),
        ({"kind": "spline", "points": []}, r"brain\.points: empty"),
        ({"kind": "spline", "points": [[0.5]], "period_s": 0}, r"brain\.period_s"),
        ([1, 2], r"brain: expected an object"),
    ],
)
def test_bad_json_names_the_field(data: object, message: str) -> None:
    with pytest.raises(ValueError, match=message):
        SplinePolicy.from_json(data)


def test_policy_validates_and_is_read_only() -> None:
    with pytest.raises(ValueError, match=r"points\[0\]\[0\]"):
        SplinePolicy(np.array([[math.nan]]))
    with pytest.raises(ValueError, match="hinges x n"):
        SplinePolicy(np.array([0.5, 0.5]))
    source = np.full((1, 3), 0.5)
    policy = SplinePolicy(source)
    source[0, 0] = 0.9  # the policy holds its own copy
    assert policy.points[0, 0] == 0.5
    with pytest.raises(ValueError):
        policy.points[0, 0] = 0.1


def test_one_point_spline_is_constant() -> None:
    brain = SplineBrain(SplinePolicy(np.array([[0.75]])))
    outputs = {round(float(brain.step(t, 0.01)[0]), 12) for t in np.arange(0.0, 1.0, 0.01)}
    assert outputs == {round(0.5 * HINGE_RANGE_RAD, 12)}
