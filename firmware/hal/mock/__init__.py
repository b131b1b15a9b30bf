"""The hal's mocks in one place: register-level chips on a fake SMBus, a fake pigpio, a clock.

`pigpiod.py` (a loopback fake pigpio daemon, `python -m firmware.hal.mock.pigpiod`) is
not imported here: it is a program of its own.
"""

from firmware.hal.mock.chips import MockBH1750, MockMPU6050, MockPCA9685, MockPCF8591
from firmware.hal.mock.clock import ManualClock
from firmware.hal.mock.pi import MockPi, MockPigpioError
from firmware.hal.mock.smbus import EmulatedChip, MockSMBus

__all__ = [
    "EmulatedChip",
    "ManualClock",
    "MockBH1750",
    "MockMPU6050",
    "MockPCA9685",
    "MockPCF8591",
    "MockPi",
    "MockPigpioError",
    "MockSMBus",
]
