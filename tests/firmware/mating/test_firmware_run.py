"""Two `firmware run --mock` processes become fertile, agree, upload; the arena makes a child."""

from __future__ import annotations

import json
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

from arena.runner import ArenaServer
from arena.server.config import KnownRobot
from firmware.config import MatingConfig, PathsConfig, TrackingConfig, config_for_body, write_config
from firmware.credentials import generate_key_file
from genome.formats import read_genome, write_genome
from tests.arena.server_fixtures import keyed_config
from tests.firmware.mating.test_agents import free_udp_ports
from tests.waiting import SAFETY_TIMEOUT_S

RUN = (sys.executable, "-m", "firmware", "run", "--mock")


def events(log: Path) -> list[dict[str, Any]]:
    if not log.exists():
        return []
    return [json.loads(line) for line in log.read_text().splitlines() if line.startswith("{")]


def test_two_firmware_processes_mate_through_the_arena(tmp_path: Path) -> None:
    robots = (("spider9", 3), ("gecko7", 5))
    keys = {m: generate_key_file(tmp_path / zoo / "robot.key") for zoo, m in robots}  # keygen
    known = tuple(KnownRobot(m, zoo, keys[m].public_hex) for zoo, m in robots)
    server = ArenaServer(keyed_config(tmp_path / "arena", robots=known))
    server.serve_in_thread()
    ports = free_udp_ports(2)
    processes = []
    logs = []
    try:
        for (zoo, marker), port, peer in zip(robots, ports, reversed(ports), strict=True):
            folder = tmp_path / zoo
            genome = read_genome(zoo)
            write_genome(genome, folder / "genome.json")
            config = config_for_body(
                genome.body, zoo, marker, arena_public_key=server.service.authority.public_hex
            )
            config = config.replace(
                light_threshold=0.0,  # fertile from the start
                tracking=TrackingConfig(url=f"http://127.0.0.1:{server.port}", retries=0),
                mating=MatingConfig(
                    port=port,
                    peers=(f"127.0.0.1:{peer}",),
                    genome=folder / "genome.json",
                    round_timeout_s=SAFETY_TIMEOUT_S,
                ),
                paths=PathsConfig(
                    folder / "cp.json", folder / "log.jsonl", folder / "hb", folder / "robot.key"
                ),
            )
            write_config(config, folder / "robot.toml")
            logs.append(folder / "log.jsonl")
            processes.append(
                subprocess.Popen(
                    [*RUN, "--config", str(folder / "robot.toml")],
                    stdout=subprocess.DEVNULL,
                    stderr=subprocess.DEVNULL,
                )
            )

        def done(log: Path) -> bool:
            kinds = [(e["event"], e.get("state")) for e in events(log)]
            return ("mating_uploaded", None) in kinds and ("life_state", "cooldown") in kinds

        deadline = time.monotonic() + SAFETY_TIMEOUT_S
        while not all(done(log) for log in logs) and time.monotonic() < deadline:
            time.sleep(0.2)
        for log in logs:
            kinds = [e["event"] for e in events(log)]
            assert "mating_agreed" in kinds and "mating_uploaded" in kinds, kinds
            states = [e["state"] for e in events(log) if e["event"] == "life_state"]
            assert states[-1] == "cooldown" and "fertile" in states
        pairs = {e["pair"] for log in logs for e in events(log) if e["event"] == "mating_uploaded"}
        assert len(pairs) == 1
        assert server.mating is not None
        result = server.mating.store.mating(pairs.pop())
        assert result is not None and (result.parent_a, result.parent_b) == (3, 5)
    finally:
        for process in processes:
            process.terminate()
        for process in processes:
            process.wait(10)
        server.close()
