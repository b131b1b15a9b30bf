"""What every genome reader shares: the file error that names FILE:LINE, and the parse
result that remembers each part's line so validation errors can point at it."""

from __future__ import annotations

from dataclasses import dataclass, field

from genome.genome import Genome

# No number in a genome needs more characters than this; longer ones are refused before any
# conversion (Python refuses ints of more than 4300 digits with a bare ValueError).
MAX_NUMBER_CHARS = 64


def shown(token: str, limit: int = 24) -> str:
    """A token as quoted in an error message, cut short when long."""
    return repr(token) if len(token) <= limit else repr(token[:limit] + "...")


class GenomeFileError(ValueError):
    """A genome file is malformed or describes an invalid robot; str() is 'FILE:LINE: what'."""

    def __init__(self, source: str, line: int | None, message: str) -> None:
        super().__init__(message)
        self.source = source
        self.line = line
        self.message = message

    def __str__(self) -> str:
        return f"{self.source}:{self.line if self.line is not None else 0}: {self.message}"


@dataclass(frozen=True)
class ParsedGenome:
    """A genome as read from a file, with the (1-based) line on which each part was defined."""

    genome: Genome
    source: str
    line_of: dict[str, int] = field(default_factory=dict)
