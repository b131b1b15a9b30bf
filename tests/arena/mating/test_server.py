"""The mating server through the Flask test client: pairing, auth, kill switch, offspring."""

from __future__ import annotations

import io
import json
import time
import zipfile
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest
from flask import Flask
from flask.testing import FlaskClient

from arena.app import create_app, mating_of, service_of
from arena.mating.service import pair_seed
from firmware.credentials import RobotKey, sign_request
from genome.formats.canonical_json import parse_json
from genome.validation import is_valid
from tests.arena.mating_helpers import (
    PAIR,
    ROBOT5_KEY,
    Signed,
    genome_json,
    mating_config,
    offer,
    signed,
)
from tests.arena.server_fixtures import ADMIN, ROBOT3_KEY, TRACKER, fertile, keyed_config

OFFERS = "/api/mating/offers"


@pytest.fixture
def app(tmp_path: Path) -> Iterator[Flask]:
    application = create_app(mating_config(tmp_path / "data"))
    fertile(service_of(application))
    yield application
    service_of(application).close()


@pytest.fixture
def client(app: Flask) -> FlaskClient:
    return app.test_client()


def post(client: FlaskClient, body: Signed | Any) -> tuple[int, dict[str, Any]]:
    """POST a signed offer (or an unsigned body)."""
    if isinstance(body, Signed):
        data, headers = body.data, body.headers
    else:
        data, headers = json.dumps(body).encode(), {}
    response = client.post(OFFERS, data=data, content_type="application/json", headers=headers)
    assert response.status_code < 500
    return response.status_code, response.get_json()


def both_halves(client: FlaskClient, pair: str = PAIR, first: int = 3) -> dict[str, Any]:
    a, b = genome_json("spider9"), genome_json("gecko7")
    halves = {3: offer(3, 5, a, pair), 5: offer(5, 3, b, pair)}
    second = 5 if first == 3 else 3
    status, answer = post(client, signed(halves[first]))
    assert (status, answer["status"]) == (202, "waiting")
    status, answer = post(client, signed(halves[second]))
    assert status in (200, 201), answer
    return answer


def test_two_halves_in_either_order_make_the_same_reproducible_child(tmp_path: Path) -> None:
    children = []
    for first in (3, 5):
        application = create_app(mating_config(tmp_path / f"d{first}"))
        fertile(service_of(application))
        client = application.test_client()
        answer = both_halves(client, first=first)
        assert answer["status"] in ("born", "no_child")
        listing = client.get("/api/offspring").get_json()
        if answer["status"] == "born":
            child = client.get(f"/api/offspring/{answer['offspring']}").get_json()
            assert child["lineage"]["seed"] == pair_seed(PAIR)
            assert child["parents"] == [3, 5]
            assert sorted(p["robot"] for p in child["parent_offers"]) == [3, 5]
            genome = parse_json(json.dumps(child["genome"])).genome
            assert is_valid(genome.body)
            children.append(child["genome"])
            assert listing["offspring"][0]["id"] == answer["offspring"]
        service_of(application).close()
    assert len(children) == 2 and children[0] == children[1]


def test_a_child_is_born_for_most_pairs_and_duplicates_are_idempotent(client: FlaskClient) -> None:
    born = 0
    for i in range(6):
        pair = f"3-5-{i:016x}"
        answer = both_halves(client, pair)
        born += answer["status"] == "born"
        again_status, again = post(client, signed(offer(5, 3, genome_json("gecko7"), pair)))
        assert again_status == 200 and again["duplicate"]
        assert again["offspring"] == answer["offspring"]
    assert born >= 3
    listing = client.get("/api/offspring").get_json()
    assert len(listing["offspring"]) == born
    assert listing["reproduction"]["waiting_halves"] == 0


def test_a_different_genome_for_the_same_half_is_a_conflict(client: FlaskClient) -> None:
    assert post(client, signed(offer(3, 5, genome_json("spider9"))))[0] == 202
    status, answer = post(client, signed(offer(3, 5, genome_json("snake5"))))
    assert status == 409 and "different genome" in answer["error"]


def test_unsigned_tampered_forged_replayed_and_stale_offers_are_refused(
    client: FlaskClient,
) -> None:
    half = offer(3, 5, genome_json("spider9"))
    status, answer = post(client, half.to_json())
    assert status == 401 and "must be signed" in answer["error"]
    good = signed(half)
    tampered = Signed(good.data.replace(b'"partner": 5', b'"partner": 4'), good.headers)
    assert tampered.data != good.data and post(client, tampered)[0] == 403
    status, answer = post(client, signed(half, key=RobotKey.generate()))  # not robot 3's key
    assert status == 403 and "does not match" in answer["error"]
    status, answer = post(client, signed(half, key=ROBOT5_KEY, marker=5))  # 5 speaking for 3
    assert status == 403 and "whose key signed" in answer["error"]
    stale = signed(half, t=time.time() - 3600)
    status, answer = post(client, stale)
    assert status == 403 and "replay" in answer["error"]
    assert post(client, good)[0] == 202
    status, answer = post(client, good)  # the captured request, sent again
    assert status == 403 and "nonce" in answer["error"]
    assert client.get("/api/reproduction").get_json()["waiting_halves"] == 1


def test_a_robot_without_a_registered_key_makes_no_offer(tmp_path: Path) -> None:
    application = create_app(keyed_config(tmp_path / "data"))  # robot 5 has no public key
    fertile(service_of(application))
    half = offer(5, 3, genome_json("gecko7"))
    status, answer = post(application.test_client(), signed(half, key=ROBOT5_KEY))
    assert status == 403 and "no public key registered" in answer["error"]
    service_of(application).close()


def test_invalid_genomes_get_422_with_the_reason(client: FlaskClient) -> None:
    status, answer = post(client, signed(offer(3, 5, "{not json")))
    assert status == 422 and "offer 3-5-" in answer["error"]
    too_big = genome_json("gecko17")  # 17 hinges: more servos than the 16 channels
    status, answer = post(client, signed(offer(3, 5, too_big)))
    assert status == 422, answer
    assert "servo" in answer["error"] or "parts" in answer["error"]
    bad_heritage = offer(3, 5, genome_json("spider9"), heritage={"kind": "nope"})
    assert post(client, signed(bad_heritage))[0] == 422


@pytest.mark.parametrize(
    "change",
    [
        {"pair": "3-5"},
        {"pair": "3-6-0123456789abcdef"},
        {"robot": -1},
        {"robot": True},
        {"partner": 3},
        {"fitness": "fast"},
        {"kind": "hello"},
        {"genome": 7},
        {"name": "x" * 500},
    ],
)
def test_malformed_offers_are_400_never_500(client: FlaskClient, change: dict[str, Any]) -> None:
    body = {**offer(3, 5, genome_json("spider9")).to_json(), **change}
    status, answer = post(client, signed(body, marker=3))
    assert status in (400, 403), answer  # 403: a robot field that is not the signer's


@pytest.mark.parametrize("raw", ["", "[]", "null", "{", '{"v": 1}', '{"v":1,"t":"x"}'])
def test_junk_bodies_are_4xx(client: FlaskClient, raw: str) -> None:
    response = client.post(OFFERS, data=raw, content_type="application/json")
    assert 400 <= response.status_code < 500


def test_the_kill_switch_holds_offers_and_start_makes_the_children(client: FlaskClient) -> None:
    assert client.post("/api/reproduction/stop").status_code == 401
    assert client.post("/api/reproduction/stop", headers=TRACKER).status_code == 403
    assert client.post("/api/reproduction/stop", headers=ADMIN).get_json()["running"] is False
    pairs = [f"3-5-{i:016x}" for i in range(4)]
    for pair in pairs:
        assert post(client, signed(offer(3, 5, genome_json("spider9"), pair)))[0] == 202
        status, answer = post(client, signed(offer(5, 3, genome_json("gecko7"), pair)))
        assert (status, answer["status"]) == (202, "held")
    listing = client.get("/api/offspring").get_json()
    assert listing["offspring"] == [] and listing["reproduction"]["held_pairs"] == 4
    started = client.post("/api/reproduction/start", headers=ADMIN).get_json()
    assert started["running"] is True and started["held_pairs"] == 0
    listing = client.get("/api/offspring").get_json()
    assert [c["id"] for c in listing["offspring"]] == started["made"]
    assert len(started["made"]) >= 2


def test_the_kill_switch_survives_a_restart(tmp_path: Path) -> None:
    config = mating_config(tmp_path / "data")
    first = create_app(config)
    assert first.test_client().post("/api/reproduction/stop", headers=ADMIN).status_code == 200
    service_of(first).close()
    second = create_app(config)
    assert second.test_client().get("/api/reproduction").get_json()["running"] is False
    service_of(second).close()


def test_offspring_lookup_and_build_pack(client: FlaskClient) -> None:
    assert client.get("/api/offspring/999").status_code == 404
    child = None
    for i in range(6):
        answer = both_halves(client, f"3-5-{i:016x}")
        if answer["status"] == "born":
            child = answer["offspring"]
            break
    assert child is not None
    genome = client.get(f"/api/offspring/{child}/genome.json")
    assert genome.status_code == 200 and genome.mimetype == "application/json"
    stored = mating_of(client.application)
    assert stored is not None
    found = stored.child(child)
    assert found is not None and genome.get_data(as_text=True) == found[0].genome
    assert client.get("/api/offspring/999/genome.json").status_code == 404
    assert client.get(f"/api/offspring/{child}/build.zip?marker=99").status_code == 400
    response = client.get(f"/api/offspring/{child}/build.zip?marker=7")
    try:
        import production.pack  # noqa: F401
    except ImportError:
        assert response.status_code == 409 and "not available" in response.get_json()["error"]
        return
    assert response.status_code == 200, response.get_json()
    assert response.mimetype == "application/zip"
    names = zipfile.ZipFile(io.BytesIO(response.data)).namelist()
    assert any(n.endswith("robot.toml") for n in names)
    cached = client.get(f"/api/offspring/{child}/build.zip?marker=7")
    assert cached.data == response.data


@pytest.mark.parametrize("child", [2**63, 2**63 - 1, 10**30])
def test_huge_offspring_ids_are_404_not_500(client: FlaskClient, child: int) -> None:
    for suffix in ("", "/genome.json", "/build.zip"):
        assert client.get(f"/api/offspring/{child}{suffix}").status_code == 404


def test_a_marker_in_other_digits_is_400(client: FlaskClient) -> None:
    child = both_halves(client)["offspring"]
    for marker in ("²", "٣", "1" * 30):
        response = client.get(f"/api/offspring/{child}/build.zip", query_string={"marker": marker})
        assert response.status_code == 400, marker


@pytest.mark.parametrize("pair", [PAIR + "\n", "٣-5-0123456789abcdef", " " + PAIR])
def test_a_pair_id_is_matched_whole_in_ascii(client: FlaskClient, pair: str) -> None:
    status, answer = post(client, signed(offer(3, 5, genome_json("spider9"), pair)))
    assert status == 400 and "body.pair" in answer["error"]


def test_a_5000_digit_number_is_a_4xx_with_the_place(client: FlaskClient) -> None:
    genome = genome_json("spider9").replace('"orientation": 0', '"orientation": ' + "9" * 5000, 1)
    status, answer = post(client, signed(offer(3, 5, genome)))
    assert status == 422 and "too long for a number" in answer["error"]
    assert "genome:" in answer["error"]  # FILE:LINE of the genome text
    body = offer(3, 5, genome_json("spider9")).to_json()
    huge = json.dumps(body).replace('"fitness": 1.5', '"fitness": ' + "9" * 5000).encode()
    headers = sign_request(ROBOT3_KEY, 3, "POST", OFFERS, huge, time.time())  # signed as sent
    response = client.post(OFFERS, data=huge, content_type="application/json", headers=headers)
    assert response.status_code == 400


def test_offers_only_from_known_robots_that_reported_fertility(tmp_path: Path) -> None:
    application = create_app(mating_config(tmp_path / "data"))
    client = application.test_client()
    tracker = service_of(application).tracker
    try:
        unknown = offer(41, 42, genome_json("spider9"), "41-42-0123456789abcdef")
        status, answer = post(client, signed(unknown, key=RobotKey.generate()))
        assert status == 403 and "robot 41 has no public key registered" in answer["error"]
        tracker.set_state(3, "learning")
        status, answer = post(client, signed(offer(3, 5, genome_json("spider9"))))
        assert (
            status == 425
            and "has not reported fertility (its last state: learning)" in (answer["error"])
        )
        assert client.get("/api/reproduction").get_json()["waiting_halves"] == 0
        tracker.set_state(3, "fertile")
        status, answer = post(client, signed(offer(3, 5, genome_json("spider9"))))
        assert (status, answer["status"]) == (202, "waiting")
        tracker.set_state(3, "cooldown")  # a repeated half is answered as before
        status, answer = post(client, signed(offer(3, 5, genome_json("spider9"))))
        assert (status, answer["duplicate"]) == (200, True)
    finally:
        service_of(application).close()
