"""Plain sine brain: formula, range, JSON."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from firmware.brains.base import Brain
from firmware.brains.sine import SineBrain, SinePolicy
from genome.parts import HINGE_RANGE_RAD


def test_sine_follows_the_formula() -> None:
    policy = SinePolicy(amplitude_rad=0.5, frequency_hz=2.0, phases_rad=(0.0, math.pi / 2))
    brain: Brain = SineBrain(policy)
    brain.step(3.0, 0.02)  # time origin
    for t in (0.0, 0.1, 0.125, 0.37):
        expected = [0.5 * math.sin(4 * math.pi * t), 0.5 * math.sin(4 * math.pi * t + math.pi / 2)]
        np.testing.assert_allclose(brain.step(3.0 + t, 0.02), expected, atol=1e-12)
    brain.reset()
    np.testing.assert_allclose(brain.step(9.0, 0.02), [0.0, 0.5], atol=1e-12)


def test_offset_plus_amplitude_is_clamped_to_the_hinge_range() -> None:
    policy = SinePolicy(HINGE_RANGE_RAD, 1.0, (0.0,), offset_rad=0.5 * HINGE_RANGE_RAD)
    brain = SineBrain(policy)
    outputs = np.array([brain.step(t, 0.01)[0] for t in np.arange(0.0, 1.0, 0.01)])
    assert outputs.max() == pytest.approx(HINGE_RANGE_RAD)
    assert outputs.min() == pytest.approx(-0.5 * HINGE_RANGE_RAD)
    assert np.all(np.abs(outputs) <= HINGE_RANGE_RAD)


def test_travelling_wave_spreads_phases() -> None:
    policy = SinePolicy.travelling_wave(4, 0.3, 1.0)
    assert policy.hinge_count == 4
    np.testing.assert_allclose(policy.phases_rad, [0, math.pi / 2, math.pi, 3 * math.pi / 2])


def test_json_round_trip_and_errors() -> None:
    policy = SinePolicy(0.4, 1.5, (0.0, 1.0, 2.0), offset_rad=0.1)
    data = json.loads(json.dumps(policy.to_json()))
    assert data["kind"] == "sine"
    assert SinePolicy.from_json(data) == policy
    with pytest.raises(ValueError, match=r"brain\.amplitude_rad"):
        SinePolicy.from_json({**data, "amplitude_rad": 2.0})
    with pytest.raises(ValueError, match=r"brain\.phases_rad\[1\]"):
        SinePolicy.from_json({**data, "phases_rad": [0.0, "a"]})
    with pytest.raises(ValueError, match=r"brain\.frequency_hz: missing"):
        SinePolicy.from_json({"kind": "sine", "amplitude_rad": 0.1, "phases_rad": [0.0]})
    with pytest.raises(ValueError, match="phases_rad"):
        SinePolicy(0.1, 1.0, ())
