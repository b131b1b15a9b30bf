"""Two robots' mating agents over loopback UDP and a real arena server: one child."""

from __future__ import annotations

import logging
import queue
import socket
import threading
import time
from pathlib import Path

import numpy as np

from arena.runner import ArenaServer
from firmware.config import MatingConfig, RobotConfig, TrackingConfig, config_for_body
from firmware.credentials import RobotKey
from firmware.mating.agent import MatingAgent, MatingEvent, Snapshot
from firmware.mating.credentials import fetched_credentials
from firmware.mating.handshake import HandshakeTiming
from firmware.mating.offers import OfferClient, UploadResult
from firmware.mating.transport import UdpTransport
from firmware.tracking import TrackingClient
from genome.formats import read_genome, write_genome
from tests.arena.mating_helpers import KEYS, genome_json, mating_config, offer
from tests.arena.server_fixtures import ROBOT3_KEY, fertile
from tests.waiting import SAFETY_TIMEOUT_S

SAFE_TIMING = HandshakeTiming(round_timeout_s=SAFETY_TIMEOUT_S)


def free_udp_ports(n: int) -> list[int]:
    sockets = [socket.socket(socket.AF_INET, socket.SOCK_DGRAM) for _ in range(n)]
    for s in sockets:
        s.bind(("127.0.0.1", 0))
    ports = [s.getsockname()[1] for s in sockets]
    for s in sockets:
        s.close()
    return ports


def robot_config(tmp: Path, zoo: str, marker: int, port: int, peer: int, url: str) -> RobotConfig:
    genome_path = tmp / f"{zoo}.json"
    write_genome(read_genome(zoo), genome_path)
    config = config_for_body(read_genome(zoo).body, zoo, marker)
    mating = MatingConfig(port=port, peers=(f"127.0.0.1:{peer}",), genome=genome_path)
    return config.replace(mating=mating, tracking=TrackingConfig(url=url))


def wait_for(agent: MatingAgent, kind: str, timeout_s: float) -> list[MatingEvent]:
    events: list[MatingEvent] = []
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        try:
            events.append(agent.events.get(timeout=0.05))
        except queue.Empty:
            continue
        if events[-1].kind == kind:
            return events
    raise AssertionError(f"no {kind!r} event within {timeout_s} s: {events}")


def test_two_agents_agree_upload_and_the_server_makes_the_child(tmp_path: Path) -> None:
    server = ArenaServer(mating_config(tmp_path / "arena"))
    authority = server.service.authority.key.public  # what robots pin
    fertile(server.service)
    server.serve_in_thread()
    url = f"http://127.0.0.1:{server.port}"
    ports = free_udp_ports(2)
    logger = logging.getLogger("test")
    agents = []
    try:
        for (zoo, marker), port, peer in zip(
            (("spider9", 3), ("gecko7", 5)), ports, reversed(ports), strict=True
        ):
            config = robot_config(tmp_path, zoo, marker, port, peer, url)
            key = KEYS[marker]  # registered with the arena; certificates come from it
            transport = UdpTransport(
                key,
                authority,
                ("127.0.0.1", port),
                [("127.0.0.1", peer)],
                drop_probability=0.3,
                rng=np.random.default_rng(marker),
            )
            genome = read_genome(zoo)
            pinned = server.service.authority.public_hex
            credentials = fetched_credentials(TrackingClient(url, marker, key), key, pinned)
            agents.append(
                MatingAgent(
                    config, genome, logger, credentials, transport, timing=SAFE_TIMING, seed=marker
                )
            )
        for agent in agents:
            assert agent.begin_round(Snapshot(fitness=1.0))
            assert not agent.begin_round(Snapshot())  # one round at a time
        results = [wait_for(agent, "uploaded", SAFETY_TIMEOUT_S) for agent in agents]
        agreements = [events[0].agreement for events in results]
        assert agreements[0] is not None and agreements[1] is not None
        assert agreements[0].pair == agreements[1].pair
        assert {agreements[0].partner, agreements[1].partner} == {3, 5}
        answers = [events[-1].upload.answer for events in results if events[-1].upload]
        assert sorted(a["status"] for a in answers)[0] in ("born", "no_child")
        assert {a["duplicate"] for a in answers} == {False}
    finally:
        for agent in agents:
            agent.close()
        server.close()


def _upload_in_background(client: OfferClient) -> tuple[threading.Thread, list[UploadResult]]:
    """Robot 3's half uploaded on a thread (started); its result lands in the list."""
    results: list[UploadResult] = []
    upload = threading.Thread(
        target=lambda: results.append(
            client.upload(offer(3, 5, genome_json("spider9")), deadline_s=SAFETY_TIMEOUT_S)
        )
    )
    upload.start()
    return upload, results


def test_the_upload_retries_until_the_server_is_up(tmp_path: Path) -> None:
    # The server is bound (its port known, no race for it) but not serving yet, so the first
    # attempts time out; it starts serving only once a second attempt is being signed.
    server = ArenaServer(mating_config(tmp_path / "arena"))
    fertile(server.service)
    signed = threading.Semaphore(0)

    def wall_clock() -> float:
        signed.release()
        return time.time()

    client = OfferClient(
        f"http://127.0.0.1:{server.port}", ROBOT3_KEY, timeout_s=1.0, wall_clock=wall_clock
    )
    upload, results = _upload_in_background(client)
    try:
        for _ in range(2):  # the first attempt was signed, sent and failed
            assert signed.acquire(timeout=SAFETY_TIMEOUT_S)
        server.serve_in_thread()
        upload.join(SAFETY_TIMEOUT_S)
        assert results and results[0].acknowledged and results[0].attempts >= 2
        assert results[0].answer["status"] == "waiting"
    finally:
        server.close()
        upload.join(10.0)


def test_a_refused_offer_is_not_retried(tmp_path: Path) -> None:
    server = ArenaServer(mating_config(tmp_path / "arena"))
    fertile(server.service)
    server.serve_in_thread()
    try:
        client = OfferClient(f"http://127.0.0.1:{server.port}", RobotKey.generate())
        result = client.upload(offer(3, 5, genome_json("spider9")), deadline_s=10.0)
        assert not result.acknowledged and result.status == 403 and result.attempts == 1
    finally:
        server.close()


def test_an_upload_before_the_fertility_report_is_retried(tmp_path: Path) -> None:
    # The firmware reports "fertile" through its tracking worker and uploads through the
    # mating agent: the offer can come first. The arena answers 425 and the robot retries.
    server = ArenaServer(mating_config(tmp_path / "arena"))
    mating = server.mating
    assert mating is not None and mating.eligibility is not None
    judge = mating.eligibility
    refused = threading.Event()

    def eligibility(marker: int) -> tuple[int, str] | None:
        verdict = judge(marker)
        if verdict is not None:
            refused.set()
        return verdict

    mating.eligibility = eligibility
    server.serve_in_thread()
    client = OfferClient(f"http://127.0.0.1:{server.port}", ROBOT3_KEY, timeout_s=5.0)
    upload, results = _upload_in_background(client)
    try:
        assert refused.wait(SAFETY_TIMEOUT_S)  # the first attempt was refused with 425
        fertile(server.service, 3)
        upload.join(SAFETY_TIMEOUT_S)
        assert results and results[0].acknowledged and results[0].attempts >= 2
        assert results[0].answer["status"] == "waiting"
    finally:
        server.close()
        upload.join(10.0)
