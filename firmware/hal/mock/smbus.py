"""A fake `smbus2.SMBus` hosting emulated chips at register level, with fault injection.

Each SMBus call is one I2C transaction, split into what the chip sees: a write of bytes
(the register byte first, for register calls) and/or a read of n bytes. Addresses with no
chip NACK (OSError 121) like on a real bus. Faults: NACKs for the next n transactions or
with a probability, and a stuck bus (OSError 110 on every transaction until cleared).
With `log=False` no transaction is recorded (the twin: a long run would grow the log without
bound); a chip with `read_block` / `write_block` answers a register block transfer in one call.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Protocol, runtime_checkable

import numpy as np

from firmware.hal.i2c_retry import EREMOTEIO, ETIMEDOUT

EBADF = 9
BLOCK_MAX = 32  # smbus2's I2C_SMBUS_BLOCK_MAX


class EmulatedChip(Protocol):
    """A chip on the mock bus, seen as raw I2C writes and reads."""

    @property
    def address(self) -> int:
        """The chip's 7-bit I2C address."""
        ...

    def i2c_write(self, data: Sequence[int], now: float) -> None:
        """One write transaction's bytes."""
        ...

    def i2c_read(self, length: int, now: float) -> list[int]:
        """One read transaction of `length` bytes."""
        ...


@runtime_checkable
class BlockReader(Protocol):
    """A chip that answers a register write then a block read in one call (a fast path)."""

    def read_block(self, register: int, length: int) -> list[int]:
        """What i2c_write([register]) then i2c_read(length) would give."""
        ...


@runtime_checkable
class BlockWriter(Protocol):
    """A chip that takes a register byte and data in one call (a fast path)."""

    def write_block(self, register: int, data: Sequence[int], clock: Callable[[], float]) -> None:
        """What i2c_write([register, *data], clock()) would do; clock() only if it matters."""
        ...


@dataclass(frozen=True)
class Transaction:
    """One SMBus call that reached a chip: its name, address, register, bytes and time."""

    op: str
    address: int
    register: int | None
    data: tuple[int, ...]
    time: float


class MockSMBus:
    """Stands in for `smbus2.SMBus(1)`; chips are attached by address."""

    def __init__(
        self,
        chips: Sequence[EmulatedChip] = (),
        clock: Callable[[], float] = time.monotonic,
        rng: np.random.Generator | int | None = 0,
        log: bool = True,
    ) -> None:
        self._clock = clock
        self._rng = np.random.default_rng(rng)
        self.chips: dict[int, EmulatedChip] = {}
        self._block_readers: dict[int, Callable[[int, int], list[int]]] = {}
        self._block_writers: dict[
            int, Callable[[int, Sequence[int], Callable[[], float]], None]
        ] = {}
        self.log: list[Transaction] = []
        self._logging = log
        self.closed = False
        self.stuck = False
        self._nack_next: dict[int | None, int] = {}
        self._nack_probability: dict[int | None, float] = {}
        for chip in chips:
            self.attach(chip)

    def attach(self, chip: EmulatedChip) -> None:
        """Put a chip on the bus."""
        if chip.address in self.chips:
            raise ValueError(f"MockSMBus: address 0x{chip.address:02x} is already taken")
        self.chips[chip.address] = chip
        if isinstance(chip, BlockReader):
            self._block_readers[chip.address] = chip.read_block
        if isinstance(chip, BlockWriter):
            self._block_writers[chip.address] = chip.write_block

    def detach(self, address: int) -> None:
        """Take a chip off the bus (it then NACKs)."""
        del self.chips[address]
        self._block_readers.pop(address, None)
        self._block_writers.pop(address, None)

    # Fault injection.

    def nack_next(self, count: int, address: int | None = None) -> None:
        """The next `count` transactions (to `address`, or to any) are not acknowledged."""
        self._nack_next[address] = self._nack_next.get(address, 0) + count

    def nack_with_probability(self, probability: float, address: int | None = None) -> None:
        """Each transaction (to `address`, or to any) NACKs with this probability."""
        if not 0.0 <= probability <= 1.0:
            raise ValueError(f"MockSMBus: probability {probability} is not 0..1")
        self._nack_probability[address] = probability

    def stick(self) -> None:
        """Hang the bus: every transaction times out (OSError 110) until `unstick`."""
        self.stuck = True

    def unstick(self) -> None:
        """Release a hung bus."""
        self.stuck = False

    def clear_faults(self) -> None:
        """Remove every injected fault."""
        self.stuck = False
        self._nack_next.clear()
        self._nack_probability.clear()

    # The transaction machinery.

    def _begin(self, address: int) -> EmulatedChip:
        if self.closed:
            raise OSError(EBADF, "Bad file descriptor")
        if not 0 <= address <= 0x7F:
            raise ValueError(f"MockSMBus: address {address} is not a 7-bit address")
        if self.stuck:
            raise OSError(ETIMEDOUT, "Connection timed out")
        for key in (address, None):
            if self._nack_next.get(key, 0) > 0:
                self._nack_next[key] -= 1
                raise OSError(EREMOTEIO, "Remote I/O error")
        for key in (address, None):
            probability = self._nack_probability.get(key, 0.0)
            if probability > 0.0 and self._rng.random() < probability:
                raise OSError(EREMOTEIO, "Remote I/O error")
        chip = self.chips.get(address)
        if chip is None:
            raise OSError(EREMOTEIO, "Remote I/O error")
        return chip

    def _record(self, op: str, address: int, register: int | None, data: Sequence[int]) -> None:
        if self._logging:
            self.log.append(Transaction(op, address, register, tuple(data), self._clock()))

    @staticmethod
    def _check_bytes(values: Sequence[int]) -> None:
        for value in values:
            if not 0 <= value <= 0xFF:
                raise ValueError(f"MockSMBus: {value} is not a byte")

    @staticmethod
    def _check_length(length: int) -> None:
        if length > BLOCK_MAX:
            raise ValueError(f"Desired block length over {BLOCK_MAX} bytes")
        if length < 1:
            raise ValueError(f"MockSMBus: block length {length} must be >= 1")

    # SMBusLike.

    def read_byte(self, i2c_addr: int) -> int:
        """A plain one-byte read."""
        chip = self._begin(i2c_addr)
        (value,) = chip.i2c_read(1, self._clock())
        self._record("read_byte", i2c_addr, None, [value])
        return value

    def write_byte(self, i2c_addr: int, value: int) -> None:
        """A plain one-byte write (a command)."""
        self._check_bytes([value])
        chip = self._begin(i2c_addr)
        chip.i2c_write([value], self._clock())
        self._record("write_byte", i2c_addr, None, [value])

    def read_byte_data(self, i2c_addr: int, register: int) -> int:
        """Write the register byte, then read one byte."""
        self._check_bytes([register])
        chip = self._begin(i2c_addr)
        chip.i2c_write([register], self._clock())
        (value,) = chip.i2c_read(1, self._clock())
        self._record("read_byte_data", i2c_addr, register, [value])
        return value

    def write_byte_data(self, i2c_addr: int, register: int, value: int) -> None:
        """Write the register byte and one value byte."""
        self._check_bytes([register, value])
        chip = self._begin(i2c_addr)
        chip.i2c_write([register, value], self._clock())
        self._record("write_byte_data", i2c_addr, register, [value])

    def read_i2c_block_data(self, i2c_addr: int, register: int, length: int) -> list[int]:
        """Write the register byte, then read `length` bytes."""
        self._check_bytes([register])
        self._check_length(length)
        chip = self._begin(i2c_addr)
        reader = self._block_readers.get(i2c_addr)
        if reader is not None:
            data = reader(register, length)
        else:
            chip.i2c_write([register], self._clock())
            data = chip.i2c_read(length, self._clock())
        self._record("read_i2c_block_data", i2c_addr, register, data)
        return data

    def write_i2c_block_data(self, i2c_addr: int, register: int, data: Sequence[int]) -> None:
        """Write the register byte followed by the data bytes."""
        self._check_bytes([register, *data])
        self._check_length(len(data))
        chip = self._begin(i2c_addr)
        writer = self._block_writers.get(i2c_addr)
        if writer is not None:
            writer(register, data, self._clock)
        else:
            chip.i2c_write([register, *data], self._clock())
        self._record("write_i2c_block_data", i2c_addr, register, data)

    def close(self) -> None:
        """Close the bus (later calls fail with EBADF)."""
        self.closed = True
