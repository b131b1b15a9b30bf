"""Mating figures: handshake completion time with 30 % loss, offers per second the server takes.

Run: .venv/bin/python bench/mating_bench.py [--rounds 200] [--parallel 10] [--pairs 400]
Targets (issue 7): handshake p99 <= 5 s with 30 % of the datagrams lost (two robots on
loopback UDP, real timing: hellos every 0.5 s); the mating server takes >= 200 offers/s
(a real waitress server on loopback, pairs of offers each signed by its robot's own key,
every second one makes a child).
"""

from __future__ import annotations

import argparse
import hashlib
import http.client
import json
import multiprocessing
import socket
import tempfile
import threading
import time
from pathlib import Path

import numpy as np
from cryptography.hazmat.primitives.asymmetric.ed25519 import Ed25519PrivateKey

from arena.runner import ArenaServer
from arena.server.config import KnownRobot, ServerConfig
from firmware.credentials import RobotKey, issue_certificate, sign_request
from firmware.mating.agent import run_round
from firmware.mating.handshake import Handshake, HandshakeTiming, Outcome
from firmware.mating.offers import OFFERS_PATH, Offer
from firmware.mating.selection import PeerInfo
from firmware.mating.transport import UdpTransport
from genome.formats import read_genome
from genome.formats.canonical_json import write_json

ARENA = RobotKey.generate()  # the bench's arena signing key


def robot_key(marker: int) -> RobotKey:
    """Robot `marker`'s key, the same in every process of the bench."""
    seed = hashlib.sha256(f"mating-bench-robot-{marker}".encode()).digest()
    return RobotKey(Ed25519PrivateKey.from_private_bytes(seed))


def _udp_ports(n: int) -> list[int]:
    sockets = [socket.socket(socket.AF_INET, socket.SOCK_DGRAM) for _ in range(n)]
    for s in sockets:
        s.bind(("127.0.0.1", 0))
    ports = [s.getsockname()[1] for s in sockets]
    for s in sockets:
        s.close()
    return ports


def handshake_round(seed: int, loss: float) -> float:
    """Seconds until both robots of one pair hold the agreement (inf if they do not)."""
    ports = _udp_ports(2)
    started = time.monotonic()
    agreed: dict[int, float] = {}

    def robot(i: int) -> None:
        key = RobotKey.generate()
        certificate = issue_certificate(ARENA, i + 1, key.public_hex, time.time() + 3600.0)
        transport = UdpTransport(
            key,
            ARENA.public,
            ("127.0.0.1", ports[i]),
            [("127.0.0.1", ports[1 - i])],
            drop_probability=loss,
            rng=np.random.default_rng(seed * 2 + i),
            certificate=certificate,
        )
        handshake = Handshake(
            PeerInfo(i + 1), started, np.random.default_rng(seed * 2 + i), timing=HandshakeTiming()
        )

        def told(outcome: Outcome) -> None:
            if outcome.agreement is not None:
                agreed[i] = outcome.at_s - started

        try:
            run_round(handshake, transport, on_outcome=told)
        finally:
            transport.close()

    threads = [threading.Thread(target=robot, args=(i,)) for i in range(2)]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join()
    return max(agreed.values()) if len(agreed) == 2 else float("inf")


def handshake_figures(rounds: int, parallel: int, loss: float) -> None:
    times: list[float] = []
    lock = threading.Lock()
    next_round = iter(range(rounds))

    def worker() -> None:
        while True:
            with lock:
                seed = next(next_round, None)
            if seed is None:
                return
            elapsed = handshake_round(seed, loss)
            with lock:
                times.append(elapsed)

    workers = [threading.Thread(target=worker) for _ in range(parallel)]
    for w in workers:
        w.start()
    for w in workers:
        w.join()
    values = np.array(times)
    failed = int(np.sum(~np.isfinite(values)))
    done = values[np.isfinite(values)]
    print(
        f"handshake, {loss:.0%} loss, {rounds} rounds of 2 robots: median {np.median(done):.2f} s, "
        f"p99 {np.percentile(done, 99):.2f} s, max {done.max():.2f} s, no agreement {failed} "
        f"(target p99 <= 5 s)"
    )


def _client(args: tuple[int, int, int, int, float]) -> dict[int, int]:
    """One client process: its share of the pairs, each signed by its robot's key, sent over
    one connection."""
    index, clients, pairs, port, start_at = args
    genomes = [write_json(read_genome(name)) for name in ("spider9", "gecko7", "snake7", "babyA")]
    bodies = []
    for k in range(index, pairs, clients):
        pair = f"{2 * k}-{2 * k + 1}-{k:016x}"
        for robot, partner in ((2 * k, 2 * k + 1), (2 * k + 1, 2 * k)):
            item = Offer(pair, robot, partner, f"r{robot}", genomes[(robot + k) % 4], 1.0)
            body = json.dumps(item.to_json()).encode()
            signature = sign_request(robot_key(robot), robot, "POST", OFFERS_PATH, body, start_at)
            bodies.append((body, {"Content-Type": "application/json"} | signature))
    statuses: dict[int, int] = {}
    time.sleep(max(0.0, start_at - time.time()))
    connection = http.client.HTTPConnection("127.0.0.1", port, timeout=30)
    for body, headers in bodies:
        connection.request("POST", OFFERS_PATH, body, headers)
        response = connection.getresponse()
        response.read()
        statuses[response.status] = statuses.get(response.status, 0) + 1
    connection.close()
    return statuses


def offer_figures(pairs: int, clients: int) -> None:
    """Offers per second of a waitress server in this process, clients in other processes."""
    with tempfile.TemporaryDirectory() as data:
        config = ServerConfig(
            host="127.0.0.1",
            port=0,
            legacy_port=None,
            data_dir=Path(data),
            admin_key="admin",
            robots=tuple(KnownRobot(m, None, robot_key(m).public_hex) for m in range(2 * pairs)),
            threads=4,
        )
        server = ArenaServer(config)
        for marker in range(2 * pairs):  # offers come only from robots that are fertile
            server.service.tracker.set_state(marker, "fertile")
        server.serve_in_thread()
        start_at = time.time() + 3.0  # every client has signed its offers by then
        jobs = [(i, clients, pairs, server.port, start_at) for i in range(clients)]
        with multiprocessing.get_context("spawn").Pool(clients) as pool:
            pending = pool.map_async(_client, jobs)
            answers = pending.get(timeout=600)
        elapsed = time.time() - start_at
        statuses: dict[int, int] = {}
        for answer in answers:
            for status, count in answer.items():
                statuses[status] = statuses.get(status, 0) + count
        listing = json.loads(_get(server.port, "/api/offspring").decode("utf-8"))
        # Not server.close(): stopping waitress from another thread makes it print a
        # harmless traceback; the process ends right after.
        server.service.close()
    offers = 2 * pairs
    print(
        f"mating server: {offers} offers ({pairs} pairs, {clients} client processes) in "
        f"{elapsed:.2f} s = {offers / elapsed:.0f} offers/s; HTTP statuses "
        f"{dict(sorted(statuses.items()))}; {len(listing['offspring'])} children stored "
        f"(target >= 200 offers/s)"
    )


def _get(port: int, path: str) -> bytes:
    connection = http.client.HTTPConnection("127.0.0.1", port, timeout=30)
    connection.request("GET", path)
    data = connection.getresponse().read()
    connection.close()
    return data


def main() -> None:
    """Print the figures."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=200)
    parser.add_argument("--parallel", type=int, default=10)
    parser.add_argument("--loss", type=float, default=0.3)
    parser.add_argument("--pairs", type=int, default=400)
    parser.add_argument("--clients", type=int, default=4)
    args = parser.parse_args()
    handshake_figures(args.rounds, args.parallel, args.loss)
    offer_figures(args.pairs, args.clients)


if __name__ == "__main__":
    main()
