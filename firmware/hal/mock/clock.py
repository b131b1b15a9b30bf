"""A clock that only moves when told to: for mocks, tests and the simulated twin."""

from __future__ import annotations


class ManualClock:
    """Time in seconds that advances by `sleep` or `advance`; call it to read it."""

    def __init__(self, start_s: float = 0.0) -> None:
        self.now = start_s

    def __call__(self) -> float:
        """The current time (s)."""
        return self.now

    def advance(self, seconds: float) -> None:
        """Move time forward."""
        if not seconds >= 0.0:
            raise ValueError(f"ManualClock: cannot advance by {seconds} s")
        self.now += seconds

    def sleep(self, seconds: float) -> None:
        """A `time.sleep` replacement that advances this clock instead of waiting."""
        self.advance(seconds)
