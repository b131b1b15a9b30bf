"""The four learner-controller combinations of thesis §8.2 on one body, for Table 8.1/Fig. 8.4.

- `mpo-spl`: (mu+1)-ES on spline control points (`MuPlusOneES.for_splines`);
- `mpo-cpg`: (mu+1)-ES on the CPG's weights, biases and gains (`CPGEncoding`);
- `cppn-spl`: HyperNEAT CPPNs with 3 inputs (hinge x, hinge y, t_i) and 1 output that write
  every spline's control points (§8.2.2, "CPPNs for splines");
- `cppn-cpg`: HyperNEAT CPPNs with 6 inputs and 3 outputs that write the CPG (`cpg_from_cppn`).

Splines start with 4 control points and gain one every `growth_every` evaluations (§8.2.1, after
Shen et al.: 100), re-interpolated so the curves keep their shape; for the ES the population,
the pending proposal and their fitness carry over (the ES state is rewritten to the larger
encoding), for the CPPN the spline is simply queried at more t_i. A spline CPPN's output o
becomes the control point alpha = clip((o + 1) / 2, 0, 1), so the hinge command 2 alpha - 1 is
o clipped to [-1, 1] (the thesis does not say how the output is scaled). A spline cycle lasts
`gait_period_s` (the thesis gives none; default: the firmware's). Every evaluation is an
isolated trial (`cpg_trials.run_trial`); fitness = straight-line speed; a failed trial scores 0.
Each evaluation's record carries the trial's plausibility figures (sim.twin.plausibility).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import replace
from typing import Any

import numpy as np

from firmware.brains.base import Brain
from firmware.brains.cpg import CPGBrain, CPGEncoding
from firmware.brains.cppn import CPPN, cpg_from_cppn
from firmware.brains.gait_period import DEFAULT_PERIOD_S
from firmware.brains.spline import SplineBrain, SplinePolicy, resample_all
from firmware.learning.base import Learner
from firmware.learning.es import MuPlusOneES, SplineEncoding
from firmware.learning.hyperneat import HyperNEAT
from firmware.learning.hyperneat_settings import HyperNEATSettings
from genome.body import Body
from genome.geometry import hinge_coordinates
from sim.study.cpg_trials import TrialSettings, run_trial, speed_fitness

SCHEMES: tuple[str, ...] = ("mpo-spl", "mpo-cpg", "cppn-spl", "cppn-cpg")
SCHEME_LABELS = {
    "mpo-spl": "MPO-SPL",
    "mpo-cpg": "MPO-CPG",
    "cppn-spl": "CPPN-SPL",
    "cppn-cpg": "CPPN-CPG",
}
INITIAL_SPLINE_SIZE = 4
SPLINE_CPPN_INPUTS = 3
SPLINE_CPPN_OUTPUTS = 1


def spline_size(evaluation: int, growth_every: int, initial: int = INITIAL_SPLINE_SIZE) -> int:
    """Control points at the 1-based `evaluation`: `initial`, plus one per `growth_every`."""
    return initial + (evaluation - 1) // growth_every


def spline_from_cppn(
    cppn: CPPN, body: Body, size: int, period_s: float = DEFAULT_PERIOD_S
) -> SplinePolicy:
    """The body's splines written by a (x, y, t) -> o CPPN: alpha_i = clip((o + 1) / 2, 0, 1)."""
    if (cppn.n_inputs, cppn.n_outputs) != (SPLINE_CPPN_INPUTS, SPLINE_CPPN_OUTPUTS):
        raise ValueError(
            f"spline cppn: needs 3 inputs and 1 output, got {cppn.n_inputs}/{cppn.n_outputs}"
        )
    grid = hinge_coordinates(body)
    hinges = [grid[p.id] for p in body.active_hinges()]
    times = np.arange(size, dtype=np.float64) / size
    rows = [(float(x), float(y), float(t)) for x, y in hinges for t in times]
    out = cppn.evaluate(np.array(rows, dtype=np.float64).reshape(-1, 3))[:, 0]
    alpha = np.clip((np.nan_to_num(out, nan=0.0) + 1.0) / 2.0, 0.0, 1.0)
    return SplinePolicy(alpha.reshape(len(hinges), size), period_s)


def grow_spline_es(es: MuPlusOneES, size: int) -> MuPlusOneES:
    """The same ES over splines of `size` points: members re-interpolated, fitness kept."""
    encoding = es.encoding
    if not isinstance(encoding, SplineEncoding):
        raise ValueError("grow_spline_es: the ES does not learn splines")
    if size == encoding.size:
        return es
    state = es.state()
    larger = replace(encoding, size=size)

    def grown(vectors: Sequence[Sequence[float]]) -> list[list[float]]:
        policies = [encoding.policy(np.asarray(v, dtype=np.float64)) for v in vectors]
        return [larger.encode(p).tolist() for p in resample_all(policies, size)]

    members = state["population"]
    vectors = grown([m["vector"] for m in members] + [state["pending"]["vector"]])
    for member, vector in zip(members, vectors, strict=False):
        member["vector"] = vector
    state["pending"]["vector"] = vectors[-1]
    state["seeds"] = grown(state["seeds"])
    state["encoding"] = larger.to_json()
    return MuPlusOneES.from_state(state)


def make_learner(
    scheme: str,
    body: Body,
    seed: int,
    hyperneat: HyperNEATSettings,
    spline_points: int,
    period_s: float = DEFAULT_PERIOD_S,
) -> Learner:
    """A fresh learner of a scheme for this body (splines of `period_s` per cycle)."""
    hinges = len(body.active_hinges())
    if scheme == "mpo-spl":
        return MuPlusOneES.for_splines(hinges, spline_points, seed, period_s=period_s)
    if scheme == "mpo-cpg":
        return MuPlusOneES(CPGEncoding.for_body(body), seed)
    if scheme == "cppn-spl":
        settings = replace(hyperneat, n_inputs=SPLINE_CPPN_INPUTS, n_outputs=SPLINE_CPPN_OUTPUTS)
        return HyperNEAT(seed, settings)
    if scheme == "cppn-cpg":
        return HyperNEAT(seed, hyperneat)
    raise ValueError(f"learner scheme {scheme!r} is not one of {', '.join(SCHEMES)}")


def _decoder(scheme: str, body: Body, period_s: float) -> Callable[[dict[str, Any], int], Brain]:
    """Genome (as asked) and spline size -> the brain to play."""
    if scheme == "mpo-spl":
        return lambda genome, _size: SplineBrain(SplinePolicy.from_json(genome))
    if scheme == "mpo-cpg":
        return lambda genome, _size: CPGBrain.from_json(genome)
    if scheme == "cppn-spl":
        return lambda genome, size: SplineBrain(
            spline_from_cppn(CPPN.from_json(genome), body, size, period_s)
        )
    return lambda genome, _size: CPGBrain(cpg_from_cppn(CPPN.from_json(genome), body))


def learn(
    scheme: str,
    body: Body,
    evaluations: int,
    trial: TrialSettings,
    seed: int,
    hyperneat: HyperNEATSettings | None = None,
    growth_every: int = 100,
    gait_period_s: float = DEFAULT_PERIOD_S,
) -> list[dict[str, Any]]:
    """Run a scheme for `evaluations` trials; one record per evaluation (speed, best so far,
    plausibility figures)."""
    if evaluations < 1 or growth_every < 1:
        raise ValueError("learn: evaluations and growth_every must be >= 1")
    settings = hyperneat or HyperNEATSettings()
    learner = make_learner(scheme, body, seed, settings, INITIAL_SPLINE_SIZE, gait_period_s)
    decode = _decoder(scheme, body, gait_period_s)
    best = -math.inf
    records: list[dict[str, Any]] = []
    for evaluation in range(1, evaluations + 1):
        size = spline_size(evaluation, growth_every)
        if isinstance(learner, MuPlusOneES) and scheme == "mpo-spl":
            learner = grow_spline_es(learner, size)
        trajectory = run_trial(body, decode(learner.ask(), size), trial)
        value = speed_fitness(trajectory)
        invalid = value is None or not math.isfinite(value)
        score = 0.0 if invalid or value is None else value
        learner.tell(score)
        best = max(best, score)
        records.append(
            {
                "evaluation": evaluation,
                "speed_m_s": score,
                "best_m_s": best,
                "spline_size": size if scheme.endswith("spl") else None,
                "invalid": invalid,
                **trajectory.plausibility_fields(),
            }
        )
    return records
