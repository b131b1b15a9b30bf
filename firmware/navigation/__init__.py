"""Heading for the mating corner: a repertoire of the robot's own measured gaits and a planner
that picks from it by the bearing to the LEDs (firmware/navigation/README.md)."""
