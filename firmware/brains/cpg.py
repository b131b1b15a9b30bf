"""CPG brain: one differential oscillator per active hinge, neighbours coupled (see README.md)."""

from __future__ import annotations

import math
from dataclasses import astuple, dataclass, fields
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from firmware.brains.base import NO_SENSORS, SensorReadings
from firmware.brains.json_fields import (
    as_float,
    as_list,
    field,
    require_kind,
    require_object,
)
from genome.body import Body
from genome.parts import HINGE_RANGE_RAD

KIND = "cpg"
DEFAULT_INITIAL_STATE = (0.5 * math.sqrt(2.0), 0.5 * math.sqrt(2.0))  # Revolve's 0.707 each
DEFAULT_TIME_SCALE = 1.0
STATE_LIMIT = 1000.0
NEIGHBOUR_EDGES = 2  # tree edges between neighbouring hinges: "separated by one component"

# Bounds for direct-encoding learners (the thesis gives none): oscillator weights of this size
# oscillate at 1 Hz; the output's weight and gain let the command reach +-1 and beyond.
OSCILLATOR_WEIGHT_BOUND = 2.0 * math.pi
BIAS_BOUND = 1.0
OUTPUT_WEIGHT_BOUND = 2.0
GAIN_BOUNDS = (0.0, 2.0)
COUPLING_WEIGHT_BOUND = 1.0

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class Oscillator:
    """Parameters of one hinge's oscillator and output neuron (defaults: a 1/(2 pi) Hz cosine)."""

    w_xy: float = 1.0  # x -> y
    w_yx: float = -1.0  # y -> x
    bias_x: float = 0.0
    bias_y: float = 0.0
    w_xo: float = 1.0  # x -> output
    bias: float = 0.0  # output neuron
    gain: float = 1.0  # output neuron


OSCILLATOR_FIELDS: tuple[str, ...] = tuple(f.name for f in fields(Oscillator))


def _oscillator_bounds() -> tuple[list[float], list[float]]:
    w, b, o = OSCILLATOR_WEIGHT_BOUND, BIAS_BOUND, OUTPUT_WEIGHT_BOUND
    low = [-w, -w, -b, -b, -o, -b, GAIN_BOUNDS[0]]
    high = [w, w, b, b, o, b, GAIN_BOUNDS[1]]
    return low, high


@dataclass(frozen=True)
class Coupling:
    """A weighted connection from the x neuron of hinge `source` to that of hinge `target`."""

    source: str
    target: str
    weight: float


def hinge_neighbours(body: Body, max_edges: int = NEIGHBOUR_EDGES) -> tuple[tuple[int, int], ...]:
    """Pairs (i, j), i < j, of active-hinge indices (depth-first order) that are neighbours.

    Neighbours are at most `max_edges` tree edges apart (module docstring).
    """
    adjacency: dict[str, list[str]] = {}
    for _, part, parent in body.paths():
        adjacency.setdefault(part.id, [])
        if parent is not None:
            adjacency[part.id].append(parent.id)
            adjacency.setdefault(parent.id, []).append(part.id)
    hinges = [p.id for p in body.active_hinges()]
    index = {h: i for i, h in enumerate(hinges)}
    pairs: set[tuple[int, int]] = set()
    for h in hinges:
        frontier, seen = [h], {h}
        for _ in range(max_edges):
            frontier = [n for f in frontier for n in adjacency[f] if n not in seen]
            seen.update(frontier)
            for n in frontier:
                if n in index:
                    i, j = sorted((index[h], index[n]))
                    pairs.add((i, j))
    return tuple(sorted(pairs))


@dataclass(frozen=True)
class CPGNetwork:
    """A CPG for a body: one oscillator per active hinge (servo order) and directed couplings."""

    hinges: tuple[str, ...]
    oscillators: tuple[Oscillator, ...]
    couplings: tuple[Coupling, ...] = ()
    initial_state: tuple[float, float] = DEFAULT_INITIAL_STATE
    time_scale: float = DEFAULT_TIME_SCALE

    def __post_init__(self) -> None:
        if len(self.hinges) != len(self.oscillators):
            raise ValueError(
                f"cpg: {len(self.hinges)} hinges but {len(self.oscillators)} oscillators"
            )
        if len(set(self.hinges)) != len(self.hinges):
            raise ValueError("cpg.hinges: a hinge id appears twice")
        for i, osc in enumerate(self.oscillators):
            for name in OSCILLATOR_FIELDS:
                as_float(getattr(osc, name), f"cpg.oscillators[{i}].{name}")
        known = set(self.hinges)
        links: set[tuple[str, str]] = set()
        for k, c in enumerate(self.couplings):
            where = f"cpg.couplings[{k}]"
            for end in (c.source, c.target):
                if end not in known:
                    raise ValueError(f"{where}: {end!r} is not one of the hinges")
            if c.source == c.target:
                raise ValueError(f"{where}: a hinge cannot be coupled to itself")
            if (c.source, c.target) in links:
                raise ValueError(f"{where}: second coupling {c.source} -> {c.target}")
            links.add((c.source, c.target))
            as_float(c.weight, f"{where}.weight")
        if len(self.initial_state) != 2:
            raise ValueError("cpg.initial_state: expected [x0, y0]")
        for k, v in enumerate(self.initial_state):
            as_float(v, f"cpg.initial_state[{k}]", -STATE_LIMIT, STATE_LIMIT)
        as_float(self.time_scale, "cpg.time_scale", low=0.0, low_open=True)

    @classmethod
    def for_body(
        cls,
        body: Body,
        oscillator: Oscillator = Oscillator(),
        coupling_weight: float = 0.0,
        initial_state: tuple[float, float] = DEFAULT_INITIAL_STATE,
        time_scale: float = DEFAULT_TIME_SCALE,
    ) -> CPGNetwork:
        """The body's CPG structure with every oscillator and coupling set alike."""
        hinges = tuple(p.id for p in body.active_hinges())
        couplings: list[Coupling] = []
        for i, j in hinge_neighbours(body):
            couplings.append(Coupling(hinges[j], hinges[i], coupling_weight))
            couplings.append(Coupling(hinges[i], hinges[j], coupling_weight))
        return cls(hinges, (oscillator,) * len(hinges), tuple(couplings), initial_state, time_scale)

    @property
    def hinge_count(self) -> int:
        """Number of oscillators (active hinges)."""
        return len(self.hinges)

    # Direct encoding: 7 values per oscillator (OSCILLATOR_FIELDS order), then one per coupling.

    @property
    def vector_size(self) -> int:
        """Length of `to_vector()`."""
        return len(OSCILLATOR_FIELDS) * len(self.oscillators) + len(self.couplings)

    def to_vector(self) -> FloatArray:
        """All weights, biases and gains as one vector (oscillators first, then couplings)."""
        values = [v for osc in self.oscillators for v in astuple(osc)]
        values += [c.weight for c in self.couplings]
        return np.array(values, dtype=np.float64)

    def from_vector(self, vector: ArrayLike) -> CPGNetwork:
        """The same structure with parameters taken from `vector` (layout of `to_vector`)."""
        v = np.asarray(vector, dtype=np.float64)
        if v.shape != (self.vector_size,):
            raise ValueError(f"cpg vector: expected {self.vector_size} values, got {v.shape}")
        n = len(OSCILLATOR_FIELDS)
        oscillators = tuple(
            Oscillator(*(float(x) for x in v[n * i : n * i + n]))
            for i in range(len(self.oscillators))
        )
        base = n * len(self.oscillators)
        couplings = tuple(
            Coupling(c.source, c.target, float(v[base + k])) for k, c in enumerate(self.couplings)
        )
        return CPGNetwork(self.hinges, oscillators, couplings, self.initial_state, self.time_scale)

    def bounds(self) -> tuple[FloatArray, FloatArray]:
        """(low, high) per vector entry, for learners that search the vector directly."""
        low, high = _oscillator_bounds()
        lows = low * len(self.oscillators) + [-COUPLING_WEIGHT_BOUND] * len(self.couplings)
        highs = high * len(self.oscillators) + [COUPLING_WEIGHT_BOUND] * len(self.couplings)
        return np.array(lows), np.array(highs)

    def to_json(self) -> dict[str, Any]:
        """The brain genome {"kind": "cpg", ...}."""
        return {
            "kind": KIND,
            "hinges": list(self.hinges),
            "oscillators": [
                {name: getattr(osc, name) for name in OSCILLATOR_FIELDS} for osc in self.oscillators
            ],
            "couplings": [
                {"source": c.source, "target": c.target, "weight": c.weight} for c in self.couplings
            ],
            "initial_state": list(self.initial_state),
            "time_scale": self.time_scale,
        }

    @classmethod
    def from_json(cls, data: Any, where: str = "brain") -> CPGNetwork:
        """Parse a CPG brain genome; ValueError naming the bad field."""
        obj = require_object(data, where)
        require_kind(obj, KIND, where)
        hinges = []
        for i, h in enumerate(as_list(field(obj, "hinges", where), f"{where}.hinges")):
            if not isinstance(h, str):
                raise ValueError(f"{where}.hinges[{i}]: expected a part id, got {h!r}")
            hinges.append(h)
        oscillators = []
        raw = as_list(field(obj, "oscillators", where), f"{where}.oscillators")
        for i, item in enumerate(raw):
            w = f"{where}.oscillators[{i}]"
            osc = require_object(item, w)
            values = {n: as_float(field(osc, n, w), f"{w}.{n}") for n in OSCILLATOR_FIELDS}
            oscillators.append(Oscillator(**values))
        couplings = []
        for i, item in enumerate(as_list(obj.get("couplings", []), f"{where}.couplings")):
            w = f"{where}.couplings[{i}]"
            c = require_object(item, w)
            source, target = field(c, "source", w), field(c, "target", w)
            if not isinstance(source, str) or not isinstance(target, str):
                raise ValueError(f"{w}: source and target must be hinge ids")
            couplings.append(
                Coupling(source, target, as_float(field(c, "weight", w), f"{w}.weight"))
            )
        state = as_list(
            obj.get("initial_state", list(DEFAULT_INITIAL_STATE)), f"{where}.initial_state"
        )
        if len(state) != 2:
            raise ValueError(f"{where}.initial_state: expected [x0, y0]")
        initial = (
            as_float(state[0], f"{where}.initial_state[0]"),
            as_float(state[1], f"{where}.initial_state[1]"),
        )
        time_scale = as_float(
            obj.get("time_scale", DEFAULT_TIME_SCALE), f"{where}.time_scale", 0.0, low_open=True
        )
        try:
            return cls(tuple(hinges), tuple(oscillators), tuple(couplings), initial, time_scale)
        except ValueError as error:
            raise ValueError(f"{where}: {error}") from None

    def matches(self, body: Body) -> bool:
        """Whether this network was made for this body's active hinges (ids and order)."""
        return self.hinges == tuple(p.id for p in body.active_hinges())


def _affine_step(a: FloatArray, b: FloatArray, dt: float) -> tuple[FloatArray, FloatArray]:
    """(M, c) such that z -> M z + c is RK4 over dt (sub-stepped) for dz/dt = a z + b."""
    size = a.shape[0]
    augmented = np.zeros((size + 1, size + 1))
    augmented[:size, :size] = a
    augmented[:size, size] = b
    norm = float(np.abs(augmented).sum(axis=1).max()) * dt
    steps = max(1, math.ceil(norm / 0.5))
    h = augmented * (dt / steps)
    term = np.eye(size + 1)
    taylor = np.eye(size + 1)
    for k in range(1, 5):
        term = term @ h / k
        taylor = taylor + term
    total = np.linalg.matrix_power(taylor, steps)
    return np.ascontiguousarray(total[:size, :size]), np.ascontiguousarray(total[:size, size])


class CPGBrain:
    """Plays a CPGNetwork: integrates the oscillators at the tick rate and drives the hinges."""

    def __init__(self, network: CPGNetwork, hinge_range_rad: float = HINGE_RANGE_RAD) -> None:
        as_float(hinge_range_rad, "cpg hinge_range_rad", low=0.0, low_open=True)
        self._network = network
        self._range = hinge_range_rad
        n = network.hinge_count
        index = {h: i for i, h in enumerate(network.hinges)}
        a = np.zeros((2 * n, 2 * n))
        b = np.zeros(2 * n)
        for i, osc in enumerate(network.oscillators):
            a[i, n + i] = osc.w_yx
            a[n + i, i] = osc.w_xy
            b[i], b[n + i] = osc.bias_x, osc.bias_y
        for c in network.couplings:
            a[index[c.target], index[c.source]] += c.weight
        self._a = a * network.time_scale
        self._b = b * network.time_scale
        self._w_xo = np.array([o.w_xo for o in network.oscillators])
        self._bias = np.array([o.bias for o in network.oscillators])
        self._gain = np.array([o.gain for o in network.oscillators])
        x0, y0 = network.initial_state
        self._initial = np.concatenate([np.full(n, x0), np.full(n, y0)])
        self._state = self._initial.copy()
        self._dt = math.nan
        self._m = np.eye(2 * n)
        self._c = np.zeros(2 * n)

    @classmethod
    def from_json(cls, data: Any, where: str = "brain") -> CPGBrain:
        """A brain for a {"kind": "cpg"} genome."""
        return cls(CPGNetwork.from_json(data, where))

    @property
    def network(self) -> CPGNetwork:
        """The network being played."""
        return self._network

    @property
    def hinge_count(self) -> int:
        """Number of hinge targets per tick."""
        return self._network.hinge_count

    @property
    def state(self) -> tuple[FloatArray, FloatArray]:
        """Copies of the x and y neuron activations."""
        n = self.hinge_count
        return self._state[:n].copy(), self._state[n:].copy()

    def reset(self) -> None:
        """Back to the initial state."""
        self._state = self._initial.copy()

    def commands(self) -> FloatArray:
        """The output neurons' values f = (w_xo * x - bias) * gain, before clipping."""
        x = self._state[: self.hinge_count]
        result: FloatArray = (self._w_xo * x - self._bias) * self._gain
        return result

    def step(self, t: float, dt: float, sensors: SensorReadings = NO_SENSORS) -> FloatArray:
        """Advance the oscillators by dt (t is not used: they are autonomous); hinge angles."""
        if dt > 0.0:
            if dt != self._dt:
                self._m, self._c = _affine_step(self._a, self._b, dt)
                self._dt = dt
            z = self._m @ self._state
            z += self._c
            np.clip(z, -STATE_LIMIT, STATE_LIMIT, out=z)
            self._state = z
        angles = np.clip(self.commands(), -1.0, 1.0)
        angles *= self._range
        return angles


@dataclass(frozen=True)
class CPGEncoding:
    """CPGs of one body as bounded vectors (the VectorEncoding of firmware.learning.es)."""

    template: CPGNetwork

    @classmethod
    def for_body(cls, body: Body) -> CPGEncoding:
        """The encoding of the body's CPG (structure from `CPGNetwork.for_body`)."""
        return cls(CPGNetwork.for_body(body))

    @property
    def lower(self) -> FloatArray:
        """Lower bound of every gene."""
        return self.template.bounds()[0]

    @property
    def upper(self) -> FloatArray:
        """Upper bound of every gene."""
        return self.template.bounds()[1]

    def encode(self, network: CPGNetwork) -> FloatArray:
        """The vector of a network with this structure (e.g. to seed a population)."""
        if network.hinges != self.template.hinges or [
            (c.source, c.target) for c in network.couplings
        ] != [(c.source, c.target) for c in self.template.couplings]:
            raise ValueError("cpg encoding: network has a different structure")
        return network.to_vector()

    def decode(self, vector: FloatArray) -> dict[str, Any]:
        """The {"kind": "cpg"} brain genome of a vector."""
        return self.template.from_vector(vector).to_json()

    def to_json(self) -> dict[str, Any]:
        """{"kind": "cpg", "template": ...}."""
        return {"kind": KIND, "template": self.template.to_json()}

    @classmethod
    def from_json(cls, data: Any, where: str = "encoding") -> CPGEncoding:
        """Parse `to_json` output."""
        obj = require_object(data, where)
        require_kind(obj, KIND, where)
        return cls(CPGNetwork.from_json(field(obj, "template", where), f"{where}.template"))
