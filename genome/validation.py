"""Body validation: one core at the root, real slots, the limits of Table 3.1, no
self-intersection, and no more servos than the robot has channels."""

from __future__ import annotations

from dataclasses import dataclass

from genome.body import Body, BodyError, Part
from genome.geometry import intersections
from genome.parts import PartType, spec


@dataclass(frozen=True)
class Limits:
    """Genome restrictions; defaults are Table 3.1 and a 16-channel PCA9685 hat."""

    min_parts: int = 3
    max_parts: int = 30
    max_inputs: int = 10
    max_outputs: int = 10
    max_hidden: int = 10
    servo_channels: int = 16


DEFAULT_LIMITS = Limits()


def structural_errors(body: Body) -> list[BodyError]:
    """Problems with the tree itself: core placement, slots, orientations, ids, params."""
    errors: list[BodyError] = []
    if body.root.type is not PartType.CORE:
        errors.append(BodyError("the root must be a CoreComponent", body.root.id))
    seen: set[str] = set()
    stack: list[tuple[Part, int, Part | None]] = [(body.root, -1, None)]
    while stack:
        part, slot, parent = stack.pop()
        if part.id in seen:
            errors.append(BodyError(f"duplicate part id {part.id!r}", part.id))
        seen.add(part.id)
        if parent is not None:
            if part.type is PartType.CORE:
                errors.append(BodyError("a CoreComponent can only be the root", part.id))
            if slot not in spec(parent.type).child_slots:
                errors.append(
                    BodyError(f"{parent.type.value} {parent.id} has no slot {slot}", part.id)
                )
        if part.orientation not in (0, 1, 2, 3):
            errors.append(BodyError(f"orientation {part.orientation} not in 0-3", part.id))
        slots = {s for s, _ in part.children}
        if len(slots) != len(part.children):
            errors.append(BodyError("two children in one slot", part.id))
        ps = spec(part.type).params
        if len(part.params) != len(ps):
            errors.append(
                BodyError(
                    f"{part.type.value} takes {len(ps)} parameters, got {len(part.params)}",
                    part.id,
                )
            )
        else:
            for value, p in zip(part.params, ps, strict=True):
                if not p.low <= value <= p.high:
                    errors.append(
                        BodyError(
                            f"{p.name} {value:g} {p.unit} outside {p.low:g}..{p.high:g}", part.id
                        )
                    )
        stack.extend((c, s, part) for s, c in reversed(part.children))
    return errors


def limit_errors(body: Body, limits: Limits = DEFAULT_LIMITS) -> list[BodyError]:
    """Violations of the size, input, output and servo-channel limits."""
    n = inputs = outputs = servos = 0
    for part in body.parts():
        s = spec(part.type)
        n += 1
        inputs += s.inputs
        outputs += s.outputs
        servos += s.servo is not None
    errors: list[BodyError] = []
    if n < limits.min_parts:
        errors.append(BodyError(f"{n} parts, fewer than the minimum {limits.min_parts}"))
    if n > limits.max_parts:
        errors.append(BodyError(f"{n} parts, more than the maximum {limits.max_parts}"))
    if inputs > limits.max_inputs:
        errors.append(BodyError(f"{inputs} inputs, more than {limits.max_inputs}"))
    if outputs > limits.max_outputs:
        errors.append(BodyError(f"{outputs} outputs, more than {limits.max_outputs}"))
    if servos > limits.servo_channels:
        errors.append(
            BodyError(f"{servos} servos, more than the {limits.servo_channels} servo channels")
        )
    return errors


def intersection_errors(body: Body) -> list[BodyError]:
    """Parts that overlap in the rest pose."""
    return [BodyError(f"intersects part {b}", a) for a, b in intersections(body)]


def body_errors(body: Body, limits: Limits = DEFAULT_LIMITS) -> list[BodyError]:
    """Every problem with a body; an empty list means it is valid."""
    errors = structural_errors(body)
    if errors:
        return errors
    return limit_errors(body, limits) + intersection_errors(body)


def is_valid(body: Body, limits: Limits = DEFAULT_LIMITS) -> bool:
    """Whether the body passes every check."""
    return not body_errors(body, limits)


def validate(body: Body, limits: Limits = DEFAULT_LIMITS) -> None:
    """Raise the first BodyError, if any."""
    errors = body_errors(body, limits)
    if errors:
        raise errors[0]
