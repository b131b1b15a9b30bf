"""Robot bodies for the twin: layout from the genome, PyBullet builder, URDF."""
