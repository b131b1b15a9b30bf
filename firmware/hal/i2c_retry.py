"""Bounded retries for flaky I2C transactions, and readings that go stale instead of raising.

Servo current on a shared bus makes I2C transactions fail now and then (EREMOTEIO: the chip
did not acknowledge; ETIMEDOUT: the bus hung; EIO). A failed transaction is retried a few
times with a short, doubling backoff; when that does not help, the driver hands back its
last good value marked stale. No sensor fault ever reaches the control loop as an exception.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Generic, TypeVar

# Linux errno values the i2c-dev driver returns (named here: macOS has no EREMOTEIO).
EIO = 5
ETIMEDOUT = 110
EREMOTEIO = 121
RETRYABLE_ERRNOS = frozenset({EIO, ETIMEDOUT, EREMOTEIO})

T = TypeVar("T")


@dataclass(frozen=True)
class RetryPolicy:
    """How often a failed transaction is tried again, and how long to wait in between."""

    attempts: int = 3
    backoff_s: float = 0.0005  # wait before the first retry; doubles for each further one

    def __post_init__(self) -> None:
        if self.attempts < 1:
            raise ValueError(f"RetryPolicy.attempts must be >= 1, got {self.attempts}")
        if not self.backoff_s >= 0.0:
            raise ValueError(f"RetryPolicy.backoff_s must be >= 0, got {self.backoff_s}")


DEFAULT_RETRY = RetryPolicy()


def is_retryable(error: OSError) -> bool:
    """Whether an OSError is a transient bus error worth retrying."""
    return error.errno in RETRYABLE_ERRNOS


def with_retries(
    transaction: Callable[[], T],
    policy: RetryPolicy = DEFAULT_RETRY,
    sleep: Callable[[float], None] = time.sleep,
) -> T:
    """Run an I2C transaction, retrying transient bus errors; re-raises the last error."""
    wait = policy.backoff_s
    for attempt in range(policy.attempts):
        try:
            return transaction()
        except OSError as error:
            if not is_retryable(error) or attempt == policy.attempts - 1:
                raise
        sleep(wait)
        wait *= 2.0
    raise AssertionError("unreachable: the last attempt returns or raises")


def retry_after_failure(
    error: OSError,
    transaction: Callable[[], T],
    policy: RetryPolicy = DEFAULT_RETRY,
    sleep: Callable[[float], None] = time.sleep,
) -> T:
    """What `with_retries` does after its first attempt failed with `error` (re-raises).

    Hot paths make the first attempt themselves and call this only on a failure.
    """
    if policy.attempts == 1 or not is_retryable(error):
        raise error
    sleep(policy.backoff_s)
    rest = RetryPolicy(policy.attempts - 1, policy.backoff_s * 2.0)
    return with_retries(transaction, rest, sleep)


@dataclass(frozen=True)
class Reading(Generic[T]):
    """A sensor value with its freshness: stale values are the last good one (or a fallback)."""

    value: T
    stale: bool = False
    failures: int = 0  # consecutive failed reads; 0 when fresh


class StaleGuard(Generic[T]):
    """Runs a sensor read with retries and turns persistent failures into stale readings.

    While the sensor is stale, each read makes a single attempt (no retries), so a hung
    bus costs the control loop one timeout per tick and not `attempts` of them.
    """

    def __init__(
        self,
        fallback: T,
        policy: RetryPolicy = DEFAULT_RETRY,
        sleep: Callable[[float], None] = time.sleep,
    ) -> None:
        self._last = fallback
        self._fresh: Reading[T] | None = None  # the last fresh reading, of `_last`
        self._policy = policy
        self._sleep = sleep
        self._failures = 0
        self.last_error: OSError | None = None

    @property
    def failures(self) -> int:
        """Consecutive failed reads so far (0 after a good one)."""
        return self._failures

    def read(self, transaction: Callable[[], T]) -> Reading[T]:
        """The fresh value, or the last good one marked stale when the bus keeps failing.

        A fresh read that returns the very object of the last one (a sensor code that did
        not change) gives the same (immutable) Reading again instead of a new one.
        """
        try:
            value = transaction()
        except OSError as error:
            if self._failures > 0:
                return self._stale(error)
            try:
                value = retry_after_failure(error, transaction, self._policy, self._sleep)
            except OSError as last:
                return self._stale(last)
        fresh = self._fresh
        if fresh is None or self._failures > 0 or value is not self._last:
            self._last = value
            self._failures = 0
            fresh = self._fresh = Reading(value)
        return fresh

    def _stale(self, error: OSError) -> Reading[T]:
        self._failures += 1
        self.last_error = error
        return Reading(self._last, stale=True, failures=self._failures)
