"""Study `lamarck` (thesis ch. 8-10: lifetime learning and its inheritance)."""

from sim.study.lamarck.study import STUDY

__all__ = ["STUDY"]
