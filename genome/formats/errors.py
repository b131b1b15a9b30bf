"""The one error every genome reader raises: it names the file and line."""

from __future__ import annotations


class GenomeFileError(ValueError):
    """A genome file is malformed or describes an invalid robot; str() is 'FILE:LINE: what'."""

    def __init__(self, source: str, line: int | None, message: str) -> None:
        super().__init__(message)
        self.source = source
        self.line = line
        self.message = message

    def __str__(self) -> str:
        return f"{self.source}:{self.line if self.line is not None else 0}: {self.message}"
