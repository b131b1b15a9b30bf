"""The arena's mating server: pairs robots' signed offers, makes and stores the child."""

from arena.mating.service import MatingService, OfferAnswer, OfferRefusedError, pair_seed
from arena.mating.store import MatingRow, MatingStore, OfferRow, OffspringRow

__all__ = [
    "MatingRow",
    "MatingService",
    "MatingStore",
    "OfferAnswer",
    "OfferRefusedError",
    "OfferRow",
    "OffspringRow",
    "pair_seed",
]
