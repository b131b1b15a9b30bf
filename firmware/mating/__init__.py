"""Mating on the robot: the signed UDP handshake between fertile robots, genome upload."""

from firmware.mating.agent import MatingAgent, MatingEvent, Snapshot, run_round
from firmware.mating.envelope import (
    EnvelopeError,
    EnvelopeOpener,
    ReplayError,
    ReplayGuard,
    SignatureError,
    seal,
)
from firmware.mating.handshake import Agreement, Handshake, HandshakeTiming, Outcome
from firmware.mating.messages import Message, MessageError, pair_robots
from firmware.mating.offers import Offer, OfferClient, UploadResult
from firmware.mating.selection import (
    MateSelector,
    MaximumTreeDistance,
    MinimumFitness,
    PeerInfo,
    accept_anyone,
    selector_for,
)
from firmware.mating.transport import UdpTransport, parse_peer

__all__ = [
    "Agreement",
    "EnvelopeError",
    "EnvelopeOpener",
    "Handshake",
    "HandshakeTiming",
    "MateSelector",
    "MatingAgent",
    "MatingEvent",
    "MaximumTreeDistance",
    "Message",
    "MessageError",
    "MinimumFitness",
    "Offer",
    "OfferClient",
    "Outcome",
    "PeerInfo",
    "ReplayError",
    "ReplayGuard",
    "SignatureError",
    "Snapshot",
    "UdpTransport",
    "UploadResult",
    "accept_anyone",
    "pair_robots",
    "parse_peer",
    "run_round",
    "seal",
    "selector_for",
]
