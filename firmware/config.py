"""The robot's config file (TOML): hardware wiring, brain, learner, arena and paths, validated.

Inside, everything is SI (radians, seconds, metres); the file speaks degrees where a person
writes angles (`trim_deg`, `max_speed_deg_s`) and microseconds for pulses (`*_us`). Errors
name the file, the field and, for TOML syntax errors, the line: `robot.toml: hardware.servos[2]
.channel: 17 is used twice`. `dump_config` writes a file `load_config` reads back equal, and
`config_for_body` makes the config production ships with a robot (channels in depth-first hinge
order, which is also the brain's output order and the wiring table's).
"""

from __future__ import annotations

import dataclasses
import math
import re
import tomllib
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import tomli_w

from firmware.brains.gait_period import DEFAULT_PERIOD_S
from firmware.credentials.keys import PUBLIC_KEY_RE
from firmware.hal.pca9685 import CHANNELS as PCA9685_CHANNELS
from firmware.hal.pins import (
    BH1750_ADDRESS,
    I2C1_GPIOS,
    I2C_BUS,
    MPU6050_ADDRESS,
    PCA9685_ADDRESS,
    PCF8591_ADDRESS,
    PCF8591_PHOTOCELL_CHANNEL,
    SERVO_GPIOS_2016,
    USER_GPIO_RANGE,
    RgbPins,
)
from firmware.hal.servo_calibration import ServoCalibration
from firmware.tracking import DEFAULT_ARENA_URL
from genome.body import Body
from genome.parts import MG90S, PartType

SERVO_BACKENDS = ("pigpio", "pca9685")
RGB = ("red", "green", "blue")
IMU_KINDS = ("mpu6050", "none")
LIGHT_KINDS = ("bh1750", "pcf8591", "none")
BRAIN_KINDS = ("spline", "sine", "cpg")
LEARNER_ALGORITHMS = ("rlpower", "es", "none")
FERTILITY_RULES = ("light", "fitness")
MATE_SELECTIONS = ("anyone", "fitness", "similarity")
INHERITANCES = ("darwinian", "lamarckian")
LIGHT_TERMS = ("mean", "gain")

DEFAULT_EVALUATION_TIME_S = 30.0
DEFAULT_LIGHT_THRESHOLD = 0.85  # thesis: fertile at 85 % of the light source's maximum
DEFAULT_TICK_RATE_HZ = 50.0
DEFAULT_WATCHDOG_TIMEOUT_S = 0.2
MATING_UDP_PORT = 5152  # the 2016 robots' handshake port (FACTS §7)
MATING_COOLDOWN_EVALUATIONS = 10
DEFAULT_WAIT_FOR_MATE_S = 600.0
DEFAULT_LIGHT_HYSTERESIS = 0.05  # a fertile robot stays fertile down to threshold - this
DEFAULT_STATE_DIR = Path("/var/lib/tol-firmware")
DEFAULT_LOG_DIR = Path("/var/log/tol-firmware")
DEFAULT_RUN_DIR = Path("/run/tol-firmware")
DEFAULT_KEY_FILE = Path("/etc/tol-firmware/robot.key")


class ConfigError(ValueError):
    """A robot config that cannot be used; the message names the file and the field."""


@dataclass(frozen=True)
class ServoConfig:
    """One active hinge's servo: which hinge (part id, may be empty) and its calibration."""

    calibration: ServoCalibration
    hinge: str = ""


@dataclass(frozen=True)
class LedConfig:
    """The RGB status LED (pigpio GPIOs); `enabled = false` when the robot has none."""

    pins: RgbPins = field(default_factory=RgbPins)
    enabled: bool = True


@dataclass(frozen=True)
class HardwareConfig:
    """Servo backend and servos (depth-first hinge order), I2C bus, sensors, LED."""

    servo_backend: str = "pca9685"
    servos: tuple[ServoConfig, ...] = ()
    pigpio_host: str = "localhost"
    pigpio_port: int = 8888
    i2c_bus: int = I2C_BUS
    pca9685_address: int = PCA9685_ADDRESS
    imu: str = "mpu6050"
    imu_address: int = MPU6050_ADDRESS
    light: str = "pcf8591"
    light_address: int = PCF8591_ADDRESS
    pcf8591_channel: int = PCF8591_PHOTOCELL_CHANNEL
    bh1750_full_scale_lux: float = 1000.0
    max_speed_rad_s: float = MG90S.speed_rad_s
    ramp_time_s: float = 2.0
    led: LedConfig = field(default_factory=LedConfig)

    @property
    def calibrations(self) -> tuple[ServoCalibration, ...]:
        """Every servo's calibration, in hinge order."""
        return tuple(s.calibration for s in self.servos)

    @property
    def uses_pigpio(self) -> bool:
        """Whether pigpiod is needed (pigpio servos, or a status LED on GPIOs)."""
        return self.servo_backend == "pigpio" or self.led.enabled


@dataclass(frozen=True)
class BrainConfig:
    """The brain kind and its parameters (for `none` learners: the whole brain genome).

    `gait_period_s` is the cycle of the splines a learner proposes (default: the 2016 robot's
    4 s, firmware.brains.spline); a fixed spline brain carries its own `period_s`.
    """

    kind: str = "spline"
    params: dict[str, Any] = field(default_factory=dict, hash=False)
    gait_period_s: float = DEFAULT_PERIOD_S


@dataclass(frozen=True)
class LearnerConfig:
    """The on-board learner, its seed and parameters (merged over the thesis defaults)."""

    algorithm: str = "rlpower"
    seed: int = 0
    params: dict[str, Any] = field(default_factory=dict, hash=False)


@dataclass(frozen=True)
class FitnessConfig:
    """Weights of the fitness mix (default: the 2016 robot baby, 1 path + 5 disp. + 2 light).

    `light_term`: `mean` (the window's mean light level) or `gain` (how much brighter the
    window's second half was than its first, at least 0: rewards walking towards the light).
    """

    path: float = 1.0
    displacement: float = 5.0
    light: float = 2.0
    light_term: str = "mean"


@dataclass(frozen=True)
class TrackingConfig:
    """The arena's tracking server and how patiently to ask it."""

    url: str = DEFAULT_ARENA_URL
    timeout_s: float = 2.0
    retries: int = 3


@dataclass(frozen=True)
class MatingConfig:
    """The UDP mating handshake, fertility, mate selection and the genome sent to the server.

    `peers` ("host:port" each) replaces the broadcast with a fixed list of addresses (tests on
    loopback, networks that drop broadcasts). Fertility: `light` (light level at or above
    `light_threshold`) or `fitness` (the learner's best fitness at or above
    `fitness_threshold`). Selection: `anyone`, `fitness` (partner's best fitness at least
    `min_partner_fitness`) or `similarity` (at most `max_tree_distance` tree edits away).
    The cooldown lasts `cooldown_evaluations` evaluation times. A fertile robot stands still
    (no learning) for up to `wait_for_mate_s` so a partner can find it (0: it keeps walking);
    once fertile by light it stays fertile down to `light_threshold - light_hysteresis`.
    `genome` is this robot's own
    genome file; without one the robot does not mate. `lamarckian` inheritance sends the
    learner's best brain in that genome. `server_url` empty: the tracking server's URL.
    """

    broadcast_address: str = "255.255.255.255"
    port: int = MATING_UDP_PORT
    cooldown_evaluations: int = MATING_COOLDOWN_EVALUATIONS
    fertility: str = "light"
    fitness_threshold: float = 0.0
    selection: str = "anyone"
    min_partner_fitness: float = 0.0
    max_tree_distance: int = 10
    peers: tuple[str, ...] = ()
    round_timeout_s: float = 20.0
    replay_window_s: float = 30.0
    genome: Path | None = None
    inheritance: str = "darwinian"
    server_url: str = ""
    wait_for_mate_s: float = DEFAULT_WAIT_FOR_MATE_S
    light_hysteresis: float = DEFAULT_LIGHT_HYSTERESIS


@dataclass(frozen=True)
class PathsConfig:
    """Where the robot keeps its checkpoint, log and watchdog heartbeat."""

    checkpoint: Path = DEFAULT_STATE_DIR / "checkpoint.json"
    log: Path = DEFAULT_LOG_DIR / "firmware.log"
    heartbeat: Path = DEFAULT_RUN_DIR / "heartbeat"
    key: Path = DEFAULT_KEY_FILE  # the robot's private key (Ed25519 PEM, mode 0600)


@dataclass(frozen=True)
class RobotConfig:
    """Everything one robot needs to run (SI units inside)."""

    name: str
    marker_id: int
    hardware: HardwareConfig
    brain: BrainConfig = field(default_factory=BrainConfig)
    learner: LearnerConfig = field(default_factory=LearnerConfig)
    fitness: FitnessConfig = field(default_factory=FitnessConfig)
    tracking: TrackingConfig = field(default_factory=TrackingConfig)
    mating: MatingConfig = field(default_factory=MatingConfig)
    paths: PathsConfig = field(default_factory=PathsConfig)
    evaluation_time_s: float = DEFAULT_EVALUATION_TIME_S
    light_threshold: float = DEFAULT_LIGHT_THRESHOLD
    tick_rate_hz: float = DEFAULT_TICK_RATE_HZ
    watchdog_timeout_s: float = DEFAULT_WATCHDOG_TIMEOUT_S
    # The arena's Ed25519 public key (64 hex digits) that certifies robots: "" = none.
    arena_public_key: str = ""

    @property
    def hinge_count(self) -> int:
        """Number of active hinges (= servos = brain outputs)."""
        return len(self.hardware.servos)

    def replace(self, **changes: Any) -> RobotConfig:
        """A copy with some top-level fields changed (validated again)."""
        new = dataclasses.replace(self, **changes)
        problems = config_problems(new)
        if problems:
            raise ConfigError("; ".join(problems))
        return new


# --- Reading ------------------------------------------------------------------------------


class _Table:
    """A TOML table being read: typed getters that name the field, then a check for leftovers."""

    def __init__(self, data: Mapping[str, Any], where: str, source: str) -> None:
        self.data = dict(data)
        self.where = where
        self.source = source
        self.used: set[str] = set()

    def name(self, key: str) -> str:
        return f"{self.where}.{key}" if self.where else key

    def fail(self, key: str, message: str) -> ConfigError:
        return ConfigError(f"{self.source}: {self.name(key)}: {message}")

    def raw(self, key: str, default: Any) -> Any:
        self.used.add(key)
        return self.data.get(key, default)

    def has(self, key: str) -> bool:
        return key in self.data

    def string(self, key: str, default: str | None = None, choices: tuple[str, ...] = ()) -> str:
        value = self.raw(key, default)
        if value is None:
            raise self.fail(key, "missing")
        if not isinstance(value, str):
            raise self.fail(key, f"expected a string, got {value!r}")
        if choices and value not in choices:
            raise self.fail(key, f"{value!r} is not one of {', '.join(choices)}")
        return value

    def integer(
        self, key: str, default: int | None = None, low: int | None = None, high: int | None = None
    ) -> int:
        value = self.raw(key, default)
        if value is None:
            raise self.fail(key, "missing")
        if isinstance(value, bool) or not isinstance(value, int):
            raise self.fail(key, f"expected an integer, got {value!r}")
        if (low is not None and value < low) or (high is not None and value > high):
            raise self.fail(key, f"{value} is outside {low}..{high}")
        return value

    def number(
        self,
        key: str,
        default: float | None = None,
        low: float = -math.inf,
        high: float = math.inf,
        positive: bool = False,
    ) -> float:
        value = self.raw(key, default)
        if value is None:
            raise self.fail(key, "missing")
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise self.fail(key, f"expected a number, got {value!r}")
        number = float(value)
        if not math.isfinite(number) or number < low or number > high:
            raise self.fail(key, f"{number} is outside {low}..{high}")
        if positive and number <= 0.0:
            raise self.fail(key, f"must be > 0, got {number}")
        return number

    def boolean(self, key: str, default: bool) -> bool:
        value = self.raw(key, default)
        if not isinstance(value, bool):
            raise self.fail(key, f"expected true or false, got {value!r}")
        return value

    def table(self, key: str) -> _Table:
        value = self.raw(key, {})
        if not isinstance(value, Mapping):
            raise self.fail(key, f"expected a table, got {value!r}")
        return _Table(value, self.name(key), self.source)

    def tables(self, key: str) -> list[_Table]:
        value = self.raw(key, [])
        if not isinstance(value, list) or not all(isinstance(v, Mapping) for v in value):
            raise self.fail(key, "expected an array of tables ([[...]])")
        return [_Table(v, f"{self.name(key)}[{i}]", self.source) for i, v in enumerate(value)]

    def mapping(self, key: str) -> dict[str, Any]:
        value = self.raw(key, {})
        if not isinstance(value, Mapping):
            raise self.fail(key, f"expected a table, got {value!r}")
        return dict(value)

    def done(self) -> None:
        unknown = sorted(set(self.data) - self.used)
        if unknown:
            known = ", ".join(sorted(self.used))
            raise ConfigError(
                f"{self.source}: {self.name(unknown[0])}: unknown field (known here: {known})"
            )


def _address(table: _Table, key: str, default: int) -> int:
    return table.integer(key, default, 0x03, 0x77)


def _servo(table: _Table) -> ServoConfig:
    defaults = ServoCalibration(channel=0)
    channel = table.integer("channel", low=0)
    values = {
        "pulse_at_minus_us": table.number("pulse_at_minus_us", defaults.pulse_at_minus_us),
        "pulse_at_zero_us": table.number("pulse_at_zero_us", defaults.pulse_at_zero_us),
        "pulse_at_plus_us": table.number("pulse_at_plus_us", defaults.pulse_at_plus_us),
    }
    inverted = table.boolean("inverted", False)
    trim_rad = math.radians(table.number("trim_deg", 0.0))
    hinge = table.string("hinge", "")
    table.done()
    try:
        calibration = ServoCalibration(channel, inverted=inverted, trim_rad=trim_rad, **values)
    except ValueError as error:
        raise ConfigError(f"{table.source}: {table.where}: {error}") from None
    return ServoConfig(calibration, hinge)


def _hardware(table: _Table) -> HardwareConfig:
    backend = table.string("servo_backend", "pca9685", SERVO_BACKENDS)
    servos = tuple(_servo(t) for t in table.tables("servos"))
    led_table = table.table("led")
    defaults = RgbPins()
    led = LedConfig(
        RgbPins(
            red=led_table.integer("red", defaults.red, 0, 31),
            green=led_table.integer("green", defaults.green, 0, 31),
            blue=led_table.integer("blue", defaults.blue, 0, 31),
            active_low=led_table.boolean("active_low", defaults.active_low),
        ),
        enabled=led_table.boolean("enabled", True),
    )
    led_table.done()
    hardware = HardwareConfig(
        servo_backend=backend,
        servos=servos,
        pigpio_host=table.string("pigpio_host", "localhost"),
        pigpio_port=table.integer("pigpio_port", 8888, 1, 65535),
        i2c_bus=table.integer("i2c_bus", I2C_BUS, 0, 255),
        pca9685_address=_address(table, "pca9685_address", PCA9685_ADDRESS),
        imu=table.string("imu", "mpu6050", IMU_KINDS),
        imu_address=_address(table, "imu_address", MPU6050_ADDRESS),
        light=table.string("light", "pcf8591", LIGHT_KINDS),
        light_address=_address(
            table,
            "light_address",
            BH1750_ADDRESS if table.data.get("light") == "bh1750" else PCF8591_ADDRESS,
        ),
        pcf8591_channel=table.integer("pcf8591_channel", PCF8591_PHOTOCELL_CHANNEL, 0, 3),
        bh1750_full_scale_lux=table.number("bh1750_full_scale_lux", 1000.0, positive=True),
        max_speed_rad_s=math.radians(
            table.number("max_speed_deg_s", math.degrees(MG90S.speed_rad_s), positive=True)
        ),
        ramp_time_s=table.number("ramp_time_s", 2.0, low=0.0),
        led=led,
    )
    table.done()
    return hardware


def _from_document(document: Mapping[str, Any], source: str, base_dir: Path | None) -> RobotConfig:
    top = _Table(document, "", source)
    name = top.string("name")
    marker_id = top.integer("marker_id", low=0)
    hardware = _hardware(top.table("hardware"))

    brain_table = top.table("brain")
    brain = BrainConfig(
        brain_table.string("kind", "spline", BRAIN_KINDS),
        brain_table.mapping("params"),
        brain_table.number("gait_period_s", DEFAULT_PERIOD_S, positive=True),
    )
    brain_table.done()

    learner_table = top.table("learner")
    learner = LearnerConfig(
        learner_table.string("algorithm", "rlpower", LEARNER_ALGORITHMS),
        learner_table.integer("seed", 0, low=0),
        learner_table.mapping("params"),
    )
    learner_table.done()

    fitness_table = top.table("fitness")
    fitness = FitnessConfig(
        fitness_table.number("path", 1.0, low=0.0),
        fitness_table.number("displacement", 5.0, low=0.0),
        fitness_table.number("light", 2.0, low=0.0),
        fitness_table.string("light_term", "mean", LIGHT_TERMS),
    )
    fitness_table.done()

    tracking_table = top.table("tracking")
    tracking = TrackingConfig(
        tracking_table.string("url", TrackingConfig.url),
        tracking_table.number("timeout_s", 2.0, positive=True),
        tracking_table.integer("retries", 3, low=0, high=20),
    )
    tracking_table.done()

    mating_table = top.table("mating")
    peers = mating_table.raw("peers", [])
    if not isinstance(peers, list) or not all(isinstance(p, str) for p in peers):
        raise mating_table.fail("peers", 'expected a list of "host:port" strings')
    for peer in peers:
        host, _, port_text = peer.rpartition(":")
        digits = port_text.isascii() and port_text.isdigit() and len(port_text) <= 5
        if not host or not digits or not 1 <= int(port_text) <= 65535:
            raise mating_table.fail("peers", f'{peer!r} is not "host:port"')
    genome_text = mating_table.raw("genome", None)
    if genome_text is not None and (not isinstance(genome_text, str) or not genome_text):
        raise mating_table.fail("genome", "expected the path of the robot's genome file")
    genome_path = None if genome_text is None else Path(genome_text)
    if genome_path is not None and not genome_path.is_absolute() and base_dir is not None:
        genome_path = base_dir / genome_path
    mating = MatingConfig(
        mating_table.string("broadcast_address", "255.255.255.255"),
        mating_table.integer("port", MATING_UDP_PORT, 1, 65535),
        mating_table.integer("cooldown_evaluations", MATING_COOLDOWN_EVALUATIONS, low=0),
        fertility=mating_table.string("fertility", "light", FERTILITY_RULES),
        fitness_threshold=mating_table.number("fitness_threshold", 0.0),
        selection=mating_table.string("selection", "anyone", MATE_SELECTIONS),
        min_partner_fitness=mating_table.number("min_partner_fitness", 0.0),
        max_tree_distance=mating_table.integer("max_tree_distance", 10, low=0),
        peers=tuple(peers),
        round_timeout_s=mating_table.number("round_timeout_s", 20.0, positive=True),
        replay_window_s=mating_table.number("replay_window_s", 30.0, positive=True),
        genome=genome_path,
        inheritance=mating_table.string("inheritance", "darwinian", INHERITANCES),
        server_url=mating_table.string("server_url", ""),
        wait_for_mate_s=mating_table.number("wait_for_mate_s", DEFAULT_WAIT_FOR_MATE_S, low=0.0),
        light_hysteresis=mating_table.number(
            "light_hysteresis", DEFAULT_LIGHT_HYSTERESIS, low=0.0, high=1.0
        ),
    )
    mating_table.done()

    paths_table = top.table("paths")

    def path(key: str, default: Path) -> Path:
        value = Path(paths_table.string(key, str(default)))
        if not value.is_absolute() and base_dir is not None:
            value = base_dir / value
        return value

    paths = PathsConfig(
        path("checkpoint", PathsConfig.checkpoint),
        path("log", PathsConfig.log),
        path("heartbeat", PathsConfig.heartbeat),
        path("key", PathsConfig.key),
    )
    paths_table.done()

    config = RobotConfig(
        name=name,
        marker_id=marker_id,
        hardware=hardware,
        brain=brain,
        learner=learner,
        fitness=fitness,
        tracking=tracking,
        mating=mating,
        paths=paths,
        evaluation_time_s=top.number("evaluation_time_s", DEFAULT_EVALUATION_TIME_S, positive=True),
        light_threshold=top.number("light_threshold", DEFAULT_LIGHT_THRESHOLD, 0.0, 1.0),
        tick_rate_hz=top.number("tick_rate_hz", DEFAULT_TICK_RATE_HZ, 1.0, 500.0),
        watchdog_timeout_s=top.number(
            "watchdog_timeout_s", DEFAULT_WATCHDOG_TIMEOUT_S, positive=True
        ),
        arena_public_key=top.string("arena_public_key", ""),
    )
    if top.has("arena_key"):
        raise top.fail(
            "arena_key",
            "robots no longer share an arena key: each has its own key pair (paths.key, made "
            "by `tol-firmware keygen`) and pins arena_public_key; remove arena_key (see "
            "docs/security.md)",
        )
    top.done()
    problems = config_problems(config)
    if problems:
        raise ConfigError(f"{source}: " + f"; {source}: ".join(problems))
    return config


def config_problems(config: RobotConfig) -> list[str]:
    """Everything inconsistent across fields, each message naming its field."""
    problems = []
    hw = config.hardware
    if not config.name.strip():
        problems.append("name: must not be empty")
    if config.arena_public_key and PUBLIC_KEY_RE.fullmatch(config.arena_public_key) is None:
        problems.append(
            "arena_public_key: must be the arena's public key, 64 lower-case hex digits "
            "(`tol-arena keys` on the arena PC prints it)"
        )
    if not hw.servos:
        problems.append("hardware.servos: no servos (one [[hardware.servos]] per active hinge)")
    channels = [s.calibration.channel for s in hw.servos]
    for i, channel in enumerate(channels):
        where = f"hardware.servos[{i}].channel"
        if channels.index(channel) != i:
            problems.append(f"{where}: {channel} is used twice")
        elif hw.servo_backend == "pca9685" and channel >= PCA9685_CHANNELS:
            problems.append(f"{where}: {channel} is not a PCA9685 channel (0..15)")
    gpios: list[tuple[str, int]] = []
    if hw.servo_backend == "pigpio":
        gpios += [(f"hardware.servos[{i}].channel", c) for i, c in enumerate(channels)]
    if hw.led.enabled:
        gpios += [(f"hardware.led.{colour}", getattr(hw.led.pins, colour)) for colour in RGB]
    seen_gpio: dict[int, str] = {}
    for where, gpio in gpios:
        if gpio not in USER_GPIO_RANGE:
            problems.append(f"{where}: GPIO {gpio} is not a user GPIO (0..31)")
        elif gpio in I2C1_GPIOS:
            problems.append(f"{where}: GPIO {gpio} is an I2C-1 pin (SDA/SCL)")
        elif gpio in seen_gpio and (where + seen_gpio[gpio]).count(".channel") != 2:
            problems.append(f"{where}: GPIO {gpio} is also {seen_gpio[gpio]}")
        seen_gpio.setdefault(gpio, where)
    addresses = {"pca9685_address": hw.pca9685_address} if hw.servo_backend == "pca9685" else {}
    if hw.imu != "none":
        addresses["imu_address"] = hw.imu_address
    if hw.light != "none":
        addresses["light_address"] = hw.light_address
    seen: dict[int, str] = {}
    for name, address in addresses.items():
        if address in seen:
            problems.append(f"hardware.{name}: 0x{address:02x} is also hardware.{seen[address]}")
        seen[address] = name
    if hw.light == "pcf8591" and not 0x48 <= hw.light_address <= 0x4F:
        problems.append(
            f"hardware.light_address: 0x{hw.light_address:02x} is not a PCF8591 (0x48..0x4f)"
        )
    if config.learner.algorithm == "none" and not config.brain.params:
        problems.append("brain.params: a robot without a learner needs its whole brain genome here")
    if config.evaluation_time_s * config.tick_rate_hz < 2:
        problems.append("evaluation_time_s: shorter than two ticks")
    return problems


_LINE = re.compile(r"\(at line (\d+), column (\d+)\)")


def parse_config(text: str, source: str = "<config>", base_dir: Path | None = None) -> RobotConfig:
    """A RobotConfig from TOML text; relative paths are taken relative to `base_dir` if given."""
    try:
        document = tomllib.loads(text)
    except tomllib.TOMLDecodeError as error:
        message = str(error)
        match = _LINE.search(message)
        if match:
            message = _LINE.sub("", message).strip()
            raise ConfigError(f"{source}:{match.group(1)}: {message}") from None
        raise ConfigError(f"{source}: {message}") from None
    return _from_document(document, source, base_dir)


def load_config(path: str | Path) -> RobotConfig:
    """Read and validate a robot config file; relative paths in it are relative to the file."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as error:
        raise ConfigError(f"{path}: cannot read: {error.strerror or error}") from None
    except UnicodeDecodeError as error:
        raise ConfigError(f"{path}: not UTF-8 text ({error.reason})") from None
    return parse_config(text, str(path), path.resolve().parent)


# --- Writing ------------------------------------------------------------------------------


def _degrees(radians: float) -> float:
    """A degree value that math.radians maps back to exactly `radians` (for exact round trips)."""
    guess = math.degrees(radians)
    candidate = guess
    for _ in range(8):
        if math.radians(candidate) == radians:
            return candidate
        candidate = math.nextafter(
            candidate, math.inf if math.radians(candidate) < radians else -math.inf
        )
    return guess


def _servo_document(servo: ServoConfig) -> dict[str, Any]:
    c = servo.calibration
    document: dict[str, Any] = {"channel": c.channel}
    if servo.hinge:
        document["hinge"] = servo.hinge
    document.update(
        pulse_at_minus_us=c.pulse_at_minus_us,
        pulse_at_zero_us=c.pulse_at_zero_us,
        pulse_at_plus_us=c.pulse_at_plus_us,
        inverted=c.inverted,
        trim_deg=_degrees(c.trim_rad),
    )
    return document


def _mating_document(mating: MatingConfig) -> dict[str, Any]:
    document = dataclasses.asdict(mating)
    document["peers"] = list(mating.peers)
    if mating.genome is None:
        del document["genome"]
    else:
        document["genome"] = str(mating.genome)
    return document


def config_document(config: RobotConfig) -> dict[str, Any]:
    """The config as a TOML-ready dict (the file's units: degrees, microseconds)."""
    hw = config.hardware
    led = hw.led
    return {
        "name": config.name,
        "marker_id": config.marker_id,
        "evaluation_time_s": config.evaluation_time_s,
        "light_threshold": config.light_threshold,
        "tick_rate_hz": config.tick_rate_hz,
        "watchdog_timeout_s": config.watchdog_timeout_s,
        "arena_public_key": config.arena_public_key,
        "hardware": {
            "servo_backend": hw.servo_backend,
            "pigpio_host": hw.pigpio_host,
            "pigpio_port": hw.pigpio_port,
            "i2c_bus": hw.i2c_bus,
            "pca9685_address": hw.pca9685_address,
            "imu": hw.imu,
            "imu_address": hw.imu_address,
            "light": hw.light,
            "light_address": hw.light_address,
            "pcf8591_channel": hw.pcf8591_channel,
            "bh1750_full_scale_lux": hw.bh1750_full_scale_lux,
            "max_speed_deg_s": _degrees(hw.max_speed_rad_s),
            "ramp_time_s": hw.ramp_time_s,
            "led": {
                "enabled": led.enabled,
                "red": led.pins.red,
                "green": led.pins.green,
                "blue": led.pins.blue,
                "active_low": led.pins.active_low,
            },
            "servos": [_servo_document(s) for s in hw.servos],
        },
        "brain": {
            "kind": config.brain.kind,
            "gait_period_s": config.brain.gait_period_s,
            "params": config.brain.params,
        },
        "learner": {
            "algorithm": config.learner.algorithm,
            "seed": config.learner.seed,
            "params": config.learner.params,
        },
        "fitness": dataclasses.asdict(config.fitness),
        "tracking": dataclasses.asdict(config.tracking),
        "mating": _mating_document(config.mating),
        "paths": {
            "checkpoint": str(config.paths.checkpoint),
            "log": str(config.paths.log),
            "heartbeat": str(config.paths.heartbeat),
            "key": str(config.paths.key),
        },
    }


def dump_config(config: RobotConfig) -> str:
    """TOML text that `parse_config`/`load_config` read back equal to `config`."""
    header = (
        f"# Robot config for {config.name} (marker {config.marker_id}); see docs/robot-setup.md\n"
    )
    return header + tomli_w.dumps(config_document(config))


def write_config(config: RobotConfig, path: str | Path) -> None:
    """Write a config file atomically (temp file, fsync, rename)."""
    from firmware.runtime.atomic import write_text_atomic

    write_text_atomic(Path(path), dump_config(config))


# --- From a body --------------------------------------------------------------------------


def config_for_body(body: Body, name: str, marker_id: int, **overrides: Any) -> RobotConfig:
    """The config of a robot built from `body`: one servo per active hinge, depth-first.

    Channels: PCA9685 channels 0, 1, 2, ... (default backend), or with
    `servo_backend="pigpio"` the 2016 robot's GPIOs in order (at most 9 hinges). The light
    sensor follows the body: a LightSensor part is a BH1750 on the hat's light connector,
    without one the robot reads the hat's photocell (PCF8591).
    `overrides` set any other RobotConfig or HardwareConfig field by name.
    """
    hinges = body.active_hinges()
    hardware_fields = {f.name for f in dataclasses.fields(HardwareConfig)}
    robot_fields = {f.name for f in dataclasses.fields(RobotConfig)}
    unknown = sorted(set(overrides) - hardware_fields - robot_fields)
    if unknown:
        raise ConfigError(f"config_for_body: unknown field(s) {', '.join(unknown)}")
    hardware_overrides = {k: v for k, v in overrides.items() if k in hardware_fields}
    backend = hardware_overrides.get("servo_backend", HardwareConfig.servo_backend)
    if backend == "pigpio":
        available: tuple[int, ...] = SERVO_GPIOS_2016
    elif backend == "pca9685":
        available = tuple(range(PCA9685_CHANNELS))
    else:
        raise ConfigError(
            f"config_for_body: servo_backend {backend!r} is not one of pigpio, pca9685"
        )
    if len(hinges) > len(available):
        raise ConfigError(
            f"config_for_body: {name} has {len(hinges)} active hinges, the {backend} backend "
            f"drives at most {len(available)}"
            + (" (use servo_backend='pca9685')" if backend == "pigpio" else "")
        )
    if "servos" not in hardware_overrides:
        hardware_overrides["servos"] = tuple(
            ServoConfig(ServoCalibration(channel), part.id)
            for channel, part in zip(available, hinges, strict=False)
        )
    has_light_sensor = any(p.type is PartType.LIGHT_SENSOR for p in body.parts())
    light = hardware_overrides.setdefault("light", "bh1750" if has_light_sensor else "pcf8591")
    if light == "bh1750":
        hardware_overrides.setdefault("light_address", BH1750_ADDRESS)
    hardware = HardwareConfig(**hardware_overrides)
    robot_overrides = {k: v for k, v in overrides.items() if k in robot_fields and k != "hardware"}
    config = RobotConfig(name=name, marker_id=marker_id, hardware=hardware, **robot_overrides)
    problems = config_problems(config)
    if problems:
        raise ConfigError(f"config_for_body ({name}): " + "; ".join(problems))
    return config
