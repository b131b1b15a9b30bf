"""Tests of the PyBullet twin."""
