"""The handshake's messages (the `body` of a signed envelope) and their JSON form.

hello   {"kind": "hello", "from": 3, "state": "seeking", "name": "spider9", "fitness": 1.2,
         "body": "<RoboGen text of the body>" | null, "pair": null}
propose {"kind": "propose", "from": 3, "to": 5, "pair": "3-5-9f2c41d07a3b8e15"}
accept  {"kind": "accept",  "from": 5, "to": 3, "pair": ...}
commit  {"kind": "commit",  "from": 3, "to": 5, "pair": ...}
abort   {"kind": "abort",   "from": 5, "to": 3, "pair": ...}
Robots are their marker ids. A pair id is "<proposer>-<acceptor>-<16 hex digits>".
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from typing import Any

KINDS = ("hello", "propose", "accept", "commit", "abort")
HELLO_STATES = ("seeking", "proposing", "reserved", "mating")
# ASCII digits only, and the whole string (fullmatch: `$` would let a trailing newline in).
PAIR_RE = re.compile(r"([0-9]{1,10})-([0-9]{1,10})-[0-9a-f]{16}")
MAX_ROBOT = 2**31 - 1
MAX_NAME = 64
MAX_BODY_TEXT = 16_000


class MessageError(ValueError):
    """A handshake message that does not have the documented form; names the field."""


def pair_robots(pair: str) -> tuple[int, int] | None:
    """(proposer, acceptor) named by a pair id, or None when it is not a pair id."""
    match = PAIR_RE.fullmatch(pair)
    if match is None:
        return None
    return int(match.group(1)), int(match.group(2))


@dataclass(frozen=True)
class Message:
    """One handshake message; `to` and `pair` are None for hellos that name none."""

    kind: str
    sender: int
    to: int | None = None
    pair: str | None = None
    state: str = "seeking"
    name: str = ""
    fitness: float | None = None
    body_text: str | None = None

    def to_json(self) -> dict[str, Any]:
        """The message as the envelope's body."""
        data: dict[str, Any] = {"kind": self.kind, "from": self.sender}
        if self.kind == "hello":
            data.update(
                state=self.state,
                name=self.name,
                fitness=self.fitness,
                body=self.body_text,
                pair=self.pair,
            )
        else:
            data.update(to=self.to, pair=self.pair)
        return data


def _robot(data: dict[str, Any], key: str) -> int:
    value = data.get(key)
    if isinstance(value, bool) or not isinstance(value, int) or not 0 <= value <= MAX_ROBOT:
        raise MessageError(f"{key}: must be a marker id 0..{MAX_ROBOT}")
    return value


def _pair(value: object, sender: int, to: int | None) -> str:
    if not isinstance(value, str):
        raise MessageError("pair: must be a pair id string")
    robots = pair_robots(value)
    if robots is None:
        raise MessageError("pair: must look like '<proposer>-<acceptor>-<16 hex digits>'")
    if to is not None and set(robots) != {sender, to}:
        raise MessageError(f"pair: {value} does not name robots {sender} and {to}")
    return value


def message_from_json(data: dict[str, Any]) -> Message:
    """A Message from an envelope's body; MessageError naming the bad field."""
    kind = data.get("kind")
    if kind not in KINDS:
        raise MessageError(f"kind: must be one of {', '.join(KINDS)}")
    sender = _robot(data, "from")
    if kind != "hello":
        to = _robot(data, "to")
        if to == sender:
            raise MessageError("to: a robot does not talk to itself")
        return Message(str(kind), sender, to, _pair(data.get("pair"), sender, to))
    state = data.get("state")
    if state not in HELLO_STATES:
        raise MessageError(f"state: must be one of {', '.join(HELLO_STATES)}")
    name = data.get("name", "")
    if not isinstance(name, str) or len(name) > MAX_NAME:
        raise MessageError(f"name: must be a string of at most {MAX_NAME} characters")
    fitness = data.get("fitness")
    if fitness is not None and (
        isinstance(fitness, bool)
        or not isinstance(fitness, int | float)
        or not math.isfinite(fitness)
    ):
        raise MessageError("fitness: must be a finite number or null")
    body = data.get("body")
    if body is not None and (not isinstance(body, str) or len(body) > MAX_BODY_TEXT):
        raise MessageError(f"body: must be RoboGen text of at most {MAX_BODY_TEXT} characters")
    pair = data.get("pair")
    return Message(
        "hello",
        sender,
        None,
        None if pair is None else _pair(pair, sender, None),
        str(state),
        name,
        None if fitness is None else float(fitness),
        body,
    )
