"""The two bus interfaces every driver talks to, their openers, and an I2C scan.

Drivers never import a hardware library: they take a bus object. The real ones come from
`open_pigpio` and `open_smbus` (the only places pigpio and smbus2 are imported); the mocks
and the simulated twin are bus objects with the same methods.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Protocol

# pigpio's GPIO mode for an output pin (pigpio.OUTPUT), so drivers need not import pigpio.
PIGPIO_OUTPUT = 1

# Addresses an I2C scan probes (i2cdetect's default range; the rest are reserved).
SCAN_FIRST_ADDRESS = 0x03
SCAN_LAST_ADDRESS = 0x77


class HalError(Exception):
    """A hardware problem the robot's operator has to fix (wiring, daemon, chip)."""


class BusOpenError(HalError):
    """A bus could not be opened (no daemon, no /dev/i2c-N, no permission, no library)."""


class DeviceError(HalError):
    """A chip is absent, of an unexpected kind, or rejected its configuration."""


class PigpioLike(Protocol):
    """The part of `pigpio.pi` the drivers use (same names and arguments)."""

    connected: bool

    def set_mode(self, gpio: int, mode: int) -> int:
        """Set a GPIO's mode (PIGPIO_OUTPUT for the LED pins)."""
        ...

    def write(self, gpio: int, level: int) -> int:
        """Drive a GPIO low (0) or high (1); stops servo pulses on that GPIO."""
        ...

    def set_servo_pulsewidth(self, user_gpio: int, pulsewidth: int) -> int:
        """Start 50 Hz servo pulses of `pulsewidth` us (500..2500) on a GPIO; 0 = off."""
        ...

    def get_servo_pulsewidth(self, user_gpio: int) -> int:
        """The pulse width (us) being sent on a GPIO."""
        ...

    def stop(self) -> None:
        """Release the connection to the daemon."""
        ...


class SMBusLike(Protocol):
    """The part of `smbus2.SMBus` the drivers use (same names and arguments)."""

    def read_byte(self, i2c_addr: int) -> int:
        """One byte read without a register (a plain I2C read)."""
        ...

    def write_byte(self, i2c_addr: int, value: int) -> None:
        """One byte written without a register (a command)."""
        ...

    def read_byte_data(self, i2c_addr: int, register: int) -> int:
        """Write the register byte, then read one byte."""
        ...

    def write_byte_data(self, i2c_addr: int, register: int, value: int) -> None:
        """Write the register byte and one value byte."""
        ...

    def read_i2c_block_data(self, i2c_addr: int, register: int, length: int) -> list[int]:
        """Write the register byte, then read `length` (at most 32) bytes."""
        ...

    def write_i2c_block_data(self, i2c_addr: int, register: int, data: Sequence[int]) -> None:
        """Write the register byte followed by `data` (at most 32 bytes)."""
        ...

    def close(self) -> None:
        """Close the bus device."""
        ...


def open_pigpio(host: str = "localhost", port: int = 8888) -> PigpioLike:
    """Connect to the pigpio daemon; raises BusOpenError when it is not running."""
    try:
        import pigpio
    except ImportError as error:
        raise BusOpenError(
            "pigpio is not installed: pip install 'triangle-of-life[robot]'"
        ) from error
    pi: PigpioLike = pigpio.pi(host, port, show_errors=False)
    if not pi.connected:
        raise BusOpenError(
            f"cannot connect to the pigpio daemon at {host}:{port}: is pigpiod running? "
            "(sudo systemctl enable --now pigpiod). pigpiod does not run on a Raspberry Pi 5: "
            "drive the servos through a PCA9685 there."
        )
    return pi


def open_smbus(bus_number: int = 1) -> SMBusLike:
    """Open /dev/i2c-<bus_number>; raises BusOpenError with the usual fix."""
    try:
        import smbus2
    except ImportError as error:
        raise BusOpenError(
            "smbus2 is not installed: pip install 'triangle-of-life[robot]'"
        ) from error
    device = f"/dev/i2c-{bus_number}"
    try:
        bus: SMBusLike = smbus2.SMBus(bus_number)
    except FileNotFoundError as error:
        raise BusOpenError(
            f"{device} does not exist: enable I2C (raspi-config > Interface Options > I2C)"
        ) from error
    except PermissionError as error:
        raise BusOpenError(
            f"no permission to open {device}: add the user to the i2c group"
        ) from error
    return bus


def i2c_scan(bus: SMBusLike) -> list[int]:
    """Addresses in 0x03..0x77 that acknowledge a one-byte read (like `i2cdetect -r`)."""
    found = []
    for address in range(SCAN_FIRST_ADDRESS, SCAN_LAST_ADDRESS + 1):
        try:
            bus.read_byte(address)
        except OSError:
            continue
        found.append(address)
    return found
