"""Client of the arena's tracking server: start an evaluation window, fetch its fitness."""

from __future__ import annotations

import json
import math
import time
import urllib.error
import urllib.parse
import urllib.request
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

from cryptography.hazmat.primitives.asymmetric.ed25519 import Ed25519PublicKey

from firmware.credentials import Certificate, CertificateError, RobotKey, sign_request
from firmware.name_resolution import BoundedResolver, is_address
from firmware.navigation.arena_view import ArenaView
from firmware.navigation.pose import Pose, finite_fields

# The arena server's HTTP port: `arena serve`'s default and the robots' default tracking URL
# (one number, defined here because the robot's firmware cannot import the arena).
ARENA_HTTP_PORT = 8080
DEFAULT_ARENA_URL = f"http://arena.local:{ARENA_HTTP_PORT}"

RETRY_BACKOFF_S = 0.2
# The fitness endpoint's fields (metres, metres, seconds): the arena writes them, robots read
# them (arena.server.api.payloads imports these).
DISPLACEMENT_FIELD = "displacement"
PATH_FIELD = "path"
DURATION_FIELD = "duration"
FITNESS_FIELDS = (DISPLACEMENT_FIELD, PATH_FIELD, DURATION_FIELD)
# Eq. 6.5 and its parts towards a direction, when asked for with ?target_deg=...&target_ref=...
DIRECTED_FIELD = "directed"
# The window's start and end poses ({"start": pose, "end": pose}, each {x, y, heading} or null).
POSES_FIELD = "poses"
# A robot whose last fix is older than this (s) is not counted as standing in the way.
OTHERS_MAX_AGE_S = 60.0
# The query that asks for the projection of the window's walk on the bearing of the LEDs.
TOWARDS_LIGHT_QUERY = "target_deg=0&target_ref=light"
# A window moving faster than this was not walked: 9 g servos move a modular robot a few cm/s
# (Table 4.3: at most 6 cm/s), so it is a tracking jump or a broken arena. The arena's own
# window reports use the same limit.
MAX_PLAUSIBLE_SPEED_M_S = 1.0


def walked_path(path_m: float, displacement_m: float) -> float:
    """A trail's length, never shorter than the straight distance it covers (the tracker's
    deadband can leave the summed path a little short of it)."""
    return max(path_m, displacement_m)


@dataclass(frozen=True)
class WindowMeasurement:
    """What the tracker saw during one evaluation window."""

    displacement_m: float
    path_m: float
    duration_s: float
    # Metres walked towards the LEDs (eq. 6.2 along their bearing at the start; negative
    # when walking away), when the robot asked for it (TrackingClient towards_light).
    towards_light_m: float | None = None
    # Where the window started and where the robot is at its end (the arena's smoothed poses).
    start_pose: Pose | None = None
    end_pose: Pose | None = None

    @classmethod
    def of(
        cls,
        displacement_m: float,
        path_m: float,
        duration_s: float,
        towards_light_m: float | None = None,
        poses: tuple[Pose | None, Pose | None] = (None, None),
    ) -> WindowMeasurement:
        """A measurement from a tracker's figures (the path made at least the distance)."""
        return cls(
            displacement_m,
            walked_path(path_m, displacement_m),
            duration_s,
            towards_light_m,
            *poses,
        )


def implausibility(measurement: WindowMeasurement) -> str | None:
    """Why no walking robot makes this measurement, or None when one could."""
    duration = measurement.duration_s
    if not duration > 0.0:
        return f"a window of {duration:g} s"
    for what, metres in (
        ("displacement", measurement.displacement_m),
        ("path", measurement.path_m),
    ):
        speed = metres / duration
        if not speed <= MAX_PLAUSIBLE_SPEED_M_S:
            return (
                f"{what} {metres:.3g} m in {duration:.3g} s is {speed:.3g} m/s "
                f"(> {MAX_PLAUSIBLE_SPEED_M_S:g} m/s): not a walking robot"
            )
    return None


def _number(body: Mapping[str, Any], name: str) -> float | None:
    value = body.get(name)
    if isinstance(value, int | float) and not isinstance(value, bool):
        number = float(value)
        return number if math.isfinite(number) and number >= 0.0 else None
    return None


def measurement_from_json(body: Any) -> WindowMeasurement | None:
    """A measurement from the fitness endpoint's JSON, or None when it is not a valid one."""
    if not isinstance(body, Mapping) or body.get("valid", True) is False:
        return None
    displacement = _number(body, DISPLACEMENT_FIELD)
    path = _number(body, PATH_FIELD)
    duration = _number(body, DURATION_FIELD)
    if displacement is None or path is None or duration is None:
        return None
    directed = body.get(DIRECTED_FIELD)
    towards = None
    if isinstance(directed, Mapping) and directed.get("target_ref") == "light":
        projection = directed.get("projection")
        if isinstance(projection, int | float) and not isinstance(projection, bool):
            towards = float(projection) if math.isfinite(projection) else None
    poses = body.get(POSES_FIELD)
    start, end = (
        (Pose.from_json(poses.get("start")), Pose.from_json(poses.get("end")))
        if isinstance(poses, Mapping)
        else (None, None)
    )
    return WindowMeasurement.of(displacement, path, duration, towards, (start, end))


class TrackingClient:
    """Talks to one arena for one marker; safe to use from a worker thread."""

    def __init__(
        self,
        url: str,
        marker_id: int,
        key: RobotKey | None = None,
        timeout_s: float = 2.0,
        retries: int = 3,
        sleep: Callable[[float], None] = time.sleep,
        resolver: BoundedResolver | None = None,
        wall_clock: Callable[[], float] = time.time,
        towards_light: bool = False,
    ) -> None:
        self.base = url.rstrip("/")
        self.marker_id = marker_id
        self.towards_light = towards_light  # also ask how far the window walked to the LEDs
        self.key = key
        self._wall = wall_clock
        self.timeout_s = timeout_s
        self.retries = retries
        self._sleep = sleep
        self._resolver = resolver if resolver is not None else BoundedResolver(timeout_s)
        self.last_error: str | None = None

    def _url(self, action: str) -> str:
        if action.startswith("/"):
            return f"{self.base}{action}"
        return f"{self.base}/api/tracking/{self.marker_id}/{action}"

    def _resolved(self, url: str) -> tuple[str, str | None]:
        """The URL with its host name replaced by an address resolved in bounded time, and
        the Host header that keeps the name (None when the URL has an address already)."""
        parts = urllib.parse.urlsplit(url)
        host = parts.hostname
        if host is None or is_address(host):
            return url, None
        address = self._resolver.resolve(host, parts.port or 80)
        netloc = f"[{address}]" if ":" in address else address
        if parts.port is not None:
            netloc += f":{parts.port}"
        return urllib.parse.urlunsplit(parts._replace(netloc=netloc)), parts.netloc

    def _request(
        self, method: str, action: str, body: dict[str, Any] | None = None
    ) -> tuple[int, Any] | None:
        """(status, JSON body or None) of the first answer, retrying network errors and 5xx.

        `action` is a tracking action of this marker ("start") or an absolute API path."""
        data = json.dumps(body or {}).encode() if method == "POST" else None
        wait = RETRY_BACKOFF_S
        for attempt in range(self.retries + 1):
            headers = self._headers(method, self._url(action), data)
            try:
                url, host = self._resolved(self._url(action))
                request = urllib.request.Request(
                    url,
                    data=data,
                    headers=headers | ({"Host": host} if host else {}),
                    method=method,
                )
                with urllib.request.urlopen(request, timeout=self.timeout_s) as response:
                    status, raw = response.status, response.read()
            except urllib.error.HTTPError as error:
                status, raw = error.code, error.read()
            except (urllib.error.URLError, OSError, ValueError) as error:
                self.last_error = f"{method} {self._url(action)}: {error}"
                status, raw = 0, b""
            if 0 < status < 500:
                try:
                    body = json.loads(raw) if raw else None
                except ValueError:
                    body = None
                if status >= 400:
                    self.last_error = f"{method} {self._url(action)}: HTTP {status} {body!r}"
                return status, body
            if status >= 500:
                self.last_error = f"{method} {self._url(action)}: HTTP {status}"
            if attempt < self.retries:
                self._sleep(wait)
                wait *= 2.0
        return None

    def _headers(self, method: str, url: str, data: bytes | None) -> dict[str, str]:
        """JSON headers, signed afresh (a retry is a new request: a new time and nonce)."""
        headers = {"Accept": "application/json"}
        if data is not None:
            headers["Content-Type"] = "application/json"
        if self.key is not None:
            parts = urllib.parse.urlsplit(url)
            target = parts.path + (f"?{parts.query}" if parts.query else "")
            headers |= sign_request(
                self.key, self.marker_id, method, target, data or b"", self._wall()
            )
        return headers

    def fetch_certificate(self, authority: Ed25519PublicKey) -> Certificate | None:
        """The arena's certificate of this robot's key, checked against the arena's public
        key (pinned in robot.toml); None, with the reason in last_error, when there is none."""
        if self.key is None:
            self.last_error = "no robot key (paths.key): no certificate to fetch"
            return None
        path = f"/api/robots/{self.marker_id}/certificate"
        answer = self._request("GET", path)
        if answer is None or not 200 <= answer[0] < 300:
            return None
        try:
            certificate = Certificate.from_json(answer[1], f"GET {path}")
            certificate.verify(authority, self._wall())
        except CertificateError as error:
            self.last_error = str(error)
            return None
        if certificate.marker != self.marker_id or certificate.public_key != self.key.public_hex:
            self.last_error = (
                f"GET {path}: the certificate is for robot {certificate.marker}'s key "
                f"{certificate.public_key[:12]}..., not this robot's ({self.key.public_hex[:12]}"
                "...): register this robot's public key with the arena"
            )
            return None
        return certificate

    def start_window(self) -> bool:
        """Restart this robot's evaluation window on the server; False if it did not answer."""
        answer = self._request("POST", "start")
        return answer is not None and 200 <= answer[0] < 300

    def report_state(self, state: str) -> bool:
        """Tell the arena this robot's life state (shown on the dashboard); False on failure."""
        answer = self._request("POST", f"/api/robots/{self.marker_id}/state", {"state": state})
        return answer is not None and 200 <= answer[0] < 300

    def fetch_arena(self) -> ArenaView | None:
        """The mating area's centre and the floor (GET /api/arena) and the other robots'
        positions (GET /api/robots); None when the arena did not say (the reason in
        last_error). Others without a fix in the last OTHERS_MAX_AGE_S are left out."""
        answer = self._request("GET", "/api/arena")
        if answer is None or not 200 <= answer[0] < 300:
            return None
        body = answer[1] if isinstance(answer[1], dict) else {}
        centre = finite_fields(body.get("mating_area"), ("x", "y"))
        if centre is None:
            self.last_error = f"GET {self._url('/api/arena')}: no mating_area x, y: {answer[1]!r}"
            return None
        size = finite_fields(body, ("size_x", "size_y"))
        floor = None if size is None else (size[0], size[1])
        others: list[tuple[float, float]] = []
        listed = self._request("GET", "/api/robots")
        if listed is not None and 200 <= listed[0] < 300 and isinstance(listed[1], Mapping):
            for robot in listed[1].get("robots") or []:
                if not isinstance(robot, Mapping) or robot.get("marker") == self.marker_id:
                    continue
                seen = finite_fields(robot.get("position"), ("x", "y", "age"))
                if seen is not None and seen[2] <= OTHERS_MAX_AGE_S:
                    others.append((seen[0], seen[1]))
        return ArenaView((centre[0], centre[1]), floor, tuple(others))

    def fetch_measurement(self) -> WindowMeasurement | None:
        """The window's displacement, path length and duration (and its progress towards the
        LEDs with `towards_light`), or None when there is none."""
        action = f"fitness?{TOWARDS_LIGHT_QUERY}" if self.towards_light else "fitness"
        answer = self._request("GET", action)
        if answer is None or not 200 <= answer[0] < 300:
            return None
        measurement = measurement_from_json(answer[1])
        if measurement is None:
            self.last_error = f"GET {self._url(action)}: not a valid fitness: {answer[1]!r}"
        return measurement
