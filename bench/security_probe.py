"""Security probe of the arena server and a fertile robot, on loopback, bounded in count and time.

What an attacker on the lab Wi-Fi can send, against the real parts (waitress + Flask arena
server, `firmware run --mock`):

1. HTTP fuzz: malformed requests across every route of the app's URL map (bad markers, bad
   and huge JSON, forged and malformed signatures, wrong keys, wrong methods, bad queries).
   Counted by status; the figure that matters is the count of 5xx (must be 0).
2. UDP flood on a fertile robot's mating port (bench/mating_flood_bench.py): unsigned junk
   and well-shaped envelopes that do not verify; the control loop's ticks, overruns,
   skipped ticks and stalls, next to the same run without a flood.
3. 200 half-open HTTP connections: the latency of a robot's signed request meanwhile.
4. A 100 MB body: time to the refusal, and what the client could push before it came.
5. The forged-offer attempt: a robot's captured offer replayed, altered, and re-signed by
   another robot; each refused.

Run: .venv/bin/python bench/security_probe.py [--fuzz 600] [--flood-seconds 20]
"""

from __future__ import annotations

import argparse
import contextlib
import http.client
import json
import random
import socket
import statistics
import tempfile
import time
import urllib.parse
from collections import Counter
from pathlib import Path
from typing import Any

from mating_flood_bench import run as flood_run  # bench/ is sys.path[0] when run

from arena.app import MAX_BODY_BYTES
from arena.runner import ArenaServer
from arena.server.config import KnownRobot, ServerConfig
from firmware.credentials import RobotKey, sign_request
from firmware.mating.offers import OFFERS_PATH, Offer
from genome.formats import read_genome
from genome.formats.canonical_json import write_json

ADMIN = "probe-admin"
TRACKER = "probe-tracker"
ROBOTS = {3: RobotKey.generate(), 5: RobotKey.generate()}
MARKERS = ["3", "5", "42", "-1", "٣", "99999999999999999999999", "3\n", "%00", "x" * 300]
BODIES: list[bytes] = [
    b"",
    b"{",
    b"[]",
    b"null",
    b'"text"',
    b"\xff\xfe",
    b'{"state": 7}',
    b'{"fixes": "many"}',
    b'{"fixes": [{"marker": 1e400, "x": "a"}]}',
    b'{"name": ' + b'"' + b"x" * 5000 + b'"}',
    b'{"public_key": "zz"}',
    b'{"key": "k"}',
    b'{"v": 2, "t": 1, "nonce": "0", "body": {}, "sig": "0"}',
    b'{"fitness": ' + b"9" * 5000 + b"}",
    b"[" * 5000 + b"]" * 5000,
    json.dumps({"kind": "offer", "pair": "3-5-0123456789abcdef\n", "robot": 3}).encode(),
]
QUERIES = ["", "?limit=0", "?limit=1e309", "?target_deg=nan", "?marker=²", "?limit=" + "9" * 400]


def _server(folder: Path) -> ArenaServer:
    config = ServerConfig(
        host="127.0.0.1",
        port=0,
        data_dir=folder,
        admin_key=ADMIN,
        tracker_key=TRACKER,
        robots=tuple(KnownRobot(m, f"r{m}", k.public_hex) for m, k in ROBOTS.items()),
    )
    server = ArenaServer(config)
    for marker in ROBOTS:
        server.service.tracker.set_state(marker, "fertile")
    server.serve_in_thread()
    return server


def _send(
    port: int, method: str, path: str, body: bytes, headers: dict[str, str]
) -> tuple[int, bytes]:
    connection = http.client.HTTPConnection("127.0.0.1", port, timeout=30)
    try:
        connection.request(method, path, body if body or method != "GET" else None, headers)
        response = connection.getresponse()
        return response.status, response.read()
    finally:
        connection.close()


def _routes(server: ArenaServer) -> list[tuple[str, str]]:
    """(method, rule) of every route the app serves."""
    found = []
    for rule in server.app.url_map.iter_rules():
        for method in sorted((rule.methods or set()) - {"HEAD", "OPTIONS"}):
            found.append((method, rule.rule))
    return found


def _headers(rng: random.Random, method: str, path: str, body: bytes) -> dict[str, str]:
    """A random credential: none, a wrong or right operator key, a forged or malformed
    signature, another robot's signature, or the right robot's signature of another request."""
    choice = rng.randrange(8)
    base = {"Content-Type": "application/json"}
    marker = rng.choice(list(ROBOTS))
    if choice == 1:
        return base | {"X-Arena-Key": rng.choice(["wrong", TRACKER, ADMIN, "x" * 5000])}
    if choice == 2:
        return base | sign_request(RobotKey.generate(), marker, method, path, body, time.time())
    if choice == 3:
        signed = sign_request(ROBOTS[marker], marker, method, path, body, time.time())
        field = rng.choice(list(signed))
        return base | signed | {field: rng.choice(["", "zz", "9" * 200, "\u00b2"])}
    if choice == 4:
        return base | sign_request(ROBOTS[marker], marker, method, path + "x", body, time.time())
    if choice == 5:
        return base | sign_request(ROBOTS[marker], marker, method, path, body, time.time() - 1e4)
    if choice == 6:
        return base | {"Content-Type": rng.choice(["text/plain", "application/json; x", ""])}
    return base


def fuzz(port: int, server: ArenaServer, count: int, seed: int) -> dict[str, Any]:
    """`count` malformed requests over every route; statuses counted."""
    rng = random.Random(seed)
    routes = _routes(server)
    statuses: Counter[int] = Counter()
    five: list[str] = []
    started = time.monotonic()
    for i in range(count):
        method, rule = routes[i % len(routes)]
        if rng.random() < 0.15:
            method = rng.choice(["GET", "POST", "PUT", "DELETE", "PATCH"])
        path = rule
        for part in ("<marker_text>", "<child_text>", "<int:child_id>", "<path:filename>"):
            path = path.replace(part, rng.choice(MARKERS))
        path = urllib.parse.quote(path + rng.choice(QUERIES), safe="/?=&%")
        body = rng.choice(BODIES) if method != "GET" else b""
        try:
            status, _ = _send(port, method, path, body, _headers(rng, method, path, body))
        except (http.client.HTTPException, OSError) as error:
            status = 0
            five.append(f"{method} {path}: {error}")
        statuses[status] += 1
        if status >= 500:
            five.append(f"{method} {path} -> {status}")
    return {
        "requests": count,
        "routes": len(routes),
        "statuses": dict(sorted(statuses.items())),
        "5xx": sum(n for s, n in statuses.items() if s >= 500),
        "failed_or_5xx_examples": five[:5],
        "seconds": round(time.monotonic() - started, 1),
    }


def _signed_get_latency(port: int, marker: int) -> float:
    path = f"/api/robots/{marker}/state"
    body = b'{"state": "learning"}'
    headers = {"Content-Type": "application/json"}
    headers |= sign_request(ROBOTS[marker], marker, "POST", path, body, time.time())
    started = time.monotonic()
    status, _ = _send(port, "POST", path, body, headers)
    assert status == 200, status
    return time.monotonic() - started


def half_open(port: int, connections: int) -> dict[str, Any]:
    """A robot's signed request latency while `connections` half-sent requests are held."""
    with contextlib.ExitStack() as stack:
        for _ in range(connections):
            sock = stack.enter_context(socket.create_connection(("127.0.0.1", port), 10))
            sock.sendall(b"POST /api/tracking/3/start HTTP/1.1\r\nHost: arena\r\n")
        latencies = [_signed_get_latency(port, 3) for _ in range(20)]
    return {
        "half_open": connections,
        "robot_request_p50_ms": round(1000 * statistics.median(latencies), 1),
        "robot_request_max_ms": round(1000 * max(latencies), 1),
    }


def big_body(port: int, size: int = 100 * 1024 * 1024) -> dict[str, Any]:
    """Send headers announcing `size` bytes, then body bytes until the server answers."""
    chunk = b"0" * 65536
    sent = 0
    with socket.create_connection(("127.0.0.1", port), 30) as sock:
        started = time.monotonic()
        sock.sendall(
            b"POST /api/tracking/fixes HTTP/1.1\r\nHost: arena\r\nContent-Type: application/json"
            + f"\r\nX-Arena-Key: {TRACKER}\r\nContent-Length: {size}\r\n\r\n".encode()
        )
        sock.setblocking(False)
        answer = b""
        while not answer and sent < size and time.monotonic() - started < 60:
            with contextlib.suppress(BlockingIOError):
                answer = sock.recv(4096)
            if answer:
                break
            try:
                sent += sock.send(chunk)
            except BlockingIOError:
                time.sleep(0.001)
            except OSError:
                break
        while not answer and time.monotonic() - started < 60:
            try:
                answer = sock.recv(4096)
            except BlockingIOError:
                time.sleep(0.001)
            except OSError:
                break
        elapsed = time.monotonic() - started
    return {
        "announced_mb": size // (1024 * 1024),
        "limit_mb": MAX_BODY_BYTES // (1024 * 1024),
        "answer": answer.split(b"\r\n", 1)[0].decode("latin-1"),
        "ms_to_refusal": round(1000 * elapsed, 1),
        # what the client pushed into the sockets' buffers before the 413 reached it (waitress
        # refuses from Content-Length and does not read the body)
        "client_bytes_sent_before_the_answer_kb": sent // 1024,
    }


def forged_offers(port: int) -> dict[str, Any]:
    """A captured signed offer: replayed, altered, claimed by another robot. Statuses."""
    genome = write_json(read_genome("spider9"))
    offer = Offer("3-5-00000000000000aa", 3, 5, "r3", genome, 1.0).to_json()
    body = json.dumps(offer).encode()
    captured = {"Content-Type": "application/json"}
    captured |= sign_request(ROBOTS[3], 3, "POST", OFFERS_PATH, body, time.time())
    first, _ = _send(port, "POST", OFFERS_PATH, body, captured)
    replayed, _ = _send(port, "POST", OFFERS_PATH, body, captured)
    altered = body.replace(b'"partner": 5', b'"partner": 4')
    changed, _ = _send(port, "POST", OFFERS_PATH, altered, captured)
    as_five = {"Content-Type": "application/json"}
    as_five |= sign_request(ROBOTS[5], 5, "POST", OFFERS_PATH, body, time.time())
    claimed, _ = _send(port, "POST", OFFERS_PATH, body, as_five)  # robot 5 sends 3's half
    stranger = {"Content-Type": "application/json"}
    stranger |= sign_request(RobotKey.generate(), 3, "POST", OFFERS_PATH, body, time.time())
    foreign, _ = _send(port, "POST", OFFERS_PATH, body, stranger)
    unsigned, _ = _send(port, "POST", OFFERS_PATH, body, {"Content-Type": "application/json"})
    return {
        "genuine": first,
        "replayed_capture": replayed,
        "altered_capture": changed,
        "another_robot_signs_it": claimed,
        "unknown_key_as_robot_3": foreign,
        "unsigned": unsigned,
    }


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--fuzz", type=int, default=600, help="malformed requests (>= 500)")
    parser.add_argument("--flood-seconds", type=float, default=20.0)
    parser.add_argument("--seed", type=int, default=1)
    args = parser.parse_args()
    probes: dict[str, Any] = {
        "http_fuzz": lambda s: fuzz(s.port, s, args.fuzz, args.seed),
        "half_open": lambda s: half_open(s.port, 200),
        "big_body": lambda s: big_body(s.port),
        "forged_offer": lambda s: forged_offers(s.port),
    }
    for name, probe in probes.items():  # each on a fresh server: the fuzz revokes keys
        with tempfile.TemporaryDirectory() as folder:
            server = _server(Path(folder))
            try:
                print(json.dumps({name: probe(server)}))
            finally:
                server.service.close()  # not server.close(): waitress's thread ends with us
    for flooded, kind in ((False, "junk"), (True, "junk"), (True, "shaped")):
        print(json.dumps({"udp_flood": flood_run(args.flood_seconds, flooded, kind)}))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
