"""The firmware in the twin: its buses, FirmwareTwin, the controllers, plausibility."""
