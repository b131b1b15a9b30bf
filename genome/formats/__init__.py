"""Genome files: RoboGen text (.txt), Revolve YAML (.yaml, .yml) and canonical JSON (.json).

read_genome takes a path or a zoo name, parses by extension and (by default) validates the
body, reporting the first problem as FILE:LINE; write_genome writes by extension, atomically.
Format names are "txt", "yaml" and "json".
"""

from __future__ import annotations

import os
import tempfile
from collections.abc import Mapping
from dataclasses import replace
from pathlib import Path
from types import MappingProxyType

from genome import zoo
from genome.formats.common import GenomeFileError, ParsedGenome
from genome.genome import Genome
from genome.validation import DEFAULT_LIMITS, Limits, body_errors

FORMATS = ("txt", "yaml", "json")

FORMAT_BY_EXTENSION: Mapping[str, str] = MappingProxyType(
    {".txt": "txt", ".yaml": "yaml", ".yml": "yaml", ".json": "json"}
)

# PyYAML is an optional dependency (the robot does not need it).
_NO_YAML = "YAML genomes need PyYAML: pip install 'triangle-of-life[yaml]'"


def _check_format(fmt: str) -> None:
    if fmt not in FORMATS:
        raise ValueError(f"unknown genome format {fmt!r} (one of {', '.join(FORMATS)})")


def parse_text(text: str, fmt: str, source: str = "<string>") -> ParsedGenome:
    """Parse genome text in a named format ("txt", "yaml" or "json")."""
    _check_format(fmt)
    if fmt == "txt":
        from genome.formats.robogen_text import parse_robogen

        return parse_robogen(text, source)
    if fmt == "yaml":
        try:
            from genome.formats.revolve_yaml import parse_revolve_yaml
        except ModuleNotFoundError as e:
            raise GenomeFileError(source, None, _NO_YAML) from e
        return parse_revolve_yaml(text, source)
    from genome.formats.canonical_json import parse_json

    return parse_json(text, source)


def format_genome(genome: Genome, fmt: str) -> str:
    """A genome as text in a named format; ValueError if the format cannot hold it."""
    _check_format(fmt)
    if fmt == "txt":
        from genome.formats.robogen_text import write_robogen

        return write_robogen(genome)
    if fmt == "yaml":
        try:
            from genome.formats.revolve_yaml import write_revolve_yaml
        except ModuleNotFoundError as e:
            raise ValueError(_NO_YAML) from e
        return write_revolve_yaml(genome)
    from genome.formats.canonical_json import write_json

    return write_json(genome)


def format_of(path: str | Path) -> str:
    """The format a file name's extension stands for; GenomeFileError when there is none."""
    suffix = Path(path).suffix.lower()
    if suffix not in FORMAT_BY_EXTENSION:
        known = ", ".join(FORMAT_BY_EXTENSION)
        raise GenomeFileError(
            str(path), None, f"unknown genome file extension {suffix or '(none)'!r} ({known})"
        )
    return FORMAT_BY_EXTENSION[suffix]


def resolve(ref: str | Path) -> Path:
    """The file a genome reference names: an existing path, else a zoo robot's file."""
    path = Path(ref)
    if path.exists():
        return path
    if path.suffix or len(path.parts) > 1:
        raise GenomeFileError(str(ref), None, "no such file")
    try:
        return zoo.path(str(ref))
    except KeyError:
        known = ", ".join(zoo.names())
        raise GenomeFileError(
            str(ref), None, f"no such file, and no zoo robot of that name (zoo: {known})"
        ) from None


def read_text_file(path: Path) -> str:
    """A genome file's text (UTF-8, optional BOM); GenomeFileError names the file."""
    source = str(path)
    try:
        data = path.read_bytes()
    except OSError as e:
        raise GenomeFileError(source, None, f"cannot read: {e.strerror or e}") from None
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError as e:
        line = data.count(b"\n", 0, e.start) + 1
        raise GenomeFileError(
            source, line, f"not UTF-8 text (byte 0x{data[e.start]:02x})"
        ) from None


def check_parsed(parsed: ParsedGenome, limits: Limits = DEFAULT_LIMITS) -> None:
    """Raise the first problem of a parsed genome as GenomeFileError at its part's line."""
    genome = parsed.genome
    errors = body_errors(genome.body, limits)
    if errors:
        first = errors[0]
        line = parsed.line_of.get(first.part_id) if first.part_id else None
        raise GenomeFileError(parsed.source, line, str(first))
    brain = genome.robogen_brain
    if brain is not None and brain.hidden_count() > limits.max_hidden:
        raise GenomeFileError(
            parsed.source,
            None,
            f"{brain.hidden_count()} hidden neurons, more than {limits.max_hidden}",
        )


def limits_for(ref: str | Path) -> Limits:
    """The limits a genome reference is held to by default: Table 3.1 for a file, the
    study's limits (genome.zoo.ZOO_LIMITS) for a zoo robot."""
    if Path(ref).exists():
        return DEFAULT_LIMITS
    return zoo.ZOO_LIMITS


def read_zoo(name: str) -> Genome:
    """A zoo robot's genome, named after the robot, unchecked; KeyError lists the known names."""
    from genome.formats.robogen_text import parse_robogen

    file = zoo.path(name)
    parsed = parse_robogen(file.read_text(encoding="utf-8"), source=str(file))
    return replace(parsed.genome, name=name)


def read_genome(ref: str | Path, limits: Limits | None = None, check: bool = True) -> Genome:
    """Read a genome from a path or a zoo name (which also names it); with check, an invalid
    body is an error too, at the line of the part at fault.

    Without explicit limits a file is held to Table 3.1 (DEFAULT_LIMITS) and a zoo robot to
    the limits its study used (genome.zoo.ZOO_LIMITS: the large ch. 4 robots exceed Table 3.1).
    """
    path = resolve(ref)
    fmt = format_of(path)
    parsed = parse_text(read_text_file(path), fmt, str(path))
    if check:
        check_parsed(parsed, limits or limits_for(ref))
    genome = parsed.genome
    if genome.name is None and not Path(ref).exists():
        # Read by zoo name: the robot is called that.
        genome = replace(genome, name=str(ref))
    return genome


def write_genome(genome: Genome, path: str | Path) -> None:
    """Write a genome in the format of the path's extension (temp file, then os.replace)."""
    target = Path(path)
    fmt = format_of(target)
    try:
        text = format_genome(genome, fmt)
    except ValueError as e:
        raise GenomeFileError(str(target), None, f"cannot write: {e}") from None
    # Keep an existing file's permissions; a new one is rw-r--r-- (mkstemp would make 0600).
    mode = target.stat().st_mode & 0o777 if target.exists() else 0o644
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".tmp", dir=target.parent)
    except OSError as e:
        raise GenomeFileError(str(target), None, f"cannot write: {e.strerror or e}") from None
    try:
        with os.fdopen(fd, "wb") as f:
            os.fchmod(f.fileno(), mode)
            f.write(text.encode("utf-8"))
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, target)
    except BaseException as e:
        Path(tmp).unlink(missing_ok=True)
        if isinstance(e, OSError):
            raise GenomeFileError(str(target), None, f"cannot write: {e.strerror or e}") from None
        raise


__all__ = [
    "FORMATS",
    "FORMAT_BY_EXTENSION",
    "GenomeFileError",
    "ParsedGenome",
    "check_parsed",
    "format_genome",
    "format_of",
    "parse_text",
    "read_genome",
    "read_text_file",
    "read_zoo",
    "resolve",
    "write_genome",
]
