"""The twin's mating agents judge a message's age in simulation time, not real time."""

from __future__ import annotations

import logging
import math
import time
from pathlib import Path

from arena.runner import ArenaServer
from firmware.mating.agent import Snapshot
from firmware.mating.credentials import fetched_credentials
from firmware.tracking import TrackingClient
from genome.formats import read_genome
from sim.life.mating import SimTimeMatingAgent
from tests.arena.mating_helpers import KEYS, mating_config
from tests.arena.server_fixtures import fertile
from tests.firmware.mating.test_agents import free_udp_ports, robot_config
from tests.waiting import SAFETY_TIMEOUT_S


def test_a_hello_older_than_the_replay_window_in_simulation_time_is_rejected(
    tmp_path: Path,
) -> None:
    # Robot 3 says hello at simulation times 0 and 2 s; robot 5 starts its first round at
    # 31 s and reads both from its socket within a second of real time. The replay window is
    # 30 s: the first hello is too old in simulation time and must be rejected, the second
    # accepted, however little real time went by (with the real clock both were accepted).
    server = ArenaServer(mating_config(tmp_path / "arena"))
    fertile(server.service)
    server.serve_in_thread()
    url = f"http://127.0.0.1:{server.port}"
    ports = free_udp_ports(2)
    epoch = math.floor(time.time())
    agents: dict[int, SimTimeMatingAgent] = {}
    try:
        for (zoo, marker), port, peer in zip(
            (("spider9", 3), ("gecko7", 5)), ports, reversed(ports), strict=True
        ):
            config = robot_config(tmp_path, zoo, marker, port, peer, url)
            key = KEYS[marker]
            credentials = fetched_credentials(
                TrackingClient(url, marker, key), key, server.service.authority.public_hex
            )
            agents[marker] = SimTimeMatingAgent(
                config, read_genome(zoo), logging.getLogger("test"), credentials, marker, epoch
            )
        sender, reader = agents[3], agents[5]
        assert sender.begin_round(Snapshot(fitness=1.0))
        for now in (0.0, 2.0):
            sender.step(now)
        assert sender.transport.sent == 2
        reader.now = 31.0
        assert reader.begin_round(Snapshot(fitness=1.0))
        deadline = time.monotonic() + SAFETY_TIMEOUT_S  # loopback delivery, however busy
        while reader.transport.received + reader.transport.rejected["ReplayError"] < 2:
            assert time.monotonic() < deadline, dict(reader.transport.rejected)
            reader.step(31.0)
        assert reader.transport.rejected["ReplayError"] == 1
        assert reader.transport.received == 1
    finally:
        for agent in agents.values():
            agent.close()
        server.close()
