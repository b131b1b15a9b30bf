"""CPPN evaluator and the CPPN -> CPG queries of thesis §10.2.2."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from firmware.brains.cpg import CPGBrain, hinge_neighbours
from firmware.brains.cppn import (
    ACTIVATIONS,
    CPPN,
    CPPNConnection,
    CPPNNode,
    cpg_from_cppn,
)
from genome.geometry import hinge_coordinates
from tests.firmware.zoo_bodies import spider

X1, Y1, Z1, X2, Y2, Z2 = -1, -2, -3, -4, -5, -6  # input keys


def _linear(weight: dict[int, float], bias: dict[int, float], gain: dict[int, float]) -> CPPN:
    """A CPPN whose three outputs are linear in the inputs (key -> coefficient)."""
    nodes = tuple(CPPNNode(k, "linear") for k in range(3))
    connections: list[CPPNConnection] = []
    for target, terms in enumerate((weight, bias, gain)):
        for source, w in terms.items():
            connections.append(CPPNConnection(len(connections) + 1, source, target, w))
    return CPPN(nodes, tuple(connections))


def test_weight_identity_on_x1_gives_the_hinge_x_coordinate() -> None:
    body = spider(2)
    network = cpg_from_cppn(_linear({X1: 1.0}, {}, {}), body)
    grid = hinge_coordinates(body)
    for hinge, osc in zip(network.hinges, network.oscillators, strict=True):
        assert osc.w_xy == osc.w_yx == osc.w_xo == grid[hinge][0]
    for c in network.couplings:
        assert c.weight == grid[c.source][0]


def test_every_parameter_uses_the_documented_coordinates() -> None:
    body = spider(2)
    grid = hinge_coordinates(body)
    # Each output encodes all six inputs at once: digits of distinct powers of ten.
    code = {X1: 1e5, Y1: 1e4, Z1: 1e3, X2: 1e2, Y2: 1e1, Z2: 1.0}
    network = cpg_from_cppn(_linear(code, code, {k: 2 * v for k, v in code.items()}), body)

    def query(*xs: float) -> float:
        return sum(c * x for c, x in zip(code.values(), xs, strict=True))

    for hinge, osc in zip(network.hinges, network.oscillators, strict=True):
        x, y = grid[hinge]
        assert osc.w_xy == query(x, y, 1, x, y, -1)
        assert osc.w_yx == query(x, y, -1, x, y, 1)
        assert osc.w_xo == query(x, y, 1, x, y, 0)
        assert osc.bias_x == query(x, y, 1, 0, 0, 0)
        assert osc.bias_y == query(x, y, -1, 0, 0, 0)
        assert osc.bias == query(x, y, 0, 0, 0, 0)
        assert osc.gain == 2 * query(x, y, 0, 0, 0, 0)
    hinges = network.hinges
    expected = set()
    for i, j in hinge_neighbours(body):
        for s, t in ((hinges[i], hinges[j]), (hinges[j], hinges[i])):
            (sx, sy), (tx, ty) = grid[s], grid[t]
            expected.add((s, t, query(sx, sy, 0, tx, ty, 0)))
    assert {(c.source, c.target, c.weight) for c in network.couplings} == expected


def test_activations() -> None:
    z = np.array([-1.0, 0.0, 0.5])
    assert np.allclose(ACTIVATIONS["sine"](z), np.sin(z))
    assert np.allclose(ACTIVATIONS["cosine"](z), np.cos(z))
    assert np.allclose(ACTIVATIONS["gaussian"](z), np.exp(-(z**2) / 2))
    assert np.allclose(ACTIVATIONS["sigmoid"](z), 1 / (1 + np.exp(-z)))
    assert np.allclose(ACTIVATIONS["tanh"](z), np.tanh(z))
    assert np.allclose(ACTIVATIONS["linear"](z), z)
    assert np.allclose(ACTIVATIONS["abs"](z), np.abs(z))
    assert np.array_equal(ACTIVATIONS["step"](z), [0.0, 0.0, 1.0])
    assert ACTIVATIONS["sigmoid"](np.array([-1e4]))[0] == 0.0  # no overflow warning


def test_hidden_nodes_biases_and_disabled_connections() -> None:
    nodes = (
        CPPNNode(0, "linear", 0.25),
        CPPNNode(1, "tanh"),
        CPPNNode(2, "linear"),
        CPPNNode(7, "sine", 0.1),
    )
    connections = (
        CPPNConnection(1, X1, 7, 2.0),
        CPPNConnection(2, 7, 0, 3.0),
        CPPNConnection(3, Y2, 1, 1.0),
        CPPNConnection(4, X1, 0, 100.0, enabled=False),
    )
    cppn = CPPN(nodes, connections)
    inputs = np.array([0.3, 0, 0, 0, -0.7, 0])
    out = cppn.evaluate(inputs)
    assert out[0] == pytest.approx(0.25 + 3.0 * math.sin(2.0 * 0.3 + 0.1))
    assert out[1] == pytest.approx(math.tanh(-0.7))
    assert out[2] == 0.0
    batch = np.stack([inputs, -inputs])
    assert np.allclose(cppn.evaluate(batch)[0], out)


def test_json_round_trip_and_errors() -> None:
    cppn = _linear({X1: 1.0, Z2: -0.5}, {Y1: 2.0}, {})
    data = json.loads(json.dumps(cppn.to_json()))
    assert data["kind"] == "cppn"
    assert CPPN.from_json(data) == cppn
    data["nodes"][1]["activation"] = "wobble"
    with pytest.raises(ValueError, match="unknown activation 'wobble'"):
        CPPN.from_json(data)
    data = cppn.to_json()
    data["connections"][0]["weight"] = None
    with pytest.raises(ValueError, match=r"brain\.connections\[0\]\.weight"):
        CPPN.from_json(data)


def test_rejects_cycles_and_dangling_connections() -> None:
    nodes = tuple(CPPNNode(k, "linear") for k in (0, 1, 2, 3, 4))
    cycle = (CPPNConnection(1, 3, 4, 1.0), CPPNConnection(2, 4, 3, 1.0))
    with pytest.raises(ValueError, match="cycle"):
        CPPN(nodes, cycle)
    with pytest.raises(ValueError, match="unknown source"):
        CPPN(nodes, (CPPNConnection(1, -9, 0, 1.0),))
    with pytest.raises(ValueError, match="output nodes"):
        CPPN(nodes[1:], ())
    with pytest.raises(ValueError, match="innovation number used twice"):
        CPPN(nodes, (CPPNConnection(1, -1, 0, 1.0), CPPNConnection(1, -2, 0, 1.0)))


def test_a_cppn_written_cpg_plays_within_range() -> None:
    rng = np.random.default_rng(5)
    nodes = (CPPNNode(0, "sine"), CPPNNode(1, "tanh"), CPPNNode(2, "gaussian"))
    connections = tuple(
        CPPNConnection(6 * t + s + 1, -s - 1, t, float(rng.normal()))
        for t in range(3)
        for s in range(6)
    )
    body = spider(2)
    brain = CPGBrain(cpg_from_cppn(CPPN(nodes, connections), body))
    for k in range(3000):
        angles = brain.step(k * 0.02, 0.02)
        assert angles.shape == (8,)
        assert np.all(np.abs(angles) <= math.radians(45.0))
