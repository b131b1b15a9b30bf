"""Study `swap` (thesis ch. 7: the body-brain swap)."""

from sim.study.swap.study import STUDY

__all__ = ["STUDY"]
