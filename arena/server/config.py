"""The arena server's configuration: embedded defaults, overridden by arena.toml and flags."""

from __future__ import annotations

import math
import stat
import tomllib
from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

from arena.floor_plan import ARENA_SIZE_M, MATING_AREA, MatingArea
from arena.server.trails import TrailParams
from firmware.credentials.keys import PUBLIC_KEY_RE
from firmware.tracking import ARENA_HTTP_PORT

DEFAULT_PORT = ARENA_HTTP_PORT
LEGACY_PORT_2016 = 7890  # the 2016 robots' port, when the protocol is asked for
DEFAULT_DATA_DIR = Path("arena-data")
LEGACY_UNITS = ("metres", "normalised")
TIME_SOURCES = ("wall", "fixes")
DEFAULT_CERTIFICATE_HOURS = 24.0  # a lab day: a revoked robot's certificate lapses by the next


class ConfigError(Exception):
    """A configuration value is missing, mistyped or out of range; the message names it."""


@dataclass(frozen=True)
class RobotConfig:
    """A robot known in advance: its marker id, name, (optional) Ed25519 public key (64 hex
    digits; the private key stays on the robot), and whether it is a 2016 robot that may use
    the keyless TCP protocol while keys are configured."""

    marker: int
    name: str | None = None
    public_key: str | None = None
    legacy: bool = False


@dataclass(frozen=True)
class ArenaGeometry:
    """The floor in metres: x in [0, size_x], y in [0, size_y]; the mating area's disc."""

    size_x: float = ARENA_SIZE_M[0]
    size_y: float = ARENA_SIZE_M[1]
    mating_x: float = MATING_AREA.x
    mating_y: float = MATING_AREA.y
    mating_radius: float = MATING_AREA.radius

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

    host: str = "0.0.0.0"
    port: int = DEFAULT_PORT
    legacy_port: int | None = None  # the 2016 protocol is off unless arena.toml asks for it
    data_dir: Path = DEFAULT_DATA_DIR
    admin_key: str | None = None
    tracker_key: str | None = None
    certificate_hours: float = DEFAULT_CERTIFICATE_HOURS
    robots: tuple[RobotConfig, ...] = ()
    arena: ArenaGeometry = field(default_factory=ArenaGeometry)
    trail: TrailParams = field(default_factory=TrailParams)
    store_fix_hz: float = 5.0
    flush_interval_s: float = 0.25
    legacy_units: str = "metres"
    time_source: str = "wall"
    camera: CameraConfig | None = None
    threads: int = 8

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


def _table(data: Mapping[str, Any], name: str, where: str) -> Mapping[str, Any]:
    value = data.get(name, {})
    if not isinstance(value, dict):
        raise ConfigError(f"{where}: [{name}] must be a table")
    return value


def _number(table: Mapping[str, Any], key: str, default: float, where: str, low: float) -> float:
    value = table.get(key, default)
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise ConfigError(f"{where}: {key} must be a number, got {value!r}")
    if not math.isfinite(value) or value < low:
        raise ConfigError(f"{where}: {key} must be finite and >= {low}, got {value!r}")
    return float(value)


def _port(table: Mapping[str, Any], key: str, default: int, where: str) -> int:
    value = table.get(key, default)
    if isinstance(value, bool) or not isinstance(value, int) or not 0 <= value <= 65535:
        raise ConfigError(f"{where}: {key} must be a port number 0..65535, got {value!r}")
    return value


def _text(table: Mapping[str, Any], key: str, where: str) -> str | None:
    value = table.get(key)
    if value is not None and (not isinstance(value, str) or not value):
        raise ConfigError(f"{where}: {key} must be a non-empty string")
    return value


def _choice(
    table: Mapping[str, Any], key: str, default: str, choices: tuple[str, ...], where: str
) -> str:
    value = table.get(key, default)
    if value not in choices:
        raise ConfigError(f"{where}: {key} must be one of {', '.join(choices)}, got {value!r}")
    return str(value)


def _robots(data: Mapping[str, Any], where: str) -> tuple[RobotConfig, ...]:
    entries = data.get("robots", [])
    if not isinstance(entries, list):
        raise ConfigError(f"{where}: robots must be an array of tables ([[robots]])")
    robots: dict[int, RobotConfig] = {}
    for i, entry in enumerate(entries):
        here = f"{where}: robots[{i}]"
        if not isinstance(entry, dict):
            raise ConfigError(f"{here} must be a table")
        marker = entry.get("marker")
        if isinstance(marker, bool) or not isinstance(marker, int) or not 0 <= marker < 2**31:
            raise ConfigError(f"{here}: marker must be an integer 0..2^31-1, got {marker!r}")
        if marker in robots:
            raise ConfigError(f"{here}: marker {marker} is listed twice")
        legacy = entry.get("legacy", False)
        if not isinstance(legacy, bool):
            raise ConfigError(f"{here}: legacy must be true or false, got {legacy!r}")
        name, public_key = _text(entry, "name", here), _text(entry, "public_key", here)
        if public_key is not None and PUBLIC_KEY_RE.fullmatch(public_key) is None:
            raise ConfigError(
                f"{here}: public_key must be 64 lower-case hex digits (an Ed25519 key)"
            )
        robots[marker] = RobotConfig(marker, name, public_key, legacy)
    return tuple(robots.values())


# Every key arena.toml may hold, per table: anything else is a typo and is refused.
KNOWN_KEYS: dict[str, tuple[str, ...]] = {
    "server": ("host", "port", "legacy_tcp_port", "data_dir", "threads"),
    "auth": ("admin_key", "tracker_key", "certificate_hours"),
    "arena": ("size_x_m", "size_y_m", "mating_x_m", "mating_y_m", "mating_radius_m"),
    "tracking": (
        "smoothing_s",
        "path_deadband_m",
        "online_window_s",
        "store_fix_hz",
        "legacy_units",
        "time_source",
    ),
    "camera": ("source", "calibration", "marker_height_m"),
    "robots": ("marker", "name", "public_key", "legacy"),
}

# Keys of earlier versions, refused with what replaced them.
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


def _refuse_unknown(data: Mapping[str, Any], where: str) -> None:
    """Unknown tables and keys, named with the file and the table, as robot.toml does."""
    for name in data:
        if name not in KNOWN_KEYS:
            known = ", ".join(f"[{t}]" for t in KNOWN_KEYS)
            raise ConfigError(f"{where}: unknown table or key {name!r} (known: {known})")
    for name, keys in KNOWN_KEYS.items():
        value = data.get(name)
        entries = value if isinstance(value, list) else [value] if isinstance(value, dict) else []
        for i, entry in enumerate(entries):
            if not isinstance(entry, dict):
                continue
            table = f"[{name}]" if isinstance(value, dict) else f"robots[{i}]"
            for key in entry:
                if (name, key) in RETIRED_KEYS:
                    raise ConfigError(f"{where}: {table}: {key}: {RETIRED_KEYS[name, key]}")
                if key not in keys:
                    raise ConfigError(
                        f"{where}: {table}: unknown key {key!r} (known: {', '.join(keys)})"
                    )


def _geometry(arena: Mapping[str, Any], where: str) -> ArenaGeometry:
    """The floor and the mating area; the disc's centre (the LEDs) must lie on the floor."""
    default = ArenaGeometry()
    geometry = ArenaGeometry(
        size_x=_number(arena, "size_x_m", default.size_x, where, 0.1),
        size_y=_number(arena, "size_y_m", default.size_y, where, 0.1),
        mating_x=_number(arena, "mating_x_m", default.mating_x, where, 0.0),
        mating_y=_number(arena, "mating_y_m", default.mating_y, where, 0.0),
        mating_radius=_number(arena, "mating_radius_m", default.mating_radius, where, 0.0),
    )
    if geometry.mating_x > geometry.size_x or geometry.mating_y > geometry.size_y:
        raise ConfigError(
            f"{where}: the mating area's centre ({geometry.mating_x:g}, {geometry.mating_y:g}) "
            f"must lie on the floor (0..{geometry.size_x:g}, 0..{geometry.size_y:g})"
        )
    return geometry


def parse_config(data: Mapping[str, Any], where: str, base: Path) -> ServerConfig:
    """A ServerConfig from parsed TOML (where names the file; paths are relative to base)."""
    _refuse_unknown(data, where)
    server = _table(data, "server", where)
    auth = _table(data, "auth", where)
    arena = _table(data, "arena", where)
    tracking = _table(data, "tracking", where)
    camera_table = _table(data, "camera", where)
    defaults = ServerConfig()
    legacy = _port(server, "legacy_tcp_port", 0, f"{where}: [server]")
    data_dir = _text(server, "data_dir", f"{where}: [server]")
    geometry = _geometry(arena, f"{where}: [arena]")
    tracking_at = f"{where}: [tracking]"
    here = tracking_at
    try:
        trail = TrailParams(
            smoothing_s=_number(tracking, "smoothing_s", 0.3, here, 0.0),
            deadband_m=_number(tracking, "path_deadband_m", 0.01, here, 0.0),
            online_window_s=_number(tracking, "online_window_s", 12.0, here, 0.1),
        )
    except ValueError as exc:
        raise ConfigError(f"{here}: {exc}") from exc
    camera = None
    if camera_table:
        here = f"{where}: [camera]"
        source = _text(camera_table, "source", here)
        calibration = _text(camera_table, "calibration", here)
        if source is None or calibration is None:
            raise ConfigError(f"{here}: source and calibration are both required")
        height = camera_table.get("marker_height_m")
        camera = CameraConfig(
            source,
            base / calibration,
            None if height is None else _number(camera_table, "marker_height_m", 0.0, here, 0.0),
        )
    return ServerConfig(
        host=_text(server, "host", f"{where}: [server]") or defaults.host,
        port=_port(server, "port", DEFAULT_PORT, f"{where}: [server]"),
        legacy_port=legacy or None,
        data_dir=base / data_dir if data_dir else defaults.data_dir,
        admin_key=_text(auth, "admin_key", f"{where}: [auth]"),
        tracker_key=_text(auth, "tracker_key", f"{where}: [auth]"),
        certificate_hours=_number(
            auth, "certificate_hours", DEFAULT_CERTIFICATE_HOURS, f"{where}: [auth]", 0.01
        ),
        robots=_robots(data, where),
        arena=geometry,
        trail=trail,
        store_fix_hz=_number(tracking, "store_fix_hz", 5.0, tracking_at, 0.01),
        legacy_units=_choice(tracking, "legacy_units", "metres", LEGACY_UNITS, tracking_at),
        time_source=_choice(tracking, "time_source", "wall", TIME_SOURCES, tracking_at),
        camera=camera,
        threads=int(_number(server, "threads", 8, f"{where}: [server]", 1)),
    )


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
