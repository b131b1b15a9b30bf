"""UDP flood figure: a fertile `firmware run --mock` robot's tick timing while junk floods
its mating port.

The robot is fertile from its first tick (light_threshold 0), has its key pair and a
certificate from a real arena server on loopback, and seeks a partner at a peer address
nobody answers, so its handshake thread reads its mating socket the whole run. A second
process sends datagrams to that port as fast as it can: unsigned 255-byte junk (the attack
of issue 18), or with `--kind shaped` envelopes that pass the cheap shape check (a valid
certificate of another arena, a wrong signature), each of which costs a JSON parse and a
signature check unless the sender's rate limit refuses it first. The run lasts `--seconds`
(`--duration`), and its `stop` log event gives the ticks, overruns, skipped ticks and
wake-up lateness; `stall` events count the ticks late by more than the watchdog timeout
(each relaxes every servo). The same run without the flood comes first, for comparison; both
on this machine, side by side.

Run: .venv/bin/python bench/mating_flood_bench.py [--seconds 20] [--kind junk|shaped]
"""

from __future__ import annotations

import argparse
import json
import multiprocessing
import socket
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

from arena.runner import ArenaServer
from arena.server.config import KnownRobot, ServerConfig
from firmware.config import (
    MatingConfig,
    PathsConfig,
    TrackingConfig,
    config_for_body,
    write_config,
)
from firmware.credentials import RobotKey, generate_key_file, issue_certificate
from firmware.mating.envelope import encode, seal
from firmware.mating.messages import Message
from genome.formats import read_zoo, write_genome

ROOT = Path(__file__).resolve().parent.parent


def free_udp_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as sock:
        sock.bind(("127.0.0.1", 0))
        return int(sock.getsockname()[1])


def datagram(kind: str) -> bytes:
    """What the flood sends: 255 bytes of junk, or a well-shaped envelope that does not verify."""
    if kind == "junk":
        return b"\x00" * 255
    rogue = RobotKey.generate()  # another arena's key: its certificate cannot check out
    certificate = issue_certificate(rogue, 9, rogue.public_hex, time.time() + 3600.0)
    return encode(seal(rogue, certificate, Message("hello", 9, state="seeking").to_json(), 0.0))


def flood(port: int, stop: Any, sent: Any, kind: str = "junk") -> None:
    """Datagrams of the kind to the port until told to stop."""
    junk = datagram(kind)
    count = 0
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as sock:
        while not stop.is_set():
            for _ in range(1000):
                try:
                    sock.sendto(junk, ("127.0.0.1", port))
                    count += 1
                except OSError:  # the socket buffer is full (ENOBUFS): keep flooding
                    pass
    sent.value = count


def run(seconds: float, flooded: bool, kind: str = "junk") -> dict[str, Any]:
    """One `firmware run --mock` of `seconds`, flooded or not; its timing figures."""
    with tempfile.TemporaryDirectory() as folder:
        tmp = Path(folder)
        port, peer = free_udp_port(), free_udp_port()
        genome = read_zoo("spider9")
        key = generate_key_file(tmp / "robot.key")
        arena = ArenaServer(
            ServerConfig(
                host="127.0.0.1",
                port=0,
                data_dir=tmp / "arena",
                admin_key="bench-admin",
                robots=(KnownRobot(3, "flooded", key.public_hex),),
            )
        )
        arena.serve_in_thread()
        config = config_for_body(
            genome.body, "flooded", 3, arena_public_key=arena.service.authority.public_hex
        )
        write_genome(genome, tmp / "genome.json")
        write_config(
            config.replace(
                tracking=TrackingConfig(url=f"http://127.0.0.1:{arena.port}"),
                light_threshold=0.0,  # fertile from the start: the handshake runs all along
                mating=MatingConfig(
                    port=port,
                    peers=(f"127.0.0.1:{peer}",),
                    genome=tmp / "genome.json",
                    round_timeout_s=3600.0,
                ),
                paths=PathsConfig(
                    tmp / "cp.json", tmp / "log.jsonl", tmp / "hb", tmp / "robot.key"
                ),
            ),
            tmp / "robot.toml",
        )
        stop = multiprocessing.Event()
        sent = multiprocessing.Value("q", 0)
        flooder = multiprocessing.Process(target=flood, args=(port, stop, sent, kind))
        if flooded:
            flooder.start()
        try:
            command = [sys.executable, "-m", "firmware", "run", "--mock"]
            subprocess.run(
                [*command, "--config", str(tmp / "robot.toml"), "--duration", str(seconds)],
                cwd=ROOT,
                stdout=subprocess.DEVNULL,
                stderr=subprocess.DEVNULL,
                check=False,
                timeout=seconds + 120,
            )
        finally:
            stop.set()
            if flooded:
                flooder.join()
            arena.service.close()  # not arena.close(): waitress's thread ends with the process
        events = [json.loads(line) for line in (tmp / "log.jsonl").read_text().splitlines()]
    final = next(e for e in reversed(events) if e["event"] == "stop")
    return {
        "flood": kind if flooded else None,
        "datagrams_sent": int(sent.value),
        "ticks": final["ticks"],
        "overruns": final["overruns"],
        "skipped": final["skipped"],
        "jitter_p99_ms": final["jitter_p99_ms"],
        "jitter_max_ms": final["jitter_max_ms"],
        "stalls": sum(e["event"] == "stall" for e in events),
        "fertile": any(e.get("state") == "fertile" for e in events if e["event"] == "life_state"),
        "rounds_without_certificate": sum(
            "no certificate" in str(e.get("detail", "")) for e in events
        ),
    }


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=20.0)
    parser.add_argument("--kind", choices=("junk", "shaped"), default="junk")
    args = parser.parse_args()
    results = [run(args.seconds, flooded, args.kind) for flooded in (False, True)]
    for result in results:
        print(json.dumps(result))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
