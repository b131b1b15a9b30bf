"""Lifetime learners: ask for a policy, tell its fitness, checkpoint as JSON."""

from firmware.learning.base import Learner

__all__ = ["Learner"]
