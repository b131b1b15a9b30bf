"""Robot brains: time and sensors in, hinge targets (radians, within the hinge range) out."""

from firmware.brains.base import NO_SENSORS, Brain, SensorReadings
from firmware.brains.cpg import CPGBrain, CPGEncoding, CPGNetwork, hinge_neighbours
from firmware.brains.cppn import CPPN, GeneSet, cpg_from_cppn, cpg_queries
from firmware.brains.sine import SineBrain, SinePolicy
from firmware.brains.spline import SplineBrain, SplinePolicy

__all__ = [
    "CPPN",
    "NO_SENSORS",
    "Brain",
    "CPGBrain",
    "CPGEncoding",
    "CPGNetwork",
    "GeneSet",
    "SensorReadings",
    "SineBrain",
    "SinePolicy",
    "SplineBrain",
    "SplinePolicy",
    "cpg_from_cppn",
    "cpg_queries",
    "hinge_neighbours",
]
