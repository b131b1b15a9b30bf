"""Old home of Fix, now arena.vision.pose_filter.Fix (sim/life_arena.py and life_tracking.py)."""

from arena.vision.pose_filter import Fix

__all__ = ["Fix"]
