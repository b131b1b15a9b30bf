"""The hat's bill of materials: the parts to buy and fit, grouped as KiCad's BOM groups them
(one line per value and footprint), so the build pack lists what `make hardware` orders."""

from __future__ import annotations

from dataclasses import dataclass

from hardware.hat.circuit import Circuit, Part, build_circuit

# Symbols that are copper on the board, not parts: nothing to buy or fit.
COPPER_ONLY_SYMBOLS = frozenset({"SolderJumper", "TestPoint", "MountingHole"})


@dataclass(frozen=True)
class HatBomLine:
    """Identical hat parts: their references, value, footprint and what they are."""

    refs: tuple[str, ...]
    value: str
    footprint: str
    description: str
    note: str

    @property
    def quantity(self) -> int:
        """How many to buy."""
        return len(self.refs)


def is_bought(circuit: Circuit, part: Part) -> bool:
    """Whether a part is a component to buy (not a power flag or bare copper)."""
    return not circuit.symbols[part.symbol].power_flag and part.symbol not in COPPER_ONLY_SYMBOLS


def hat_bom(circuit: Circuit | None = None) -> tuple[HatBomLine, ...]:
    """The fitted parts to buy, one line per value and footprint, in circuit order."""
    hat = build_circuit() if circuit is None else circuit
    groups: dict[tuple[str, str], list[Part]] = {}
    for part in hat.parts:
        if part.fitted and is_bought(hat, part):
            groups.setdefault((part.value, hat.footprint_of(part)), []).append(part)
    return tuple(
        HatBomLine(
            tuple(p.ref for p in parts),
            value,
            footprint,
            hat.symbols[parts[0].symbol].description,
            "; ".join(dict.fromkeys(p.note for p in parts if p.note)),
        )
        for (value, footprint), parts in groups.items()
    )
