"""What runs on the robot's Raspberry Pi: brains, learners, drivers, runtime."""
