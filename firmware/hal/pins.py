"""The robot's default wiring: servo GPIOs, LED pins, I2C bus and chip addresses, in ONE place.

Defaults are those of the 2016 proof-of-concept robot (FACTS §7); GPIO numbers are BCM.
The hat PCB's schematic is checked against this module.
"""

from __future__ import annotations

from dataclasses import dataclass, field

I2C_BUS = 1
# BCM GPIOs of the I2C-1 bus (SDA, SCL): never usable for servos or LEDs.
I2C1_GPIOS = (2, 3)
# GPIOs with hardware PWM (the rest get pigpio's DMA-timed pulses).
HARDWARE_PWM_GPIOS = (12, 13, 18, 19)
# pigpio's user GPIOs.
USER_GPIO_RANGE = range(32)

PCA9685_ADDRESS = 0x40
MPU6050_ADDRESS = 0x68
MPU6050_ADDRESS_AD0_HIGH = 0x69
BH1750_ADDRESS = 0x23
BH1750_ADDRESS_ADDR_HIGH = 0x5C
PCF8591_ADDRESS = 0x48
PCF8591_PHOTOCELL_CHANNEL = 0

SERVO_GPIOS_2016 = (17, 18, 27, 22, 23, 24, 10, 9, 25)


@dataclass(frozen=True)
class RgbPins:
    """GPIOs of an RGB status LED and whether a low level lights it."""

    red: int = 15
    green: int = 14
    blue: int = 4
    active_low: bool = True

    @property
    def gpios(self) -> tuple[int, int, int]:
        """The three GPIOs in (red, green, blue) order."""
        return (self.red, self.green, self.blue)


@dataclass(frozen=True)
class PinMap:
    """Every GPIO and I2C address a robot uses; checked for clashes on construction."""

    servo_gpios: tuple[int, ...] = SERVO_GPIOS_2016
    status_led: RgbPins = field(default_factory=RgbPins)
    i2c_bus: int = I2C_BUS
    pca9685_address: int = PCA9685_ADDRESS
    mpu6050_address: int = MPU6050_ADDRESS
    bh1750_address: int = BH1750_ADDRESS
    pcf8591_address: int = PCF8591_ADDRESS
    pcf8591_channel: int = PCF8591_PHOTOCELL_CHANNEL

    def __post_init__(self) -> None:
        problems = pin_problems(self)
        if problems:
            raise ValueError("pin map: " + "; ".join(problems))


def pin_problems(pins: PinMap) -> list[str]:
    """Everything wrong with a pin map, one message per problem (empty when it is fine)."""
    problems = []
    gpios = [*pins.servo_gpios, *pins.status_led.gpios]
    for gpio in gpios:
        if gpio not in USER_GPIO_RANGE:
            problems.append(f"GPIO {gpio} is not a user GPIO (0..31)")
        elif gpio in I2C1_GPIOS:
            problems.append(f"GPIO {gpio} is an I2C-1 pin")
    duplicates = sorted({g for g in gpios if gpios.count(g) > 1})
    if duplicates:
        problems.append(f"GPIOs used twice: {duplicates}")
    addresses = {
        "pca9685_address": pins.pca9685_address,
        "mpu6050_address": pins.mpu6050_address,
        "bh1750_address": pins.bh1750_address,
        "pcf8591_address": pins.pcf8591_address,
    }
    for name, address in addresses.items():
        if not 0x03 <= address <= 0x77:
            problems.append(f"{name} 0x{address:02x} is outside 0x03..0x77")
    values = list(addresses.values())
    shared = sorted({a for a in values if values.count(a) > 1})
    if shared:
        problems.append("I2C addresses used twice: " + ", ".join(f"0x{a:02x}" for a in shared))
    if not 0 <= pins.pcf8591_channel <= 3:
        problems.append(f"pcf8591_channel {pins.pcf8591_channel} is not 0..3")
    return problems
