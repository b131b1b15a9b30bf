"""The studies and backends `python -m sim study` offers, by name, without importing them.

The command line is built for every `python -m sim` command (`sim life` too); importing the
studies themselves (their reports pull in matplotlib, scipy and pandas) costs about 1.8 s, so
the parser takes the names from here and sim.study.registry checks they match its studies.
"""

from __future__ import annotations

STUDY_NAMES = ("rlpower", "online-offline", "directed", "swap", "lamarck")
BACKENDS = ("local", "ray")
