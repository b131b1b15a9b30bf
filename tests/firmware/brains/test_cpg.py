"""CPG brain: oscillation quality over long runs, bounded output, neighbour rule, encodings."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from firmware.brains.cpg import (
    OSCILLATOR_FIELDS,
    CPGBrain,
    CPGEncoding,
    CPGNetwork,
    Oscillator,
    hinge_neighbours,
)
from firmware.learning.es import MuPlusOneES
from genome.body import Body, Part
from genome.parts import HINGE_RANGE_RAD, PartType
from tests.firmware.zoo_bodies import spider

TICK = 0.02  # 50 Hz


def _run(brain: CPGBrain, seconds: float, dt: float = TICK) -> tuple[np.ndarray, np.ndarray]:
    ticks = round(seconds / dt)
    xs = np.empty((ticks, brain.hinge_count))
    angles = np.empty((ticks, brain.hinge_count))
    for k in range(ticks):
        angles[k] = brain.step((k + 1) * dt, dt)
        xs[k] = brain.state[0]
    return xs, angles


def _up_crossings(signal: np.ndarray, dt: float) -> np.ndarray:
    """Times (interpolated) where the centred signal crosses zero upwards."""
    centred = signal - (signal.max() + signal.min()) / 2
    k = np.nonzero((centred[:-1] < 0) & (centred[1:] >= 0))[0]
    fraction = -centred[k] / (centred[k + 1] - centred[k])
    times: np.ndarray = (k + fraction) * dt
    return times


def test_spider9_neighbours_are_hinges_one_part_apart() -> None:
    body = spider(2)
    ids = [p.id for p in body.active_hinges()]
    pairs = {(ids[i], ids[j]) for i, j in hinge_neighbours(body)}
    inner = ["Leg30Joint", "Leg20Joint", "Leg00Joint", "Leg10Joint"]
    through_core = {tuple(sorted((a, b), key=ids.index)) for a in inner for b in inner if a != b}
    through_brick = {(f"Leg{n}0Joint", f"Leg{n}1Joint") for n in (3, 2, 0, 1)}
    assert pairs == through_core | through_brick
    assert len(CPGNetwork.for_body(body).couplings) == 2 * len(pairs)


def test_spider13_outer_hinges_link_only_along_their_leg() -> None:
    body = spider(3)
    ids = [p.id for p in body.active_hinges()]
    pairs = {(ids[i], ids[j]) for i, j in hinge_neighbours(body)}
    assert ("Leg31Joint", "Leg32Joint") in pairs
    assert ("Leg30Joint", "Leg32Joint") not in pairs  # two bricks and a hinge apart
    assert not any("Leg31Joint" in p and "Leg21Joint" in p for p in pairs)


def test_hinges_joined_directly_or_through_two_parts() -> None:
    brick2 = Part("F2", PartType.FIXED_BRICK).with_child(0, Part("I3", PartType.ACTIVE_HINGE))
    brick1 = Part("F1", PartType.FIXED_BRICK).with_child(0, brick2)
    i2 = Part("I2", PartType.ACTIVE_HINGE).with_child(0, brick1)
    i1 = Part("I1", PartType.ACTIVE_HINGE).with_child(0, i2)
    body = Body(Part("E", PartType.CORE).with_child(0, i1))
    assert hinge_neighbours(body) == ((0, 1),)  # I1-I2 direct; I2 .. I3 are three edges apart


def test_oscillators_stay_periodic_and_bounded_for_ten_minutes() -> None:
    body = spider(2)
    rng = np.random.default_rng(3)
    oscillators = []
    for _ in body.active_hinges():
        w = rng.uniform(1.0, 2 * math.pi)
        ratio = rng.uniform(0.5, 2.0)
        oscillators.append(
            Oscillator(
                w_xy=w * ratio,
                w_yx=-w / ratio,
                bias_x=rng.uniform(-0.5, 0.5),
                bias_y=rng.uniform(-0.5, 0.5),
                w_xo=1.0,
                bias=0.0,
                gain=0.5,
            )
        )
    template = CPGNetwork.for_body(body)
    network = CPGNetwork(template.hinges, tuple(oscillators), ())
    xs, angles = _run(CPGBrain(network), 600.0)
    assert np.all(np.abs(angles) <= HINGE_RANGE_RAD)
    minute = round(60 / TICK)
    for i, osc in enumerate(oscillators):
        expected = 2 * math.pi / math.sqrt(-osc.w_xy * osc.w_yx)
        periods = np.diff(_up_crossings(xs[:, i], TICK))
        assert abs(periods.mean() - expected) < 1e-3 * expected
        assert periods.std() < 1e-3 * expected
        first = np.ptp(xs[:minute, i])
        last = np.ptp(xs[-minute:, i])
        assert abs(last - first) < 0.01 * first


def test_matches_the_exact_solution() -> None:
    w = 3.0
    osc = Oscillator(w_xy=w, w_yx=-w)
    network = CPGNetwork(("I",), (osc,), (), (0.6, -0.2))
    xs, _ = _run(CPGBrain(network), 20.0)
    t = np.arange(1, len(xs) + 1) * TICK
    exact = 0.6 * np.cos(w * t) - (-0.2) * np.sin(w * t)
    assert np.max(np.abs(xs[:, 0] - exact)) < 1e-4


def test_explicit_euler_would_spiral_out() -> None:
    # The reason for the RK4 map: Euler's amplification sqrt(1 + (w dt)^2) per tick.
    w, ticks = 2 * math.pi, round(600 / TICK)
    a = np.array([[0.0, -w], [w, 0.0]])
    z_euler = np.array([1.0, 0.0])
    for _ in range(2000):
        z_euler = z_euler + TICK * (a @ z_euler)
    assert np.linalg.norm(z_euler) > 10.0
    brain = CPGBrain(CPGNetwork(("I",), (Oscillator(w_xy=w, w_yx=-w),), (), (1.0, 0.0)))
    for k in range(ticks):
        brain.step(k * TICK, TICK)
    x, y = brain.state
    assert abs(math.hypot(x[0], y[0]) - 1.0) < 1e-3


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_output_within_hinge_range_for_any_parameters(seed: int) -> None:
    template = CPGNetwork.for_body(spider(2))
    low, high = template.bounds()
    rng = np.random.default_rng(seed)
    network = template.from_vector(rng.uniform(low * 3, high * 3))  # same signs, unstable, ...
    brain = CPGBrain(network)
    _, angles = _run(brain, 120.0)
    assert np.all(np.isfinite(angles))
    assert np.all(np.abs(angles) <= HINGE_RANGE_RAD)
    x, y = brain.state
    assert np.all(np.isfinite(x)) and np.all(np.isfinite(y))


def test_output_neuron_formula_and_clipping() -> None:
    osc = Oscillator(w_xy=0.0, w_yx=0.0, w_xo=2.0, bias=0.5, gain=0.25)
    brain = CPGBrain(CPGNetwork(("I",), (osc,), (), (0.7, 0.0)))
    assert brain.step(0.0, 0.0)[0] == pytest.approx((2.0 * 0.7 - 0.5) * 0.25 * HINGE_RANGE_RAD)
    loud = Oscillator(w_xy=0.0, w_yx=0.0, gain=10.0)
    assert CPGBrain(CPGNetwork(("I",), (loud,))).step(0.0, 0.0)[0] == HINGE_RANGE_RAD


def test_coupling_drives_the_target_x_neuron() -> None:
    still = Oscillator(w_xy=0.0, w_yx=0.0)
    template = CPGNetwork.for_body(spider(2), still, coupling_weight=0.0)
    index = {c: k for k, c in enumerate(template.couplings)}
    vector = template.to_vector()
    base = len(OSCILLATOR_FIELDS) * template.hinge_count
    first = template.couplings[0]
    vector[base + index[first]] = 0.5
    brain = CPGBrain(template.from_vector(vector))
    brain.step(0.0, 1.0)
    x, _ = brain.state
    target = template.hinges.index(first.target)
    x0 = template.initial_state[0]
    # dx_target/dt = 0.5 * x_source with x_source constant (no other dynamics).
    assert x[target] == pytest.approx(x0 + 0.5 * x0, rel=1e-9)
    untouched = [i for i in range(template.hinge_count) if i != target]
    assert np.allclose(x[untouched], x0)


def test_reset_and_changing_dt() -> None:
    template = CPGNetwork.for_body(spider(2), Oscillator(w_xy=4.0, w_yx=-2.0, bias_x=0.3))
    brain = CPGBrain(template)
    first = [brain.step(k * TICK, TICK) for k in range(50)]
    brain.reset()
    again = [brain.step(k * TICK, TICK) for k in range(50)]
    assert np.array_equal(np.array(first), np.array(again))
    brain.reset()
    for k in range(100):
        brain.step(k * TICK / 2, TICK / 2)
    assert np.allclose(brain.step(0.0, 0.0), first[-1], atol=1e-6)


def test_vector_round_trip_and_bounds() -> None:
    template = CPGNetwork.for_body(spider(2))
    assert template.vector_size == 7 * 8 + 20
    low, high = template.bounds()
    assert low.shape == high.shape == (template.vector_size,)
    assert np.all(low < high)
    vector = np.random.default_rng(0).uniform(low, high)
    network = template.from_vector(vector)
    assert np.array_equal(network.to_vector(), vector)
    assert network.from_vector(template.to_vector()) == template
    with pytest.raises(ValueError, match="expected 76 values"):
        template.from_vector(vector[:-1])


def test_json_round_trip_and_errors() -> None:
    template = CPGNetwork.for_body(spider(2), Oscillator(w_xy=2.0, w_yx=-3.0), 0.1)
    data = json.loads(json.dumps(template.to_json()))
    assert data["kind"] == "cpg"
    assert CPGNetwork.from_json(data) == template
    assert template.matches(spider(2)) and not template.matches(spider(3))
    data["oscillators"][2]["gain"] = "loud"
    with pytest.raises(ValueError, match=r"brain\.oscillators\[2\]\.gain"):
        CPGNetwork.from_json(data)
    bad = template.to_json()
    bad["couplings"][0]["target"] = "nowhere"
    with pytest.raises(ValueError, match="not one of the hinges"):
        CPGNetwork.from_json(bad)
    with pytest.raises(ValueError, match="kind"):
        CPGNetwork.from_json({**template.to_json(), "kind": "spline"})


def test_es_encoding_over_the_cpg_vector() -> None:
    encoding = CPGEncoding.for_body(spider(2))
    assert CPGEncoding.from_json(json.loads(json.dumps(encoding.to_json()))) == encoding
    learner = MuPlusOneES(encoding, 0)
    for _ in range(15):
        genome = learner.ask()
        network = CPGNetwork.from_json(genome)
        vector = encoding.encode(network)
        assert np.all(vector >= encoding.lower) and np.all(vector <= encoding.upper)
        learner.tell(float(-np.sum(vector**2)))
    state = json.loads(json.dumps(learner.state()))
    resumed = MuPlusOneES.from_state(state, CPGEncoding.from_json(state["encoding"]))
    assert resumed.ask() == learner.ask()
    with pytest.raises(ValueError, match="different structure"):
        encoding.encode(CPGNetwork.for_body(spider(3)))
