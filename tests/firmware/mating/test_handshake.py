"""The handshake state machine on a simulated lossy network (deterministic, many seeds)."""

from __future__ import annotations

import numpy as np
import pytest

from firmware.mating.handshake import Handshake, HandshakeTiming, Outcome
from firmware.mating.messages import Message, MessageError, message_from_json
from firmware.mating.selection import (
    MaximumTreeDistance,
    MinimumFitness,
    PeerInfo,
    selector_for,
)
from genome.formats import read_genome

STEP_S = 0.02


def simulate(
    robots: dict[int, Handshake], loss: float, seed: int, duplicate: float = 0.1
) -> dict[int, Outcome]:
    """Broadcast every message to every other robot, losing and duplicating some."""
    rng = np.random.default_rng(seed)
    t = 0.0
    active = set(robots)
    while active and t < 120.0:
        in_flight: list[tuple[int, Message]] = []
        for robot in sorted(active):
            for message in robots[robot].poll(t):
                for other in robots:
                    if other == robot or rng.random() < loss:
                        continue
                    in_flight += [(other, message)] * (2 if rng.random() < duplicate else 1)
        rng.shuffle(in_flight)
        for other, message in in_flight:
            if other in active:
                robots[other].receive(message, t)
        for robot in list(active):
            h = robots[robot]
            if h.outcome is not None and not h.lingering(t):
                active.discard(robot)
        t += STEP_S
    assert not active, "a robot was still waiting after 120 s"
    return {r: h.outcome for r, h in robots.items() if h.outcome is not None}


def herd(ids: list[int], seed: int, **timing: float) -> dict[int, Handshake]:
    settings = HandshakeTiming(**{"round_timeout_s": 8.0, **timing})
    return {
        i: Handshake(
            PeerInfo(i, f"r{i}"), 0.0, np.random.default_rng(seed * 97 + i), timing=settings
        )
        for i in ids
    }


def check_pairs(outcomes: dict[int, Outcome], expected_pairs: int) -> None:
    agreed = {r: o.agreement for r, o in outcomes.items() if o.agreement is not None}
    for robot, agreement in agreed.items():
        mate = agreed.get(agreement.partner)
        assert mate is not None, f"{robot} agreed with {agreement.partner}, who did not agree"
        assert mate.partner == robot and mate.pair == agreement.pair
        assert agreement.proposer == (robot < agreement.partner)
    assert len(agreed) == 2 * expected_pairs
    for outcome in outcomes.values():
        if outcome.agreement is None:
            assert outcome.reason.startswith("no partner within")


@pytest.mark.parametrize("seed", range(12))
@pytest.mark.parametrize("ids", [[4, 9], [1, 2, 3], [11, 3, 7, 5, 20]])
def test_robots_pair_up_mutually_with_30_percent_loss(ids: list[int], seed: int) -> None:
    outcomes = simulate(herd(ids, seed), loss=0.3, seed=seed)
    assert set(outcomes) == set(ids)
    check_pairs(outcomes, len(ids) // 2)
    agreed_at = [o.at_s for o in outcomes.values() if o.agreement is not None]
    assert max(agreed_at) < 8.0


@pytest.mark.parametrize("seed", range(4))
def test_heavy_loss_never_gives_two_partners_and_everyone_stops(seed: int) -> None:
    ids = [1, 2, 3, 4, 5, 6, 7]
    outcomes = simulate(herd(ids, seed, round_timeout_s=3.0), loss=0.7, seed=seed, duplicate=0.3)
    assert set(outcomes) == set(ids)
    agreed = {r: o.agreement for r, o in outcomes.items() if o.agreement is not None}
    for robot, agreement in agreed.items():
        mate = agreed.get(agreement.partner)
        assert mate is not None and mate.partner == robot and mate.pair == agreement.pair


def test_a_lone_robot_times_out_cleanly() -> None:
    outcomes = simulate(herd([3], 0, round_timeout_s=2.0), loss=0.0, seed=0)
    assert outcomes[3].agreement is None and 2.0 <= outcomes[3].at_s < 2.1


def test_the_pair_id_names_both_robots_proposer_first() -> None:
    outcomes = simulate(herd([8, 2], 1), loss=0.0, seed=1)
    pair = outcomes[2].agreement.pair if outcomes[2].agreement else ""
    assert pair.startswith("2-8-") and len(pair) == len("2-8-") + 16


def test_unwilling_robots_do_not_pair() -> None:
    robots = herd([1, 2], 0, round_timeout_s=3.0)
    robots[2].selector = MinimumFitness(10.0)  # robot 1 has no fitness to show
    outcomes = simulate(robots, loss=0.0, seed=0)
    assert all(o.agreement is None for o in outcomes.values())


def test_a_lower_robots_proposal_preempts_mine() -> None:
    robots = herd([1, 2, 3], 0)
    h2 = robots[2]
    h2.receive(Message("hello", 3, state="seeking"), 0.0)
    sent = h2.poll(0.0)
    assert any(m.kind == "propose" and m.to == 3 for m in sent)
    h2.receive(Message("propose", 1, 2, "1-2-00000000000000aa"), 0.01)
    sent = h2.poll(0.01)
    kinds = {(m.kind, m.to) for m in sent}
    assert ("abort", 3) in kinds and ("accept", 1) in kinds
    assert h2.phase == "reserved"
    h2.receive(Message("accept", 3, 2, sent[0].pair or ""), 0.02)  # too late: refused
    assert h2.phase == "reserved"
    h2.receive(Message("commit", 1, 2, "1-2-00000000000000aa"), 0.03)
    assert h2.outcome is not None and h2.outcome.agreement is not None
    assert h2.outcome.agreement.partner == 1


def test_a_committed_robot_refuses_other_pairs() -> None:
    robots = herd([1, 2], 0)
    h = robots[2]
    h.receive(Message("propose", 1, 2, "1-2-00000000000000aa"), 0.0)
    h.receive(Message("commit", 1, 2, "1-2-00000000000000aa"), 0.05)
    h.poll(0.05)
    h.receive(Message("propose", 0, 2, "0-2-00000000000000bb"), 0.1)
    assert [m.kind for m in h.poll(0.1) if m.to == 0] == ["abort"]
    assert h.outcome is not None and h.outcome.agreement is not None
    assert h.outcome.agreement.pair == "1-2-00000000000000aa"


def test_messages_round_trip_and_bad_ones_are_named() -> None:
    hello = Message("hello", 3, None, None, "seeking", "spider9", 1.5, "0 E Core 0")
    assert message_from_json(hello.to_json()) == hello
    propose = Message("propose", 3, 5, "3-5-0123456789abcdef")
    assert message_from_json(propose.to_json()) == propose
    for bad, field in [
        ({"kind": "x", "from": 1}, "kind"),
        ({"kind": "propose", "from": 1, "to": 1, "pair": "1-1-0123456789abcdef"}, "to"),
        ({"kind": "accept", "from": 1, "to": 2, "pair": "1-3-0123456789abcdef"}, "pair"),
        ({"kind": "hello", "from": 1, "state": "bored"}, "state"),
        ({"kind": "hello", "from": -4, "state": "seeking"}, "from"),
    ]:
        with pytest.raises(MessageError, match=field):
            message_from_json(bad)


def test_selection_by_fitness_and_by_tree_distance() -> None:
    spider, gecko = read_genome("spider9").body, read_genome("gecko7").body
    me = PeerInfo(1, body=spider)
    assert MinimumFitness(1.0)(me, PeerInfo(2, fitness=1.5))
    assert not MinimumFitness(1.0)(me, PeerInfo(2, fitness=0.5))
    assert MaximumTreeDistance(0)(me, PeerInfo(2, body=spider))
    assert not MaximumTreeDistance(1)(me, PeerInfo(2, body=gecko))
    assert not MaximumTreeDistance(100)(me, PeerInfo(2))
    assert selector_for("anyone")(me, PeerInfo(2))
    with pytest.raises(ValueError, match="mate selection"):
        selector_for("beauty")
