"""A robot's half of an agreement, sent to the mating server until it is acknowledged.

POST <server>/api/mating/offers, signed with the robot's own key (the X-Tol-* headers of
firmware.credentials.signed_requests), with the body {"kind": "offer", "pair": ..., "robot":
3, "partner": 5, "name": "spider9", "fitness": 1.2 | null, "genome": "<canonical JSON genome
text>", "heritage": {...} | null}. Every attempt is signed afresh (new time and nonce); the
server treats the same half sent twice as one. 2xx = acknowledged; 4xx (other than 408/429)
= refused for good, with the server's reason; network errors, 408, 429 and 5xx are retried
with a doubling backoff (capped) until acknowledged, refused, stopped or past the deadline.
"""

from __future__ import annotations

import json
import threading
import time
import urllib.error
import urllib.parse
import urllib.request
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from firmware.credentials import RobotKey, sign_request

OFFERS_PATH = "/api/mating/offers"
RETRYABLE = (408, 425, 429)  # 425: the arena has not heard this robot is fertile yet


@dataclass(frozen=True)
class Offer:
    """One robot's half of an agreed pair."""

    pair: str
    robot: int
    partner: int
    name: str
    genome_json: str
    fitness: float | None = None
    heritage: dict[str, Any] | None = None

    def to_json(self) -> dict[str, Any]:
        """The request body."""
        return {
            "kind": "offer",
            "pair": self.pair,
            "robot": self.robot,
            "partner": self.partner,
            "name": self.name,
            "fitness": self.fitness,
            "genome": self.genome_json,
            "heritage": self.heritage,
        }


@dataclass(frozen=True)
class UploadResult:
    """How an upload ended: acknowledged (with the server's answer) or why not."""

    acknowledged: bool
    status: int | None
    answer: Any
    attempts: int
    error: str | None = None


class OfferClient:
    """Sends offers to one mating server, signed with the robot's key."""

    def __init__(
        self,
        url: str,
        key: RobotKey,
        timeout_s: float = 5.0,
        first_backoff_s: float = 0.2,
        max_backoff_s: float = 5.0,
        wall_clock: Callable[[], float] = time.time,
    ) -> None:
        self.url = url.rstrip("/") + OFFERS_PATH
        self.key = key
        self.timeout_s = timeout_s
        self.first_backoff_s = first_backoff_s
        self.max_backoff_s = max_backoff_s
        self._wall = wall_clock

    def _attempt(self, offer: Offer) -> tuple[int, Any, str | None]:
        data = json.dumps(offer.to_json(), separators=(",", ":"), allow_nan=False).encode()
        target = urllib.parse.urlsplit(self.url).path
        signature = sign_request(self.key, offer.robot, "POST", target, data, self._wall())
        request = urllib.request.Request(
            self.url,
            data=data,
            method="POST",
            headers={"Content-Type": "application/json", "Accept": "application/json"} | signature,
        )
        try:
            with urllib.request.urlopen(request, timeout=self.timeout_s) as response:
                status, raw = response.status, response.read()
        except urllib.error.HTTPError as error:
            status, raw = error.code, error.read()
        except (urllib.error.URLError, OSError, ValueError) as error:
            return 0, None, f"POST {self.url}: {error}"
        try:
            answer = json.loads(raw) if raw else None
        except ValueError:
            answer = None
        return (
            status,
            answer,
            None if status < 400 else f"POST {self.url}: HTTP {status} {answer!r}",
        )

    def upload(
        self,
        offer: Offer,
        stop: threading.Event | None = None,
        deadline_s: float | None = None,
    ) -> UploadResult:
        """Send until acknowledged or refused; stop (an Event) or deadline_s end it early."""
        stop = stop or threading.Event()
        started = time.monotonic()
        wait = self.first_backoff_s
        attempts = 0
        error = None
        while True:
            attempts += 1
            status, answer, error = self._attempt(offer)
            if 200 <= status < 300:
                return UploadResult(True, status, answer, attempts)
            if 400 <= status < 500 and status not in RETRYABLE:
                return UploadResult(False, status, answer, attempts, error)
            if deadline_s is not None and time.monotonic() - started + wait > deadline_s:
                return UploadResult(False, status or None, answer, attempts, error)
            if stop.wait(wait):
                return UploadResult(False, status or None, answer, attempts, error or "stopped")
            wait = min(2.0 * wait, self.max_backoff_s)
