"""The simulated world: physics, the scene (plane or arena), light, servos, robot bodies."""
