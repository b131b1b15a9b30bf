"""kill -9 of a real `python -m arena serve` between the two halves: the child is still made."""

from __future__ import annotations

import json
import signal
import socket
import subprocess
import sys
import time
import urllib.error
import urllib.request
from pathlib import Path
from typing import Any

from arena.mating.service import MatingService
from arena.mating.store import MatingStore, OfferRow
from firmware.mating.offers import OfferClient
from tests.arena.mating_helpers import ARENA_KEY, PAIR, genome_json, offer

SERVE = (sys.executable, "-m", "arena", "serve", "--host", "127.0.0.1", "--legacy-port", "0")


def free_port() -> int:
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        port: int = sock.getsockname()[1]
        return port


def serve(config: Path, port: int, data: Path) -> subprocess.Popen[str]:
    log = (data.parent / "serve.log").open("a", encoding="utf-8")
    process = subprocess.Popen(
        [*SERVE, "--config", str(config), "--port", str(port), "--data", str(data)],
        stdout=log,
        stderr=subprocess.STDOUT,
        text=True,
    )
    log.close()
    deadline = time.monotonic() + 30
    while time.monotonic() < deadline:
        try:
            get(port, "/api/reproduction")
            return process
        except (urllib.error.URLError, ConnectionError):
            assert process.poll() is None, (data.parent / "serve.log").read_text()
            time.sleep(0.1)
    process.kill()
    raise AssertionError("the arena server did not come up")


def get(port: int, path: str) -> Any:
    with urllib.request.urlopen(f"http://127.0.0.1:{port}{path}", timeout=5) as response:
        return json.load(response)


def test_kill_9_between_the_halves_loses_nothing(tmp_path: Path) -> None:
    config = tmp_path / "arena.toml"
    config.write_text(f'[auth]\nadmin_key = "admin"\narena_key = "{ARENA_KEY}"\n')
    data = tmp_path / "data"
    port = free_port()
    client = OfferClient(f"http://127.0.0.1:{port}", ARENA_KEY, timeout_s=5.0)
    first = serve(config, port, data)
    try:
        result = client.upload(offer(3, 5, genome_json("spider9")), deadline_s=10.0)
        assert result.acknowledged and result.answer["status"] == "waiting"
    finally:
        first.send_signal(signal.SIGKILL)
        first.wait(10)
    second = serve(config, port, data)
    try:
        assert get(port, "/api/reproduction")["waiting_halves"] == 1
        result = client.upload(offer(5, 3, genome_json("gecko7")), deadline_s=10.0)
        assert result.acknowledged, result
        assert result.answer["status"] in ("born", "no_child")
        listing = get(port, "/api/offspring")
        assert listing["reproduction"]["waiting_halves"] == 0
        if result.answer["status"] == "born":
            child = get(port, f"/api/offspring/{result.answer['offspring']}")
            assert child["pair"] == PAIR and child["parents"] == [3, 5]
    finally:
        second.send_signal(signal.SIGTERM)
        second.wait(10)


def test_both_halves_stored_but_no_child_yet_is_completed_on_restart(tmp_path: Path) -> None:
    store = MatingStore(tmp_path)
    for robot, partner, zoo in ((3, 5, "spider9"), (5, 3, "gecko7")):
        store.add_offer(
            OfferRow(PAIR, robot, partner, f"r{robot}", None, genome_json(zoo), None, 1.0)
        )
    store.close()  # the crash: both halves are in, the child was never made
    service = MatingService(tmp_path, ARENA_KEY)
    try:
        result = service.store.mating(PAIR)
        assert result is not None and result.parent_a == 3 and result.parent_b == 5
        assert service.store.complete_pairs() == []
    finally:
        service.close()
