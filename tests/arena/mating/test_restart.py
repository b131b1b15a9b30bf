"""kill -9 of a real `python -m arena serve` between the two halves: the child is still made."""

from __future__ import annotations

import signal
from pathlib import Path

from arena.mating.service import MatingService
from arena.mating.store import MatingStore, OfferRow
from firmware.mating.offers import OfferClient
from tests.arena.mating_helpers import KEYS, PAIR, genome_json, offer
from tests.arena.server.test_serve import Served
from tests.waiting import SAFETY_TIMEOUT_S


def test_kill_9_between_the_halves_loses_nothing(tmp_path: Path) -> None:
    config = tmp_path / "arena.toml"
    robots = "".join(
        f'[[robots]]\nmarker = {m}\npublic_key = "{k.public_hex}"\n' for m, k in KEYS.items()
    )
    config.write_text(f'[auth]\nadmin_key = "admin"\n{robots}')
    config.chmod(0o600)
    data = tmp_path / "data"
    first = Served(0, data, "--config", str(config), "--legacy-port", "0")
    port = first.port  # the restart comes back on the same port, as the robots expect
    url = f"http://127.0.0.1:{port}"
    clients = {m: OfferClient(url, k, timeout_s=5.0) for m, k in KEYS.items()}
    for marker in (3, 5):  # both are fertile (the operator's key here: the robots sign theirs)
        first.call("POST", f"/api/robots/{marker}/state", {"state": "fertile"}, "admin")
    try:
        half = offer(3, 5, genome_json("spider9"))
        result = clients[3].upload(half, deadline_s=SAFETY_TIMEOUT_S)
        assert result.acknowledged and result.answer["status"] == "waiting"
    finally:
        first.stop(signal.SIGKILL)
    second = Served(port, data, "--config", str(config), "--legacy-port", "0")
    try:
        assert second.call("GET", "/api/reproduction")["waiting_halves"] == 1
        result = clients[5].upload(offer(5, 3, genome_json("gecko7")), deadline_s=SAFETY_TIMEOUT_S)
        assert result.acknowledged, result
        assert result.answer["status"] in ("born", "no_child")
        listing = second.call("GET", "/api/offspring")
        assert listing["reproduction"]["waiting_halves"] == 0
        if result.answer["status"] == "born":
            child = second.call("GET", f"/api/offspring/{result.answer['offspring']}")
            assert child["pair"] == PAIR and child["parents"] == [3, 5]
    finally:
        second.stop(signal.SIGTERM)


def test_both_halves_stored_but_no_child_yet_is_completed_on_restart(tmp_path: Path) -> None:
    store = MatingStore(tmp_path)
    for robot, partner, zoo in ((3, 5, "spider9"), (5, 3, "gecko7")):
        store.add_offer(
            OfferRow(PAIR, robot, partner, f"r{robot}", None, genome_json(zoo), None, 1.0)
        )
    store.close()  # the crash: both halves are in, the child was never made
    service = MatingService(tmp_path)
    try:
        result = service.store.mating(PAIR)
        assert result is not None and result.parent_a == 3 and result.parent_b == 5
        assert service.store.complete_pairs() == []
    finally:
        service.close()
