"""Camera to floor: frame sources, calibration, marker detection, pose filtering."""
