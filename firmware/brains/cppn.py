"""CPPN: a small feed-forward network that writes a body's CPG (see README.md)."""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from firmware.brains.cpg import (
    DEFAULT_INITIAL_STATE,
    DEFAULT_TIME_SCALE,
    Coupling,
    CPGNetwork,
    Oscillator,
    hinge_neighbours,
)
from firmware.brains.json_fields import (
    as_float,
    as_int,
    as_list,
    require_kind,
    require_object,
)
from firmware.brains.json_fields import field as json_field
from genome.body import Body
from genome.geometry import hinge_coordinates

KIND = "cppn"
CPG_INPUTS = 6
CPG_OUTPUTS = 3
WEIGHT, BIAS, GAIN = 0, 1, 2  # output indices of a CPG-writing CPPN

FloatArray = NDArray[np.float64]


def _sine(z: FloatArray) -> FloatArray:
    return np.sin(z)


def _cosine(z: FloatArray) -> FloatArray:
    return np.cos(z)


def _gaussian(z: FloatArray) -> FloatArray:
    return np.exp(-0.5 * z * z)


def _sigmoid(z: FloatArray) -> FloatArray:
    return 0.5 * (1.0 + np.tanh(0.5 * z))  # = 1 / (1 + exp(-z)), without overflow


def _tanh(z: FloatArray) -> FloatArray:
    return np.tanh(z)


def _linear(z: FloatArray) -> FloatArray:
    return z


def _abs(z: FloatArray) -> FloatArray:
    return np.abs(z)


def _step(z: FloatArray) -> FloatArray:
    return (z > 0.0).astype(np.float64)


ACTIVATIONS: Mapping[str, Callable[[FloatArray], FloatArray]] = {
    "sine": _sine,
    "cosine": _cosine,
    "gaussian": _gaussian,
    "sigmoid": _sigmoid,
    "tanh": _tanh,
    "linear": _linear,
    "abs": _abs,
    "step": _step,
}
ACTIVATION_NAMES: tuple[str, ...] = tuple(ACTIVATIONS)


@dataclass(frozen=True)
class CPPNNode:
    """An output or hidden node: key, activation name and bias."""

    key: int
    activation: str
    bias: float = 0.0


@dataclass(frozen=True)
class CPPNConnection:
    """A weighted connection gene, identified by its innovation number."""

    innovation: int
    source: int
    target: int
    weight: float
    enabled: bool = True


@dataclass(frozen=True)
class GeneSet:
    """Gene identities: hidden-node keys and connection innovation numbers."""

    nodes: frozenset[int] = frozenset()
    innovations: frozenset[int] = frozenset()

    @classmethod
    def of(cls, cppns: Iterable[CPPN]) -> GeneSet:
        """The genes present in any of these CPPNs (inputs and outputs are not genes here)."""
        nodes: set[int] = set()
        innovations: set[int] = set()
        for cppn in cppns:
            nodes.update(n.key for n in cppn.nodes if n.key >= cppn.n_outputs)
            innovations.update(c.innovation for c in cppn.connections)
        return cls(frozenset(nodes), frozenset(innovations))

    def to_json(self) -> dict[str, Any]:
        """{"nodes": [...], "innovations": [...]}, sorted."""
        return {"nodes": sorted(self.nodes), "innovations": sorted(self.innovations)}

    @classmethod
    def from_json(cls, data: Any, where: str = "genes") -> GeneSet:
        """Parse `to_json` output; ValueError naming the bad field."""
        obj = require_object(data, where)
        nodes = as_list(json_field(obj, "nodes", where), f"{where}.nodes")
        innovations = as_list(json_field(obj, "innovations", where), f"{where}.innovations")
        return cls(
            frozenset(as_int(k, f"{where}.nodes[{i}]") for i, k in enumerate(nodes)),
            frozenset(as_int(k, f"{where}.innovations[{i}]") for i, k in enumerate(innovations)),
        )


@dataclass(frozen=True)
class CPPN:
    """A feed-forward CPPN (see the module docstring for keys and activations)."""

    nodes: tuple[CPPNNode, ...]
    connections: tuple[CPPNConnection, ...]
    n_inputs: int = CPG_INPUTS
    n_outputs: int = CPG_OUTPUTS
    # Evaluation plan, topologically sorted: (key, activation, bias, ((source, weight), ...)).
    _plan: tuple[tuple[int, str, float, tuple[tuple[int, float], ...]], ...] = field(
        default=(), init=False, compare=False, repr=False
    )

    def __post_init__(self) -> None:
        if self.n_inputs < 1 or self.n_outputs < 1:
            raise ValueError(
                f"cppn: needs inputs and outputs, got {self.n_inputs}/{self.n_outputs}"
            )
        keys = [n.key for n in self.nodes]
        if len(set(keys)) != len(keys):
            raise ValueError("cppn.nodes: duplicate node keys")
        for n in self.nodes:
            if n.key < 0:
                raise ValueError(f"cppn node {n.key}: negative keys are inputs")
            if n.activation not in ACTIVATIONS:
                known = ", ".join(ACTIVATION_NAMES)
                raise ValueError(
                    f"cppn node {n.key}: unknown activation {n.activation!r} ({known})"
                )
        missing = set(range(self.n_outputs)) - set(keys)
        if missing:
            raise ValueError(f"cppn.nodes: output nodes {sorted(missing)} missing")
        node_keys = set(keys)
        seen_links: set[tuple[int, int]] = set()
        seen_innovations: set[int] = set()
        for c in self.connections:
            where = f"cppn connection {c.innovation}"
            if c.innovation in seen_innovations:
                raise ValueError(f"{where}: innovation number used twice")
            seen_innovations.add(c.innovation)
            if not (-self.n_inputs <= c.source < 0 or c.source in node_keys):
                raise ValueError(f"{where}: unknown source node {c.source}")
            if c.target not in node_keys:
                raise ValueError(f"{where}: unknown target node {c.target}")
            if (c.source, c.target) in seen_links:
                raise ValueError(f"{where}: second connection {c.source} -> {c.target}")
            seen_links.add((c.source, c.target))
        object.__setattr__(self, "_plan", self._make_plan())

    def _make_plan(self) -> tuple[tuple[int, str, float, tuple[tuple[int, float], ...]], ...]:
        incoming: dict[int, list[tuple[int, float]]] = {n.key: [] for n in self.nodes}
        for c in self.connections:
            if c.enabled:
                incoming[c.target].append((c.source, c.weight))
        by_key = {n.key: n for n in self.nodes}
        done: set[int] = set(range(-self.n_inputs, 0))
        plan: list[tuple[int, str, float, tuple[tuple[int, float], ...]]] = []
        pending = sorted(by_key)
        while pending:
            ready = [k for k in pending if all(s in done for s, _ in incoming[k])]
            if not ready:
                raise ValueError(f"cppn: enabled connections form a cycle among nodes {pending}")
            for k in ready:
                node = by_key[k]
                plan.append((k, node.activation, node.bias, tuple(incoming[k])))
                done.add(k)
            pending = [k for k in pending if k not in done]
        return tuple(plan)

    def evaluate(self, inputs: ArrayLike) -> FloatArray:
        """Outputs for one input vector (n_inputs,) -> (n_outputs,), or a batch (m, n) -> (m, k)."""
        x = np.asarray(inputs, dtype=np.float64)
        single = x.ndim == 1
        batch = x[None, :] if single else x
        if batch.ndim != 2 or batch.shape[1] != self.n_inputs:
            raise ValueError(f"cppn: expected inputs of width {self.n_inputs}, got {x.shape}")
        values: dict[int, FloatArray] = {-k - 1: batch[:, k] for k in range(self.n_inputs)}
        zero = np.zeros(batch.shape[0])
        for key, activation, bias, links in self._plan:
            total = zero + bias
            for source, weight in links:
                total = total + weight * values[source]
            values[key] = ACTIVATIONS[activation](total)
        out = np.stack([values[k] for k in range(self.n_outputs)], axis=1)
        return out[0] if single else out

    def genes(self) -> GeneSet:
        """This CPPN's gene identities."""
        return GeneSet.of([self])

    def to_json(self) -> dict[str, Any]:
        """The brain genome {"kind": "cppn", ...}, nodes by key, connections by innovation."""
        return {
            "kind": KIND,
            "inputs": self.n_inputs,
            "outputs": self.n_outputs,
            "nodes": [
                {"key": n.key, "activation": n.activation, "bias": n.bias}
                for n in sorted(self.nodes, key=lambda n: n.key)
            ],
            "connections": [
                {
                    "innovation": c.innovation,
                    "source": c.source,
                    "target": c.target,
                    "weight": c.weight,
                    "enabled": c.enabled,
                }
                for c in sorted(self.connections, key=lambda c: c.innovation)
            ],
        }

    @classmethod
    def from_json(cls, data: Any, where: str = "brain") -> CPPN:
        """Parse a CPPN brain genome; ValueError naming the bad field (e.g. brain.nodes[2].bias)."""
        obj = require_object(data, where)
        require_kind(obj, KIND, where)
        n_inputs = as_int(obj.get("inputs", CPG_INPUTS), f"{where}.inputs", low=1)
        n_outputs = as_int(obj.get("outputs", CPG_OUTPUTS), f"{where}.outputs", low=1)
        nodes = []
        for i, raw in enumerate(as_list(json_field(obj, "nodes", where), f"{where}.nodes")):
            w = f"{where}.nodes[{i}]"
            node = require_object(raw, w)
            activation = json_field(node, "activation", w)
            if not isinstance(activation, str):
                raise ValueError(f"{w}.activation: expected a name, got {activation!r}")
            nodes.append(
                CPPNNode(
                    as_int(json_field(node, "key", w), f"{w}.key", low=0),
                    activation,
                    as_float(node.get("bias", 0.0), f"{w}.bias"),
                )
            )
        connections = []
        raw_connections = as_list(json_field(obj, "connections", where), f"{where}.connections")
        for i, raw in enumerate(raw_connections):
            w = f"{where}.connections[{i}]"
            conn = require_object(raw, w)
            enabled = conn.get("enabled", True)
            if not isinstance(enabled, bool):
                raise ValueError(f"{w}.enabled: expected true or false, got {enabled!r}")
            connections.append(
                CPPNConnection(
                    as_int(json_field(conn, "innovation", w), f"{w}.innovation"),
                    as_int(json_field(conn, "source", w), f"{w}.source"),
                    as_int(json_field(conn, "target", w), f"{w}.target"),
                    as_float(json_field(conn, "weight", w), f"{w}.weight"),
                    enabled,
                )
            )
        try:
            return cls(tuple(nodes), tuple(connections), n_inputs, n_outputs)
        except ValueError as error:
            raise ValueError(f"{where}: {error}") from None


def cpg_queries(
    coordinates: Sequence[tuple[float, float]], neighbours: Sequence[tuple[int, int]]
) -> FloatArray:
    """The CPPN input rows for a CPG, in `cpg_from_cppn`'s order (module docstring table).

    Six rows per hinge (x -> y, y -> x, x -> output, x node, y node, output node), then two
    per neighbour pair (i, j): the couplings j -> i and i -> j.
    """
    rows: list[tuple[float, ...]] = []
    for x, y in coordinates:
        rows += [
            (x, y, 1.0, x, y, -1.0),
            (x, y, -1.0, x, y, 1.0),
            (x, y, 1.0, x, y, 0.0),
            (x, y, 1.0, 0.0, 0.0, 0.0),
            (x, y, -1.0, 0.0, 0.0, 0.0),
            (x, y, 0.0, 0.0, 0.0, 0.0),
        ]
    for i, j in neighbours:
        (xi, yi), (xj, yj) = coordinates[i], coordinates[j]
        rows.append((xj, yj, 0.0, xi, yi, 0.0))  # j -> i
        rows.append((xi, yi, 0.0, xj, yj, 0.0))  # i -> j
    return np.array(rows, dtype=np.float64).reshape(-1, CPG_INPUTS)


def cpg_from_cppn(
    cppn: CPPN,
    body: Body,
    initial_state: tuple[float, float] = DEFAULT_INITIAL_STATE,
    time_scale: float = DEFAULT_TIME_SCALE,
) -> CPGNetwork:
    """The CPG of `body` with weights, biases and gains written by `cppn` (module docstring)."""
    if cppn.n_inputs != CPG_INPUTS or cppn.n_outputs != CPG_OUTPUTS:
        raise ValueError(
            f"cppn: a CPG needs 6 inputs and 3 outputs, got {cppn.n_inputs}/{cppn.n_outputs}"
        )
    hinges = [p.id for p in body.active_hinges()]
    grid = hinge_coordinates(body)
    coordinates = [(float(grid[h][0]), float(grid[h][1])) for h in hinges]
    neighbours = hinge_neighbours(body)
    out = cppn.evaluate(cpg_queries(coordinates, neighbours)) if hinges else np.zeros((0, 3))
    oscillators = []
    for k in range(len(hinges)):
        r = out[6 * k : 6 * k + 6]
        oscillators.append(
            Oscillator(
                w_xy=float(r[0, WEIGHT]),
                w_yx=float(r[1, WEIGHT]),
                w_xo=float(r[2, WEIGHT]),
                bias_x=float(r[3, BIAS]),
                bias_y=float(r[4, BIAS]),
                bias=float(r[5, BIAS]),
                gain=float(r[5, GAIN]),
            )
        )
    couplings = []
    base = 6 * len(hinges)
    for n, (i, j) in enumerate(neighbours):
        couplings.append(Coupling(hinges[j], hinges[i], float(out[base + 2 * n, WEIGHT])))
        couplings.append(Coupling(hinges[i], hinges[j], float(out[base + 2 * n + 1, WEIGHT])))
    return CPGNetwork(
        tuple(hinges), tuple(oscillators), tuple(couplings), initial_state, time_scale
    )
