"""Morphological descriptors of a body (thesis ch. 10 Appendix B, after Miras et al.) and counts.

Conventions used by every descriptor (m = number of parts, the core included):

- Attached faces of a part = its occupied child slots, plus the face touching its parent
  (every part but the core has one). So the core has up to 4 (its slots 0-3), a fixed
  brick up to 4 (parent face + child slots 0, 1, 2), hinges and parametric joints up to 2
  (parent face + far face), sensors exactly 1.
- The top-down grid is genome.geometry's: the core at (0, 0), one cell per part, +x the
  core's right (slot 1), +y its back (slot 3). A part whose slot points up or down (a side
  face turned by an orientation) shares its parent's cell.
- Width is the x extent of the occupied cells, length the y extent, both in cells
  (max - min + 1).
"""

from __future__ import annotations

from collections import Counter
from dataclasses import asdict, dataclass

from genome.body import Body, Part
from genome.geometry import poses
from genome.parts import PartType
from genome.validation import DEFAULT_LIMITS, Limits, structural_errors

# Parts an effective joint must connect (thesis: "the core-component or a brick").
_RIGID = (PartType.CORE, PartType.FIXED_BRICK)
_SENSORS = (PartType.TOUCH_SENSOR, PartType.LIGHT_SENSOR)
_JOINTS = (PartType.ACTIVE_HINGE, PartType.PASSIVE_HINGE)

Cell = tuple[int, int]


@dataclass(frozen=True)
class Descriptors:
    """The eight descriptors of Miras et al., each in [0, 1] for bodies within the limits."""

    branching: float
    limbs: float
    length_of_limbs: float
    coverage: float
    joints: float
    proportion: float
    symmetry: float
    size: float


@dataclass(frozen=True)
class _Counts:
    """The raw numbers the descriptors are ratios of."""

    parts: int
    branching_modules: int
    limb_modules: int
    extension_modules: int
    effective_joints: int
    width_cells: int
    length_cells: int
    occupied_cells: int
    symmetry_horizontal: float
    symmetry_vertical: float


def _attached_faces(part: Part, is_root: bool) -> int:
    """Faces of a part joined to another part: children, plus the parent face if any."""
    return len(part.children) + (0 if is_root else 1)


def _effective_joint(part: Part, parent: Part | None) -> bool:
    """A hinge (active or passive) with the core or a brick on both of its faces."""
    if part.type not in _JOINTS or parent is None or parent.type not in _RIGID:
        return False
    return any(child.type in _RIGID for _, child in part.children)


def _mirror_ratio(cells: Counter[Cell], axis: int) -> float:
    """Share of the parts off a spine through the core that have a mirror image across it.

    axis 1 mirrors y -> -y (the horizontal spine y = 0), axis 0 mirrors x -> -x (the
    vertical spine x = 0). Parts on the spine are not compared. Parts stacked in one cell
    are matched one to one: a cell with n parts against its mirror cell with k parts gives
    min(n, k) matches on each side, so every matched pair counts twice. With nothing off
    the spine to compare the ratio is 0, as in the original definition (matched / compared).
    """
    compared = 0
    matched = 0
    for cell, n in cells.items():
        if cell[axis] == 0:
            continue
        mirror = (-cell[0], cell[1]) if axis == 0 else (cell[0], -cell[1])
        compared += n
        matched += min(n, cells.get(mirror, 0))
    return matched / compared if compared else 0.0


def _counts(body: Body) -> _Counts:
    errors = structural_errors(body)
    if errors:
        raise errors[0]
    branching = limbs = extensions = joints = 0
    for path, part, parent in body.paths():
        is_root = not path
        faces = _attached_faces(part, is_root)
        branching += faces == 4
        if not is_root:
            limbs += faces == 1
            extensions += faces == 2
        joints += _effective_joint(part, parent)
    cells: Counter[Cell] = Counter(pose.grid for pose in poses(body))
    xs = [x for x, _ in cells]
    ys = [y for _, y in cells]
    return _Counts(
        parts=len(body),
        branching_modules=branching,
        limb_modules=limbs,
        extension_modules=extensions,
        effective_joints=joints,
        width_cells=max(xs) - min(xs) + 1,
        length_cells=max(ys) - min(ys) + 1,
        occupied_cells=len(cells),
        symmetry_horizontal=_mirror_ratio(cells, 1),
        symmetry_vertical=_mirror_ratio(cells, 0),
    )


def max_branching_modules(m: int) -> int:
    """Most parts with four attached faces a body of m parts can have: floor((m - 2) / 3)."""
    return max(m - 2, 0) // 3


def max_limb_modules(m: int) -> int:
    """Most parts with one attached face (the core aside) in a body of m parts (eq. 10.2)."""
    if m >= 6:
        return 2 * ((m - 6) // 3) + (m - 6) % 3 + 4
    return max(m - 1, 0)


def _descriptors(c: _Counts, limits: Limits) -> Descriptors:
    m = c.parts
    b_max = max_branching_modules(m)
    l_max = max_limb_modules(m)
    e_max = m - 2
    j_max = (m - 1) // 2
    sides = sorted((c.width_cells, c.length_cells))
    return Descriptors(
        branching=c.branching_modules / b_max if m >= 5 else 0.0,
        limbs=c.limb_modules / l_max if l_max > 0 else 0.0,
        length_of_limbs=c.extension_modules / e_max if m >= 3 else 0.0,
        # Occupied cells rather than m, so stacked parts cannot push coverage above 1.
        coverage=c.occupied_cells / (c.width_cells * c.length_cells),
        joints=c.effective_joints / j_max if m >= 3 else 0.0,
        proportion=sides[0] / sides[1],
        symmetry=max(c.symmetry_horizontal, c.symmetry_vertical),
        size=m / limits.max_parts,
    )


def descriptors(body: Body, limits: Limits = DEFAULT_LIMITS) -> Descriptors:
    """The eight morphological descriptors; size is relative to limits.max_parts.

    branching = b / floor((m-2)/3) for m >= 5, b = parts with 4 attached faces (a core
      or brick with every slot used);
    limbs = l / l_max (eq. 10.2), l = parts other than the core with 1 attached face;
    length_of_limbs = e / (m - 2) for m >= 3, e = parts other than the core with exactly
      2 attached faces (a hinge with a child, a brick with one child);
    coverage = occupied cells / (width x length);
    joints = j / floor((m-1)/2) for m >= 3, j = hinges (active or passive) whose parent
      and child are both the core or a brick;
    proportion = shorter / longer of width and length;
    symmetry = max of the mirror ratios about the spines y = 0 and x = 0 through the core;
    size = m / limits.max_parts.
    """
    return _descriptors(_counts(body), limits)


def _depth(body: Body) -> int:
    """Longest chain of parts below the core (0 for the core alone)."""
    return max(len(path) for path, _, _ in body.paths())


def measure(body: Body, limits: Limits = DEFAULT_LIMITS) -> dict[str, float | int]:
    """Descriptors plus part counts and grid extents, as printed by `genome measure`."""
    c = _counts(body)
    values: dict[str, float | int] = {
        "parts": c.parts,
        "bricks": body.count(PartType.FIXED_BRICK),
        "active_hinges": body.count(PartType.ACTIVE_HINGE),
        "passive_hinges": body.count(PartType.PASSIVE_HINGE),
        "parametric_joints": body.count(PartType.PARAMETRIC_JOINT),
        "sensors": sum(body.count(t) for t in _SENSORS),
        "inputs": body.inputs(),
        "outputs": body.outputs(),
        "depth": _depth(body),
        "width_cells": c.width_cells,
        "length_cells": c.length_cells,
        "occupied_cells": c.occupied_cells,
        "branching_modules": c.branching_modules,
        "limb_modules": c.limb_modules,
        "extension_modules": c.extension_modules,
        "effective_joints": c.effective_joints,
        "symmetry_horizontal": c.symmetry_horizontal,
        "symmetry_vertical": c.symmetry_vertical,
    }
    values.update(asdict(_descriptors(c, limits)))
    return values
