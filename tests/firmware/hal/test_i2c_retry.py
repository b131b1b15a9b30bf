from __future__ import annotations

import pytest

from firmware.hal.i2c_retry import EIO, EREMOTEIO, ETIMEDOUT, RetryPolicy, StaleGuard, with_retries


class Flaky:
    """Fails with the given errnos in turn, then returns the call count."""

    def __init__(self, errnos: list[int]) -> None:
        self.errnos = list(errnos)
        self.calls = 0

    def __call__(self) -> int:
        self.calls += 1
        if self.errnos:
            code = self.errnos.pop(0)
            raise OSError(code, "bus error")
        return self.calls


def test_transient_errors_are_retried_with_doubling_backoff() -> None:
    waits: list[float] = []
    op = Flaky([EREMOTEIO, EIO])
    assert with_retries(op, RetryPolicy(attempts=3, backoff_s=0.001), waits.append) == 3
    assert waits == [0.001, 0.002]


def test_retries_are_bounded() -> None:
    op = Flaky([ETIMEDOUT] * 5)
    with pytest.raises(OSError):
        with_retries(op, RetryPolicy(attempts=3), lambda s: None)
    assert op.calls == 3


def test_other_errors_are_not_retried() -> None:
    op = Flaky([13])  # EACCES
    with pytest.raises(OSError):
        with_retries(op, RetryPolicy(attempts=3), lambda s: None)
    assert op.calls == 1


def test_guard_keeps_last_good_value_and_tries_once_while_stale() -> None:
    guard: StaleGuard[int] = StaleGuard(-1, RetryPolicy(attempts=3), lambda s: None)
    assert guard.read(lambda: 5).value == 5
    dead = Flaky([ETIMEDOUT] * 10)
    first = guard.read(dead)
    assert (first.value, first.stale, first.failures, dead.calls) == (5, True, 1, 3)
    second = guard.read(dead)
    assert (second.value, second.stale, second.failures, dead.calls) == (5, True, 2, 4)
    fresh = guard.read(lambda: 9)
    assert (fresh.value, fresh.stale, fresh.failures) == (9, False, 0)


def test_bad_policy_is_rejected() -> None:
    with pytest.raises(ValueError, match="attempts"):
        RetryPolicy(attempts=0)
