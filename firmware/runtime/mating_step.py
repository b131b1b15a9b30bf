"""The mating agent's share of a tick: its reports to the life machine, rounds by fertility."""

from __future__ import annotations

import logging

from firmware.learning.base import Learner
from firmware.life import LifeState
from firmware.mating.agent import MatingAgent, Snapshot
from firmware.runtime.core import RobotCore
from firmware.runtime.logs import log_event


def snapshot(core: RobotCore, learner: Learner | None) -> Snapshot:
    """What the robot offers a partner now: best fitness, best brain, learned CPPNs."""
    best = None if learner is None else learner.best()
    heritage = None
    pass_on = getattr(learner, "heritage", None)
    if callable(pass_on):
        from firmware.learning.seeding import heritage_to_json

        heritage = heritage_to_json(pass_on("lamarckian"))
    return Snapshot(core.best_fitness, None if best is None else best[0], heritage)


def mating_step(
    core: RobotCore, learner: Learner | None, agent: MatingAgent, logger: logging.Logger
) -> None:
    """Hand the agent's reports to the life machine; start or cancel rounds by fertility."""
    life = core.life
    while not agent.events.empty():
        event = agent.events.get_nowait()
        if event.kind == "agreed":
            life.agreed()
        elif event.kind in ("uploaded", "refused"):
            life.mating_over(event.kind == "uploaded")
        log_event(
            logger,
            "mating_" + event.kind,
            partner=None if event.agreement is None else event.agreement.partner,
            pair=None if event.agreement is None else event.agreement.pair,
            detail=event.detail,
            state=life.state.value,
        )
    if life.state is LifeState.FERTILE:
        if not agent.busy:
            agent.begin_round(snapshot(core, learner))
    elif life.state is not LifeState.MATING:
        agent.cancel()
