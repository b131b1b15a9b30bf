"""UDP flood figure: a fertile `firmware run --mock` robot's tick timing while junk floods
its mating port.

The robot is fertile from its first tick (light_threshold 0) and seeks a partner at a
peer address nobody answers, so its handshake thread reads its mating socket the whole run.
A second process sends unsigned 255-byte datagrams to that port as fast as it can (the
attack of issue 18). The run lasts `--seconds` (`--duration`), and its `stop` log event
gives the ticks, overruns, skipped ticks and wake-up lateness; `stall` events count the
ticks late by more than the watchdog timeout (each relaxes every servo). The same run
without the flood comes first, for comparison; both on this machine, side by side.

Run: .venv/bin/python bench/mating_flood_bench.py [--seconds 20]
"""

from __future__ import annotations

import argparse
import json
import multiprocessing
import socket
import subprocess
import sys
import tempfile
from pathlib import Path
from typing import Any

from firmware.config import MatingConfig, PathsConfig, config_for_body, write_config
from genome import zoo
from genome.formats import write_genome

ROOT = Path(__file__).resolve().parent.parent


def free_udp_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as sock:
        sock.bind(("127.0.0.1", 0))
        return int(sock.getsockname()[1])


def flood(port: int, stop: Any, sent: Any) -> None:
    """Unsigned 255-byte datagrams to the port until told to stop."""
    junk = b"\x00" * 255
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


def run(seconds: float, flooded: bool) -> dict[str, Any]:
    with tempfile.TemporaryDirectory() as folder:
        tmp = Path(folder)
        port, peer = free_udp_port(), free_udp_port()
        genome = zoo.load("spider9")
        config = config_for_body(genome.body, "flooded", 3, arena_key="bench-key")
        write_genome(genome, tmp / "genome.json")
        write_config(
            config.replace(
                light_threshold=0.0,  # fertile from the start: the handshake runs all along
                mating=MatingConfig(
                    port=port,
                    peers=(f"127.0.0.1:{peer}",),
                    genome=tmp / "genome.json",
                    round_timeout_s=3600.0,
                ),
                paths=PathsConfig(tmp / "cp.json", tmp / "log.jsonl", tmp / "hb"),
            ),
            tmp / "robot.toml",
        )
        stop = multiprocessing.Event()
        sent = multiprocessing.Value("q", 0)
        flooder = multiprocessing.Process(target=flood, args=(port, stop, sent))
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
        events = [json.loads(line) for line in (tmp / "log.jsonl").read_text().splitlines()]
    final = next(e for e in reversed(events) if e["event"] == "stop")
    return {
        "flood": flooded,
        "datagrams_sent": int(sent.value),
        "ticks": final["ticks"],
        "overruns": final["overruns"],
        "skipped": final["skipped"],
        "jitter_p99_ms": final["jitter_p99_ms"],
        "jitter_max_ms": final["jitter_max_ms"],
        "stalls": sum(e["event"] == "stall" for e in events),
        "fertile": any(e.get("state") == "fertile" for e in events if e["event"] == "life_state"),
    }


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=20.0)
    args = parser.parse_args()
    results = [run(args.seconds, flooded) for flooded in (False, True)]
    for result in results:
        print(json.dumps(result))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
