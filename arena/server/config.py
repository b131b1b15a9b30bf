"""The arena server's configuration: embedded defaults, overridden by arena.toml and flags."""

from __future__ import annotations

import stat
import tomllib
import typing
from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any, Literal

from arena.floor_plan import ARENA_SIZE_M, MATING_AREA, MatingArea
from arena.server.trails import TrailParams
from firmware.config.fields import (
    Boolean,
    Choice,
    FilePath,
    Integer,
    Number,
    Table,
    Text,
    declare,
    nested,
    read,
)
from firmware.config.fields import ConfigError as ConfigError
from firmware.credentials.keys import PUBLIC_KEY_RE
from firmware.tracking import ARENA_HTTP_PORT

DEFAULT_PORT = ARENA_HTTP_PORT
LEGACY_PORT_2016 = 7890  # the 2016 robots' port, when the protocol is asked for
DEFAULT_DATA_DIR = Path("arena-data")
LegacyUnits = Literal["metres", "normalised"]
TimeSource = Literal["wall", "fixes"]
TIME_SOURCES: tuple[TimeSource, ...] = typing.get_args(TimeSource)
DEFAULT_CERTIFICATE_HOURS = 24.0  # a lab day: a revoked robot's certificate lapses by the next
MAX_MARKER = 2**31 - 1
PORT = Integer(0, 65535)
NOT_NEGATIVE = Number(low=0.0)
PUBLIC_KEY = Text(pattern=PUBLIC_KEY_RE, expected="64 lower-case hex digits (an Ed25519 key)")


@dataclass(frozen=True)
class KnownRobot:
    """A robot known in advance: its marker id, name, (optional) Ed25519 public key (64 hex
    digits; the private key stays on the robot), and whether it is a 2016 robot that may use
    the keyless TCP protocol while keys are configured."""

    marker: int = declare(Integer(0, MAX_MARKER))
    name: str | None = declare(Text(nonempty=True), None)
    public_key: str | None = declare(PUBLIC_KEY, None)
    legacy: bool = declare(Boolean(), False, help="a 2016 robot: keyless TCP while keyed")


@dataclass(frozen=True)
class ArenaGeometry:
    """The floor in metres: x in [0, size_x], y in [0, size_y]; the mating area's disc."""

    size_x: float = declare(Number(low=0.1), ARENA_SIZE_M[0], key="size_x_m")
    size_y: float = declare(Number(low=0.1), ARENA_SIZE_M[1], key="size_y_m")
    mating_x: float = declare(NOT_NEGATIVE, MATING_AREA.x, key="mating_x_m")
    mating_y: float = declare(NOT_NEGATIVE, MATING_AREA.y, key="mating_y_m")
    mating_radius: float = declare(NOT_NEGATIVE, MATING_AREA.radius, key="mating_radius_m")

    @property
    def mating_area(self) -> MatingArea:
        """The mating area as the twin and the dashboard take it."""
        return MatingArea(self.mating_x, self.mating_y, self.mating_radius)


@dataclass(frozen=True)
class CameraConfig:
    """A camera to track with: a source (device index, URL, file or folder) and calibration."""

    source: str
    calibration: Path
    marker_height: float | None = None


@dataclass(frozen=True)
class ServerConfig:
    """Everything `python -m arena serve` needs; every field has a working default."""

    host: str = declare(Text(nonempty=True), "0.0.0.0", table="server")
    port: int = declare(PORT, DEFAULT_PORT, table="server")
    # The 2016 protocol is off unless arena.toml asks for it ([server] legacy_tcp_port).
    legacy_port: int | None = None
    data_dir: Path = declare(FilePath(), DEFAULT_DATA_DIR, table="server")
    admin_key: str | None = declare(Text(nonempty=True), None, table="auth")
    tracker_key: str | None = declare(Text(nonempty=True), None, table="auth")
    certificate_hours: float = declare(Number(low=0.01), DEFAULT_CERTIFICATE_HOURS, table="auth")
    robots: tuple[KnownRobot, ...] = ()
    arena: ArenaGeometry = nested(ArenaGeometry)
    trail: TrailParams = field(default_factory=TrailParams)  # from [tracking]
    store_fix_hz: float = declare(Number(low=0.01), 5.0, table="tracking")
    flush_interval_s: float = 0.25
    legacy_units: LegacyUnits = declare(Choice.of(LegacyUnits), "metres", table="tracking")
    time_source: TimeSource = declare(Choice.of(TimeSource), "wall", table="tracking")
    camera: CameraConfig | None = None
    threads: int = 8  # [server] threads

    @property
    def keyed(self) -> bool:
        """Whether any key is configured (then the keyless 2016 protocol is limited)."""
        return bool(self.tracker_key or any(r.public_key for r in self.robots))

    def legacy_markers(self) -> frozenset[int] | None:
        """The markers the 2016 protocol may serve: every one (None) when no key is set,
        else only the robots configured with `legacy = true`."""
        if not self.keyed:
            return None
        return frozenset(r.marker for r in self.robots if r.legacy)

    def with_overrides(
        self, port: int | None = None, data_dir: Path | None = None, host: str | None = None
    ) -> ServerConfig:
        """This config with command-line overrides applied."""
        return replace(
            self,
            port=self.port if port is None else port,
            data_dir=self.data_dir if data_dir is None else data_dir,
            host=self.host if host is None else host,
        )


# Keys of earlier versions, refused with what replaced them: (table, key) -> message.
RETIRED_KEYS: dict[tuple[str, str], str] = {
    ("auth", "arena_key"): (
        "robots no longer share an arena key: each robot has its own key pair and the arena "
        "signs certificates of their public keys (docs/security.md); remove arena_key"
    ),
    ("robots", "key"): (
        "robots have their own key pairs now: give the robot's public_key "
        "(`tol-firmware keygen` on the robot prints it; docs/security.md)"
    ),
}


def _legacy_port(top: Table) -> int | None:
    """[server] legacy_tcp_port; 0 (the default) keeps the 2016 protocol off."""
    return top.child("server").value("legacy_tcp_port", PORT, 0) or None


def _threads(top: Table) -> int:
    """[server] threads, a number >= 1 (a float is cut to its whole part, as always)."""
    return int(top.child("server").value("threads", Number(low=1), ServerConfig.threads))


def _robots(top: Table) -> tuple[KnownRobot, ...]:
    robots: dict[int, KnownRobot] = {}
    for table in top.children_of("robots"):
        robot = read(KnownRobot, table)
        if robot.marker in robots:
            raise table.fail("marker", f"{robot.marker} is listed twice")
        robots[robot.marker] = robot
    return tuple(robots.values())


def _geometry(top: Table) -> ArenaGeometry:
    """The floor and the mating area; the disc's centre (the LEDs) must lie on the floor."""
    table = top.child("arena")
    geometry = read(ArenaGeometry, table, check_done=False)
    if geometry.mating_x > geometry.size_x or geometry.mating_y > geometry.size_y:
        raise table.fail(
            None,
            f"the mating area's centre ({geometry.mating_x:g}, {geometry.mating_y:g}) "
            f"must lie on the floor (0..{geometry.size_x:g}, 0..{geometry.size_y:g})",
        )
    return geometry


def _trail(top: Table) -> TrailParams:
    table = top.child("tracking")
    try:
        return TrailParams(
            smoothing_s=table.value("smoothing_s", NOT_NEGATIVE, 0.3),
            deadband_m=table.value("path_deadband_m", NOT_NEGATIVE, 0.01),
            online_window_s=table.value("online_window_s", Number(low=0.1), 12.0),
        )
    except ValueError as exc:
        raise table.fail(None, str(exc)) from exc


def _camera(top: Table) -> CameraConfig | None:
    table = top.child("camera")
    if not table.data:
        return None
    return CameraConfig(
        table.value("source", Text(nonempty=True)),
        table.path("calibration"),
        table.value("marker_height_m", NOT_NEGATIVE, None),
    )


def parse_config(data: Mapping[str, Any], where: str, base: Path) -> ServerConfig:
    """A ServerConfig from parsed TOML (where names the file; paths are relative to base)."""
    top = Table(data, where, base=base, retired=RETIRED_KEYS)
    custom = {
        "legacy_port": _legacy_port,
        "robots": _robots,
        "arena": _geometry,
        "trail": _trail,
        "camera": _camera,
        "threads": _threads,
    }
    return read(ServerConfig, top, custom=custom)


def load_config(path: Path) -> ServerConfig:
    """Read arena.toml; errors name the file and the key."""
    try:
        with path.open("rb") as handle:
            data = tomllib.load(handle)
    except OSError as exc:
        raise ConfigError(f"{path}: cannot read: {exc.strerror}") from exc
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"{path}: {exc}") from exc
    config = parse_config(data, str(path), path.parent)
    mode = path.stat().st_mode
    if (config.admin_key or config.tracker_key) and mode & (stat.S_IRWXG | stat.S_IRWXO):
        raise ConfigError(
            f"{path}: holds [auth] keys but its mode {stat.S_IMODE(mode):04o} lets others read "
            f"them (chmod 600 {path})"
        )
    return config
