"""Study `directed` (thesis ch. 6: HyperNEAT CPGs towards a target direction)."""

from sim.study.directed.study import STUDY

__all__ = ["STUDY"]
