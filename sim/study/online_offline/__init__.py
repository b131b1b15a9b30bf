"""Study `online-offline` (thesis ch. 3: evolution of bodies, offline and online)."""

from sim.study.online_offline.study import STUDY

__all__ = ["STUDY"]
