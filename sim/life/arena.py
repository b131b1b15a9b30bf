"""The real arena server for a life run: `python -m arena serve` on loopback, and its HTTP API.

The server runs as its own process (as on the arena PC) with a generated arena.toml: its data
folder under the run's output, an admin and a tracker key, its signing key made beforehand (so
the twin's robots can pin its public key, as robot.toml does), the 2016 TCP protocol off, and
`time_source = "fixes"`, so the arena's clock is the simulation time of the fixes the twin
pushes. `ArenaClient` is the twin's side of the API (pushing fixes, reading offspring, fetching
build packs); the robots talk to the server through the firmware's own clients.
"""

from __future__ import annotations

import io
import json
import os
import secrets
import socket
import subprocess
import sys
import time
import urllib.error
import urllib.request
import zipfile
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from types import TracebackType
from typing import Any

from arena.server.authority import ArenaAuthority
from arena.server.config import DEFAULT_CERTIFICATE_HOURS
from arena.vision.pose_filter import Fix

KEY_HEADER = "X-Arena-Key"
# Safety nets on a busy machine, not decisions: a run only fails on them when the server is
# broken (a build pack is made on request: its STLs and sheet take a minute on a loaded core).
START_TIMEOUT_S = 120.0
HTTP_TIMEOUT_S = 120.0
BUILD_PACK_TIMEOUT_S = 900.0


class ArenaError(RuntimeError):
    """The arena server did not start or answered a request with an error."""


@dataclass(frozen=True)
class ArenaKeys:
    """The run's operator keys: admin (everything), tracker (push fixes). The robots have
    their own key pairs."""

    admin: str
    tracker: str

    @classmethod
    def generate(cls) -> ArenaKeys:
        """Fresh random keys."""
        return cls(secrets.token_hex(16), secrets.token_hex(16))


def free_port() -> int:
    """A TCP port on loopback that nobody listens on now."""
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as sock:
        sock.bind(("127.0.0.1", 0))
        port: int = sock.getsockname()[1]
        return port


def free_udp_ports(count: int) -> list[int]:
    """`count` distinct UDP ports on loopback that are free now."""
    sockets = []
    try:
        for _ in range(count):
            sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
            sock.bind(("127.0.0.1", 0))
            sockets.append(sock)
        return [int(s.getsockname()[1]) for s in sockets]
    finally:
        for sock in sockets:
            sock.close()


def arena_toml(
    data_dir: Path, port: int, keys: ArenaKeys, robots: Sequence[tuple[int, str]]
) -> str:
    """The arena.toml of a life run (robots: marker and name of each robot known at the start)."""
    lines = [
        "# Written by `python -m sim life`: the arena server of the twin's life run.",
        "[server]",
        'host = "127.0.0.1"',
        f"port = {port}",
        "legacy_tcp_port = 0",
        f"data_dir = {json.dumps(str(data_dir))}",
        "threads = 4",
        "",
        "[auth]",
        f'admin_key = "{keys.admin}"',
        f'tracker_key = "{keys.tracker}"',
        "",
        "[tracking]",
        'time_source = "fixes"  # the arena clock is the simulation time of the pushed fixes',
        "",
    ]
    for marker, name in robots:
        lines += ["[[robots]]", f"marker = {marker}", f"name = {json.dumps(name)}", ""]
    return "\n".join(lines)


class ArenaProcess:
    """`python -m arena serve --config arena.toml` as a child process on loopback."""

    def __init__(self, folder: Path, keys: ArenaKeys, robots: Sequence[tuple[int, str]]) -> None:
        folder.mkdir(parents=True, exist_ok=True)
        self.keys = keys
        self.port = free_port()
        self.url = f"http://127.0.0.1:{self.port}"
        self.config_path = folder / "arena.toml"
        text = arena_toml(folder / "data", self.port, keys, robots)
        fd = os.open(self.config_path, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o600)
        with os.fdopen(fd, "w", encoding="utf-8") as handle:  # it holds the operator keys
            handle.write(text)
        authority = ArenaAuthority.in_folder(folder / "data", DEFAULT_CERTIFICATE_HOURS)
        self.public_key = authority.public_hex  # what the robots pin
        self.log_path = folder / "arena-server.log"
        self._log = self.log_path.open("wb")
        self.process = subprocess.Popen(
            [sys.executable, "-m", "arena", "serve", "--config", str(self.config_path)],
            stdout=self._log,
            stderr=subprocess.STDOUT,
            stdin=subprocess.DEVNULL,
        )
        self.client = ArenaClient(self.url, keys)
        self._wait_until_up()

    def _wait_until_up(self) -> None:
        deadline = time.monotonic() + START_TIMEOUT_S
        while time.monotonic() < deadline:
            if self.process.poll() is not None:
                self.close()
                raise ArenaError(
                    f"the arena server exited with status {self.process.returncode}: "
                    f"{self.log_path.read_text(errors='replace').strip()[-500:]}"
                )
            try:
                self.client.get("/api/robots")
                return
            except ArenaError:
                time.sleep(0.1)
        self.close()
        raise ArenaError(
            f"the arena server did not answer on {self.url} within {START_TIMEOUT_S} s"
        )

    def close(self) -> None:
        """Stop the server (SIGTERM: it flushes its store) and wait for it."""
        if self.process.poll() is None:
            self.process.terminate()
            try:
                self.process.wait(timeout=10.0)
            except subprocess.TimeoutExpired:
                self.process.kill()
                self.process.wait()
        self._log.close()

    def __enter__(self) -> ArenaProcess:
        return self

    def __exit__(
        self,
        kind: type[BaseException] | None,
        value: BaseException | None,
        traceback: TracebackType | None,
    ) -> None:
        self.close()


class ArenaClient:
    """The twin's requests to the arena's HTTP API (errors raise ArenaError naming the call)."""

    def __init__(self, url: str, keys: ArenaKeys) -> None:
        self.url = url.rstrip("/")
        self.keys = keys

    def _call(
        self,
        method: str,
        path: str,
        body: Any = None,
        key: str | None = None,
        timeout_s: float = HTTP_TIMEOUT_S,
    ) -> bytes:
        headers = {"Accept": "application/json"}
        data = None
        if body is not None:
            data = json.dumps(body).encode()
            headers["Content-Type"] = "application/json"
        if key is not None:
            headers[KEY_HEADER] = key
        request = urllib.request.Request(self.url + path, data, headers, method=method)
        try:
            with urllib.request.urlopen(request, timeout=timeout_s) as response:
                raw: bytes = response.read()
                return raw
        except urllib.error.HTTPError as error:
            detail = error.read().decode(errors="replace")[:300]
            raise ArenaError(f"{method} {path}: HTTP {error.code} {detail}") from None
        except (urllib.error.URLError, OSError) as error:
            raise ArenaError(f"{method} {path}: {error}") from None

    def get(self, path: str) -> Any:
        """GET a JSON document."""
        return json.loads(self._call("GET", path))

    def push_fixes(self, fixes: Sequence[Fix]) -> None:
        """POST a batch of fixes (tracker key), as the camera's tracker does."""
        if not fixes:
            return
        body = {
            "fixes": [
                {"marker": f.marker, "x": f.x, "y": f.y, "heading": f.heading, "t": f.t}
                for f in fixes
            ]
        }
        self._call("POST", "/api/tracking/fixes", body, self.keys.tracker)

    def offspring(self, child_id: int) -> dict[str, Any]:
        """GET /api/offspring/<id>: the child's genome, lineage and parent offers."""
        found: dict[str, Any] = self.get(f"/api/offspring/{child_id}")
        return found

    def register_robot(self, marker: int, name: str, public_key: str) -> None:
        """PUT /api/robots/<marker> (admin): make a robot known by name and public key."""
        body = {"name": name, "public_key": public_key}
        self._call("PUT", f"/api/robots/{marker}", body, self.keys.admin)

    def build_pack(self, child_id: int, folder: Path, marker: int) -> list[Path]:
        """GET /api/offspring/<id>/build.zip for this marker and unpack it into `folder`."""
        path = f"/api/offspring/{child_id}/build.zip?marker={marker}"
        raw = self._call("GET", path, timeout_s=BUILD_PACK_TIMEOUT_S)
        folder.mkdir(parents=True, exist_ok=True)
        with zipfile.ZipFile(io.BytesIO(raw)) as archive:
            names = archive.namelist()
            for name in names:
                target = (folder / name).resolve()
                if folder.resolve() not in target.parents and target != folder.resolve():
                    raise ArenaError(f"build.zip of child {child_id}: bad member name {name!r}")
            archive.extractall(folder)
        return [folder / n for n in names]
