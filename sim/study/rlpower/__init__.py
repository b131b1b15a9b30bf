"""Study `rlpower` (thesis ch. 4: RL PoWER A-D on the 12 zoo robots, online)."""

from sim.study.rlpower.study import STUDY

__all__ = ["STUDY"]
