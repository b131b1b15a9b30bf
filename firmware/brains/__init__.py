"""Robot brains: time and sensors in, hinge targets (radians, within the hinge range) out."""

from firmware.brains.base import Brain, SensorReadings

__all__ = ["Brain", "SensorReadings"]
