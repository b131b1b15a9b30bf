"""A numpy Generator's state as JSON, so a resumed learner draws exactly the same numbers."""

from __future__ import annotations

from typing import Any

import numpy as np

# Bit generators a checkpoint may name; the name is the class name numpy reports.
_BIT_GENERATORS: dict[str, type[np.random.BitGenerator]] = {
    "PCG64": np.random.PCG64,
    "PCG64DXSM": np.random.PCG64DXSM,
    "MT19937": np.random.MT19937,
    "Philox": np.random.Philox,
    "SFC64": np.random.SFC64,
}


def make_generator(rng: np.random.Generator | int) -> np.random.Generator:
    """The generator itself, or a fresh PCG64 generator seeded with the integer."""
    if isinstance(rng, np.random.Generator):
        return rng
    if isinstance(rng, bool) or not isinstance(rng, int):
        raise TypeError(f"rng: expected a numpy Generator or an integer seed, got {rng!r}")
    return np.random.default_rng(rng)


def generator_state(rng: np.random.Generator) -> dict[str, Any]:
    """The generator's bit-generator state (a JSON-compatible dict of ints and strings)."""
    return dict(rng.bit_generator.state)


def generator_from_state(state: Any, where: str = "rng") -> np.random.Generator:
    """A generator restored from `generator_state` output; ValueError naming `where` if bad."""
    if not isinstance(state, dict):
        raise ValueError(f"{where}: expected an object, got {type(state).__name__}")
    name = state.get("bit_generator")
    bit_generator_class = _BIT_GENERATORS.get(name) if isinstance(name, str) else None
    if bit_generator_class is None:
        known = ", ".join(sorted(_BIT_GENERATORS))
        raise ValueError(f"{where}.bit_generator: {name!r} is not one of {known}")
    bit_generator = bit_generator_class()
    try:
        bit_generator.state = state
    except (TypeError, ValueError, KeyError) as error:
        raise ValueError(f"{where}: not a valid {name} state ({error})") from None
    return np.random.Generator(bit_generator)
