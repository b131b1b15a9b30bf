"""The robot's devices made from its config: real buses, or register-level mocks (`--mock`).

`open_hardware` wires servos, IMU, light sensor and status LED onto the buses; with a
recorder, every servo command is also written as a CSV row `time_s,channel,pulse_us`
(pulse 0 = off). Sensor faults never raise: readings go stale and come back.
"""

from __future__ import annotations

import contextlib
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import IO

from firmware.brains.base import SensorReadings
from firmware.config import HardwareConfig, RobotConfig
from firmware.hal.buses import HalError, PigpioLike, SMBusLike, open_pigpio, open_smbus
from firmware.hal.light import BH1750, LightReading, LightSensor, PCF8591Photocell
from firmware.hal.mock.chips import MockBH1750, MockMPU6050, MockPCA9685, MockPCF8591
from firmware.hal.mock.pi import MockPi
from firmware.hal.mock.smbus import MockSMBus
from firmware.hal.mpu6050 import MPU6050
from firmware.hal.pca9685 import PCA9685
from firmware.hal.servos import PCA9685Servos, PigpioServos, ServoBackend, ServoBank
from firmware.hal.status_led import LifeLed, StatusLed

PIGPIO_GPIOS = tuple(range(32))  # pigpio servo channel n is BCM GPIO n
MOCK_LIGHT_LUX = 300.0
MOCK_PHOTOCELL_V = 1.65  # half of the 3.3 V reference: light level 0.5


class RecordingBackend:
    """A servo backend that writes each command to a CSV before passing it on."""

    def __init__(self, inner: ServoBackend, out: IO[str], clock: Callable[[], float]) -> None:
        self.inner = inner
        self.out = out
        self.clock = clock
        self.rows = 0
        out.write("time_s,channel,pulse_us\n")

    @property
    def channel_count(self) -> int:
        """The wrapped backend's channels."""
        return self.inner.channel_count

    def set_pulse_us(self, channel: int, pulse_us: int) -> None:
        """Record, then send."""
        self.out.write(f"{self.clock():.6f},{channel},{pulse_us}\n")
        self.rows += 1
        self.inner.set_pulse_us(channel, pulse_us)

    def set_off(self, channel: int) -> None:
        """Record (pulse 0), then switch off."""
        self.out.write(f"{self.clock():.6f},{channel},0\n")
        self.rows += 1
        self.inner.set_off(channel)

    def set_pulses_us(self, channels: Sequence[int], pulses_us: Sequence[int]) -> None:
        """Record each channel's row, then send them together."""
        now = self.clock()
        for channel, pulse in zip(channels, pulses_us, strict=True):
            self.out.write(f"{now:.6f},{channel},{pulse}\n")
        self.rows += len(channels)
        self.inner.set_pulses_us(channels, pulses_us)


@dataclass
class SensorHealth:
    """Which sensors are stale now (for logging transitions)."""

    imu_stale: bool = False
    light_stale: bool = False


@dataclass
class MockBuses:
    """The emulated buses and chips behind a `--mock` run (for fault injection)."""

    smbus: MockSMBus
    pi: MockPi | None
    chips: dict[str, object] = field(default_factory=dict)


class RobotHardware:
    """Servo bank, sensors and LED of one robot, and the buses they sit on."""

    def __init__(
        self,
        servos: ServoBank,
        imu: MPU6050 | None,
        light: LightSensor | None,
        led: StatusLed | None,
        pi: PigpioLike | None,
        smbus: SMBusLike | None,
        mock: MockBuses | None = None,
    ) -> None:
        self.servos = servos
        self.imu = imu
        self.light = light
        self.led = led
        self.pi = pi
        self.smbus = smbus
        self.mock = mock
        self.health = SensorHealth()

    def read_sensors(self) -> SensorReadings:
        """This tick's readings (None for absent or stale sensors); updates `health`."""
        acceleration = rotation = None
        health, imu, light = self.health, self.imu, self.light
        if imu is not None:
            sample = imu.read()
            stale = health.imu_stale = sample.stale
            if not stale:
                value = sample.value
                acceleration = value.acceleration
                rotation = value.rotation_rate
        light_level = None
        if light is not None:
            reading: LightReading = light.read()
            stale = health.light_stale = reading.stale
            if not stale:
                light_level = reading.level
        return SensorReadings(acceleration, rotation, light_level)

    def show(self, state: LifeLed) -> None:
        """Light the LED (if any); GPIO trouble never stops the loop."""
        led = self.led
        if led is not None:
            try:  # not contextlib.suppress, whose context object costs more every tick
                led.show(state)
            except Exception:
                return

    def relax(self) -> None:
        """Switch every servo's pulses off (best effort on a failing bus)."""
        with contextlib.suppress(Exception):
            self.servos.relax()

    def close(self) -> None:
        """Relax the servos, switch the LED off and release the buses."""
        self.relax()
        self.show(LifeLed.OFF)
        if self.smbus is not None:
            with contextlib.suppress(Exception):
                self.smbus.close()
        if self.pi is not None:
            with contextlib.suppress(Exception):
                self.pi.stop()


def mock_buses(hardware: HardwareConfig, clock: Callable[[], float]) -> MockBuses:
    """Emulated chips at the configured addresses (and a MockPi)."""
    chips: dict[str, object] = {}
    if hardware.servo_backend == "pca9685":
        chips["pca9685"] = MockPCA9685(hardware.pca9685_address)
    if hardware.imu == "mpu6050":
        chips["imu"] = MockMPU6050(hardware.imu_address, accel_noise_std=0.02, rng=1)
    if hardware.light == "bh1750":
        chips["light"] = MockBH1750(hardware.light_address, lux=MOCK_LIGHT_LUX, rng=2)
    elif hardware.light == "pcf8591":
        adc = MockPCF8591(hardware.light_address, rng=3)
        adc.set_voltage(hardware.pcf8591_channel, MOCK_PHOTOCELL_V)
        chips["light"] = adc
    smbus = MockSMBus(list(chips.values()), clock=clock, rng=4)  # type: ignore[arg-type]
    return MockBuses(smbus, MockPi(clock), chips)


def open_hardware(
    config: RobotConfig,
    mock: bool = False,
    pigpiod: tuple[str, int] | None = None,
    record: IO[str] | None = None,
    clock: Callable[[], float] = time.monotonic,
    sleep: Callable[[float], None] = time.sleep,
) -> RobotHardware:
    """Open the buses and set every device up; raises HalError naming what is wrong."""
    hw = config.hardware
    buses = mock_buses(hw, clock) if mock else None
    pi: PigpioLike | None = None
    if hw.uses_pigpio:
        if pigpiod is not None:
            pi = open_pigpio(*pigpiod)
        elif buses is not None:
            pi = buses.pi
        else:
            pi = open_pigpio(hw.pigpio_host, hw.pigpio_port)
    needs_i2c = hw.servo_backend == "pca9685" or hw.imu != "none" or hw.light != "none"
    smbus: SMBusLike | None = None
    if needs_i2c:
        smbus = buses.smbus if buses is not None else open_smbus(hw.i2c_bus)
    hardware = build_hardware(config, pi, smbus, record, clock, sleep)
    hardware.mock = buses
    return hardware


def build_hardware(
    config: RobotConfig,
    pi: PigpioLike | None,
    smbus: SMBusLike | None,
    record: IO[str] | None = None,
    clock: Callable[[], float] = time.monotonic,
    sleep: Callable[[float], None] = time.sleep,
) -> RobotHardware:
    """Set every device up on buses supplied by the caller (real, mock or the simulated twin)."""
    hw = config.hardware
    if hw.uses_pigpio and pi is None:
        raise HalError(f"{config.name}: the config needs pigpio but no pigpio bus was given")
    needs_i2c = hw.servo_backend == "pca9685" or hw.imu != "none" or hw.light != "none"
    if needs_i2c and smbus is None:
        raise HalError(f"{config.name}: the config needs I2C but no SMBus was given")
    backend: ServoBackend
    if hw.servo_backend == "pigpio":
        assert pi is not None
        backend = PigpioServos(pi, PIGPIO_GPIOS)
    else:
        assert smbus is not None
        pca = PCA9685(smbus, hw.pca9685_address, sleep=sleep)
        pca.setup()
        backend = PCA9685Servos(pca, sleep=sleep)
    if record is not None:
        start = clock()
        backend = RecordingBackend(backend, record, lambda: clock() - start)
    servos = ServoBank(
        backend,
        hw.calibrations,
        max_speed_rad_s=hw.max_speed_rad_s,
        ramp_time_s=hw.ramp_time_s,
        sleep=sleep,
    )
    imu = None
    if hw.imu == "mpu6050":
        assert smbus is not None
        imu = MPU6050(smbus, hw.imu_address, sleep=sleep)
        imu.setup()
    light: LightSensor | None = None
    if hw.light == "bh1750":
        assert smbus is not None
        light = BH1750(
            smbus,
            hw.light_address,
            full_scale_lux=hw.bh1750_full_scale_lux,
            sleep=sleep,
            clock=clock,
        )
    elif hw.light == "pcf8591":
        assert smbus is not None
        light = PCF8591Photocell(smbus, hw.light_address, hw.pcf8591_channel, sleep=sleep)
    if light is not None:
        light.setup()
    led = None
    if hw.led.enabled and pi is not None:
        led = StatusLed(pi, hw.led.pins)
        led.setup()
    return RobotHardware(servos, imu, light, led, pi, smbus)


def relax_directly(config: RobotConfig, pigpiod: tuple[str, int] | None = None) -> str:
    """Switch all servo pulses off through a connection of our own (the watchdog's way)."""
    hw = config.hardware
    if hw.servo_backend == "pigpio":
        host, port = pigpiod if pigpiod is not None else (hw.pigpio_host, hw.pigpio_port)
        pi = open_pigpio(host, port)
        try:
            for servo in hw.servos:
                pi.set_servo_pulsewidth(servo.calibration.channel, 0)
        finally:
            pi.stop()
        return f"pigpio {host}:{port}"
    bus = open_smbus(hw.i2c_bus)
    try:
        PCA9685(bus, hw.pca9685_address).all_off()
    finally:
        bus.close()
    return f"PCA9685 0x{hw.pca9685_address:02x} on /dev/i2c-{hw.i2c_bus}"
