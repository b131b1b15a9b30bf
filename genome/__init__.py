"""The genetic code of the robots: parts, body trees, file formats, geometry, variation and
measures. Pure Python + numpy, so it runs on the robot's Raspberry Pi too."""

from genome.body import Body, BodyError, Part
from genome.genome import Genome, Lineage, RoboGenBrain
from genome.parts import PartType, spec
from genome.validation import DEFAULT_LIMITS, Limits, body_errors, is_valid, validate

__all__ = [
    "DEFAULT_LIMITS",
    "Body",
    "BodyError",
    "Genome",
    "Limits",
    "Lineage",
    "Part",
    "PartType",
    "RoboGenBrain",
    "body_errors",
    "is_valid",
    "spec",
    "validate",
]
