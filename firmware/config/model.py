"""The robot's config as values: every field declared once, with its file key, unit and default.

Inside, everything is SI (radians, seconds, metres); the file speaks degrees where a person
writes angles (`trim_deg`, `max_speed_deg_s`) and microseconds for pulses (`*_us`).
"""

from __future__ import annotations

import dataclasses
import re
import typing
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

from firmware.brains.gait_period import DEFAULT_PERIOD_S
from firmware.config.fields import (
    DEGREES,
    Boolean,
    Choice,
    ConfigError,
    FilePath,
    Integer,
    Mapping_,
    Number,
    Strings,
    Text,
    declare,
    nested,
)
from firmware.credentials.keys import PUBLIC_KEY_RE
from firmware.hal.pca9685 import CHANNELS as PCA9685_CHANNELS
from firmware.hal.pins import (
    I2C1_GPIOS,
    I2C_BUS,
    MPU6050_ADDRESS,
    PCA9685_ADDRESS,
    PCF8591_ADDRESS,
    PCF8591_PHOTOCELL_CHANNEL,
    USER_GPIO_RANGE,
    RgbPins,
)
from firmware.hal.servo_calibration import ServoCalibration
from firmware.tracking import DEFAULT_ARENA_URL
from genome.parts import MG90S

ServoBackend = Literal["pigpio", "pca9685"]
ImuKind = Literal["mpu6050", "none"]
LightKind = Literal["bh1750", "pcf8591", "none"]
BrainKind = Literal["spline", "sine", "cpg"]
LearnerAlgorithm = Literal["rlpower", "es", "none"]
FertilityRule = Literal["light", "fitness"]
MateSelection = Literal["anyone", "fitness", "similarity"]
Inheritance = Literal["darwinian", "lamarckian"]
LightTerm = Literal["mean", "gain"]
# The fitness: the weighted mix, or RL PoWER's own reward (eq. 4.2 / 5.3: (100 v)^6).
FitnessForm = Literal["mix", "speed6"]
NavigationMode = Literal["off", "repertoire"]

SERVO_BACKENDS: tuple[ServoBackend, ...] = typing.get_args(ServoBackend)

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

I2C_ADDRESS = Integer(0x03, 0x77)
PORT = Integer(1, 65535)
POSITIVE = Number(above=0.0)
NOT_NEGATIVE = Number(low=0.0)
GPIO = Integer(0, 31)
# "host:port", port 1..65535 (leading zeros allowed, as int() reads them)
PEER = Text(
    pattern=re.compile(
        r".+:0*(?:[1-9]\d{0,3}|[1-5]\d{4}|6[0-4]\d{3}|65[0-4]\d\d|655[0-2]\d|6553[0-5])"
    ),
    expected='"host:port"',
)


@dataclass(frozen=True)
class ServoConfig:
    """One active hinge's servo: which hinge (part id, may be empty) and its calibration."""

    calibration: ServoCalibration
    hinge: str = ""


@dataclass(frozen=True)
class ServoEntry:
    """One [[hardware.servos]] table as the file holds it (pulses in us, trim in degrees)."""

    channel: int = declare(Integer(low=0))
    hinge: str = declare(Text(), "", help="the hinge's part id in the genome")
    pulse_at_minus_us: float = declare(Number(), ServoCalibration.pulse_at_minus_us)
    pulse_at_zero_us: float = declare(Number(), ServoCalibration.pulse_at_zero_us)
    pulse_at_plus_us: float = declare(Number(), ServoCalibration.pulse_at_plus_us)
    inverted: bool = declare(Boolean(), False)
    trim_rad: float = declare(Number(), 0.0, key="trim_deg", unit=DEGREES)

    def servo(self) -> ServoConfig:
        """The servo this entry describes (ValueError: a calibration that cannot be)."""
        values = dataclasses.asdict(self)
        hinge = values.pop("hinge")
        return ServoConfig(ServoCalibration(**values), hinge)

    @classmethod
    def of(cls, servo: ServoConfig) -> ServoEntry:
        c = servo.calibration
        return cls(
            c.channel,
            servo.hinge,
            c.pulse_at_minus_us,
            c.pulse_at_zero_us,
            c.pulse_at_plus_us,
            c.inverted,
            c.trim_rad,
        )


@dataclass(frozen=True)
class LedConfig:
    """The RGB status LED (pigpio GPIOs); `enabled = false` when the robot has none."""

    pins: RgbPins = field(default_factory=RgbPins)
    enabled: bool = True


@dataclass(frozen=True)
class LedEntry:
    """The [hardware.led] table as the file holds it."""

    enabled: bool = declare(Boolean(), True)
    red: int = declare(GPIO, RgbPins.red)
    green: int = declare(GPIO, RgbPins.green)
    blue: int = declare(GPIO, RgbPins.blue)
    active_low: bool = declare(Boolean(), RgbPins.active_low)

    def led(self) -> LedConfig:
        return LedConfig(RgbPins(self.red, self.green, self.blue, self.active_low), self.enabled)

    @classmethod
    def of(cls, led: LedConfig) -> LedEntry:
        pins = led.pins
        return cls(led.enabled, pins.red, pins.green, pins.blue, pins.active_low)


@dataclass(frozen=True)
class HardwareConfig:
    """Servo backend and servos (depth-first hinge order), I2C bus, sensors, LED.

    `servos` and `led` are read and written through ServoEntry and LedEntry (the file's shape).
    """

    servo_backend: ServoBackend = declare(Choice.of(ServoBackend), "pca9685")
    servos: tuple[ServoConfig, ...] = ()
    pigpio_host: str = declare(Text(), "localhost")
    pigpio_port: int = declare(PORT, 8888)
    i2c_bus: int = declare(Integer(0, 255), I2C_BUS)
    pca9685_address: int = declare(I2C_ADDRESS, PCA9685_ADDRESS)
    imu: ImuKind = declare(Choice.of(ImuKind), "mpu6050")
    imu_address: int = declare(I2C_ADDRESS, MPU6050_ADDRESS)
    light: LightKind = declare(Choice.of(LightKind), "pcf8591")
    light_address: int = declare(
        I2C_ADDRESS, PCF8591_ADDRESS, help="default: the BH1750's when light = bh1750"
    )
    pcf8591_channel: int = declare(Integer(0, 3), PCF8591_PHOTOCELL_CHANNEL)
    bh1750_full_scale_lux: float = declare(POSITIVE, 1000.0)
    max_speed_rad_s: float = declare(
        POSITIVE, MG90S.speed_rad_s, key="max_speed_deg_s", unit=DEGREES
    )
    ramp_time_s: float = declare(NOT_NEGATIVE, 2.0)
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

    kind: BrainKind = declare(Choice.of(BrainKind), "spline")
    params: dict[str, Any] = declare(Mapping_(), factory=dict, hash=False)
    gait_period_s: float = declare(POSITIVE, DEFAULT_PERIOD_S)


@dataclass(frozen=True)
class LearnerConfig:
    """The on-board learner, its seed and parameters (merged over the thesis defaults)."""

    algorithm: LearnerAlgorithm = declare(Choice.of(LearnerAlgorithm), "rlpower")
    seed: int = declare(Integer(low=0), 0)
    params: dict[str, Any] = declare(Mapping_(), factory=dict, hash=False)


@dataclass(frozen=True)
class FitnessConfig:
    """Weights of the fitness mix (default: the 2016 robot baby, 1 path + 5 disp. + 2 light).

    `light_term`: `mean` (the window's mean light level) or `gain` (how much brighter the
    window's second half was than its first, at least 0: rewards walking towards the light).
    `towards_light`: weight per metre walked towards the mating area's LEDs (eq. 6.2's
    distProjection along their bearing at the window's start, as the arena measures it; at
    least 0), the reward that steers a robot to the mating corner. `form = "speed6"` ignores
    the weights: the fitness is eq. 5.3, (100 x displacement / duration)^6, as Table 5.3 has.
    """

    path: float = declare(NOT_NEGATIVE, 1.0)
    displacement: float = declare(NOT_NEGATIVE, 5.0)
    light: float = declare(NOT_NEGATIVE, 2.0)
    light_term: LightTerm = declare(Choice.of(LightTerm), "mean")
    towards_light: float = declare(NOT_NEGATIVE, 0.0)
    form: FitnessForm = declare(Choice.of(FitnessForm), "mix")


@dataclass(frozen=True)
class NavigationConfig:
    """Heading for the mating area (firmware/navigation/README.md).

    `off`: every window is a learning window (the thesis's robots). `repertoire`: the robot
    learns for `learn_windows` windows (and on until a gait walks `walk_m_s`), tries
    `reversals` of its gaits backwards, then walks
    the gaits it played, chosen by the arena's pose and the bearing to the mating area;
    `stall_s` of walking without getting on sends it back to learning for `relearn_windows`
    windows. When the mating area lies in a direction none of its gaits walks, it learns a
    gait for that heading for `heading_windows` windows, at most `headings` times (0: never).
    """

    mode: NavigationMode = declare(Choice.of(NavigationMode), "off")
    learn_windows: int = declare(Integer(low=1), 20)
    relearn_windows: int = declare(Integer(low=1), 10)
    stall_s: float = declare(POSITIVE, 600.0)
    reversals: int = declare(Integer(low=0), 4)
    walk_m_s: float = declare(POSITIVE, 0.001)
    headings: int = declare(Integer(low=0), 3)
    heading_windows: int = declare(Integer(low=1), 10)


@dataclass(frozen=True)
class TrackingConfig:
    """The arena's tracking server and how patiently to ask it."""

    url: str = declare(Text(), DEFAULT_ARENA_URL)
    timeout_s: float = declare(POSITIVE, 2.0)
    retries: int = declare(Integer(0, 20), 3)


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

    broadcast_address: str = declare(Text(), "255.255.255.255")
    port: int = declare(PORT, MATING_UDP_PORT)
    cooldown_evaluations: int = declare(Integer(low=0), MATING_COOLDOWN_EVALUATIONS)
    fertility: FertilityRule = declare(Choice.of(FertilityRule), "light")
    fitness_threshold: float = declare(Number(), 0.0)
    selection: MateSelection = declare(Choice.of(MateSelection), "anyone")
    min_partner_fitness: float = declare(Number(), 0.0)
    max_tree_distance: int = declare(Integer(low=0), 10)
    peers: tuple[str, ...] = declare(Strings(PEER), ())
    round_timeout_s: float = declare(POSITIVE, 20.0)
    replay_window_s: float = declare(POSITIVE, 30.0)
    genome: Path | None = declare(FilePath(), None, help="this robot's genome file")
    inheritance: Inheritance = declare(Choice.of(Inheritance), "darwinian")
    server_url: str = declare(Text(), "")
    wait_for_mate_s: float = declare(NOT_NEGATIVE, DEFAULT_WAIT_FOR_MATE_S)
    light_hysteresis: float = declare(Number(0.0, 1.0), DEFAULT_LIGHT_HYSTERESIS)


@dataclass(frozen=True)
class PathsConfig:
    """Where the robot keeps its checkpoint, log and watchdog heartbeat."""

    checkpoint: Path = declare(FilePath(), DEFAULT_STATE_DIR / "checkpoint.json")
    log: Path = declare(FilePath(), DEFAULT_LOG_DIR / "firmware.log")
    heartbeat: Path = declare(FilePath(), DEFAULT_RUN_DIR / "heartbeat")
    key: Path = declare(
        FilePath(), DEFAULT_KEY_FILE, help="the robot's private key (Ed25519 PEM, mode 0600)"
    )


@dataclass(frozen=True)
class RobotConfig:
    """Everything one robot needs to run (SI units inside)."""

    name: str = declare(Text())
    marker_id: int = declare(Integer(low=0))
    hardware: HardwareConfig = nested(HardwareConfig, required=True)
    brain: BrainConfig = nested(BrainConfig)
    learner: LearnerConfig = nested(LearnerConfig)
    fitness: FitnessConfig = nested(FitnessConfig)
    navigation: NavigationConfig = nested(NavigationConfig)
    tracking: TrackingConfig = nested(TrackingConfig)
    mating: MatingConfig = nested(MatingConfig)
    paths: PathsConfig = nested(PathsConfig)
    evaluation_time_s: float = declare(POSITIVE, DEFAULT_EVALUATION_TIME_S)
    light_threshold: float = declare(Number(0.0, 1.0), DEFAULT_LIGHT_THRESHOLD)
    tick_rate_hz: float = declare(Number(1.0, 500.0), DEFAULT_TICK_RATE_HZ)
    watchdog_timeout_s: float = declare(POSITIVE, DEFAULT_WATCHDOG_TIMEOUT_S)
    arena_public_key: str = declare(
        Text(), "", help="the arena's Ed25519 public key (64 hex digits) that certifies robots"
    )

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


RGB = ("red", "green", "blue")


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
