"""NXP PCA9685: 16-channel, 12-bit PWM over I2C (the servo driver that also works on a Pi 5)."""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence

from firmware.hal.buses import DeviceError, SMBusLike
from firmware.hal.pins import PCA9685_ADDRESS

# Registers (datasheet names).
MODE1 = 0x00
MODE2 = 0x01
LED0_ON_L = 0x06  # channel n: ON_L, ON_H, OFF_L, OFF_H at LED0_ON_L + 4n
ALL_LED_ON_L = 0xFA
PRE_SCALE = 0xFE

# MODE1 bits.
MODE1_RESTART = 0x80  # bit 7
MODE1_EXTCLK = 0x40  # bit 6
MODE1_AI = 0x20  # bit 5: register auto-increment
MODE1_SLEEP = 0x10  # bit 4: oscillator off; PRE_SCALE is writable only now
MODE1_ALLCALL = 0x01
# MODE2 bits.
MODE2_OUTDRV = 0x04  # totem-pole outputs (what servo signal lines want)
# Bit 4 of ON_H / OFF_H: the channel is fully on / fully off.
LED_FULL = 0x10

CHANNELS = 16
STEPS = 4096
LED_REGISTERS_END = LED0_ON_L + 4 * CHANNELS  # one past LED15_OFF_H
# SMBus block writes carry at most 32 data bytes (smbus2's I2C_SMBUS_BLOCK_MAX): 8 channels.
BLOCK_MAX_BYTES = 32
BLOCK_MAX_CHANNELS = BLOCK_MAX_BYTES // 4
OSCILLATOR_HZ = 25e6
PRESCALE_MIN = 3
PRESCALE_MAX = 255
OSCILLATOR_SETTLE_S = 0.0005  # wait between waking and restarting
COUNTS_TABLE_MAX = 4096  # remembered pulse widths (servos use at most about 2000)


def prescale_for(frequency_hz: float, oscillator_hz: float = OSCILLATOR_HZ) -> int:
    """PRE_SCALE value for a PWM frequency: round(osc / (4096 f)) - 1 (121 at 50 Hz)."""
    prescale = round(oscillator_hz / (STEPS * frequency_hz)) - 1
    if not PRESCALE_MIN <= prescale <= PRESCALE_MAX:
        raise ValueError(
            f"PCA9685: {frequency_hz} Hz needs PRE_SCALE {prescale}, outside "
            f"{PRESCALE_MIN}..{PRESCALE_MAX}"
        )
    return prescale


def period_s(prescale: int, oscillator_hz: float = OSCILLATOR_HZ) -> float:
    """The PWM period that a PRE_SCALE value gives."""
    return STEPS * (prescale + 1) / oscillator_hz


def stagger_on(channel: int) -> int:
    """The ON count of a channel: rising edges 1/16 of the period apart."""
    return channel * STEPS // CHANNELS


_STAGGER_ON = tuple(stagger_on(channel) for channel in range(CHANNELS))
_FULL_OFF_BYTES = (0, 0, 0, LED_FULL)


def channel_register(channel: int) -> int:
    """Address of a channel's ON_L register."""
    if not 0 <= channel < CHANNELS:
        raise ValueError(f"PCA9685 channel {channel} is not 0..{CHANNELS - 1}")
    return LED0_ON_L + 4 * channel


class PCA9685:
    """One PCA9685 on an I2C bus; `setup()` configures it, then channels take pulse widths.

    Channels' rising edges are staggered by 1/16 of the period, so servos do not all draw
    their pulse current at the same instant. Raw methods raise OSError like the bus does.
    """

    def __init__(
        self,
        bus: SMBusLike,
        address: int = PCA9685_ADDRESS,
        frequency_hz: float = 50.0,
        oscillator_hz: float = OSCILLATOR_HZ,
        sleep: Callable[[float], None] = time.sleep,
    ) -> None:
        self.bus = bus
        self.address = address
        self.oscillator_hz = oscillator_hz  # real chips' oscillators are off by a few %
        self.prescale = prescale_for(frequency_hz, oscillator_hz)
        self._sleep = sleep
        self._counts: dict[float, int] = {}  # pulse width (us) -> counts, see pulse_counts_of
        self._counts_period = 0.0

    @property
    def period_s(self) -> float:
        """The actual PWM period given the integer prescale."""
        return period_s(self.prescale, self.oscillator_hz)

    def setup(self) -> None:
        """Sleep, set all outputs off, set the prescale, wake, restart; raises DeviceError."""
        where = f"PCA9685 at 0x{self.address:02x}"
        try:
            mode1 = self.bus.read_byte_data(self.address, MODE1)
            asleep = (mode1 & ~(MODE1_RESTART | MODE1_EXTCLK)) | MODE1_SLEEP | MODE1_AI
            self.bus.write_byte_data(self.address, MODE1, asleep)
            self.bus.write_byte_data(self.address, MODE2, MODE2_OUTDRV)
            self.bus.write_i2c_block_data(self.address, ALL_LED_ON_L, [0, 0, 0, LED_FULL])
            self.bus.write_byte_data(self.address, PRE_SCALE, self.prescale)
            awake = asleep & ~MODE1_SLEEP
            self.bus.write_byte_data(self.address, MODE1, awake)
            self._sleep(OSCILLATOR_SETTLE_S)
            self.bus.write_byte_data(self.address, MODE1, awake | MODE1_RESTART)
            prescale = self.bus.read_byte_data(self.address, PRE_SCALE)
            mode1 = self.bus.read_byte_data(self.address, MODE1)
        except OSError as error:
            raise DeviceError(
                f"{where} does not answer ({error}): check wiring and address"
            ) from error
        if prescale != self.prescale:
            raise DeviceError(
                f"{where}: PRE_SCALE reads 0x{prescale:02x} after writing 0x{self.prescale:02x}"
            )
        if mode1 & MODE1_SLEEP:
            raise DeviceError(f"{where}: still asleep after setup (MODE1 0x{mode1:02x})")

    def pulse_counts(self, pulse_us: float) -> int:
        """The number of 1/4096-period steps nearest to a pulse width."""
        counts = round(pulse_us * 1e-6 / self.period_s * STEPS)
        return min(max(counts, 0), STEPS - 1)

    def pulse_counts_of(self, pulses_us: Sequence[float]) -> list[int]:
        """`pulse_counts` of several pulse widths, remembered per width.

        Servo pulses are whole microseconds in a calibrated range, so after the first
        ticks each tick's conversion is a table look-up. The table is kept for the current
        period (prescale and oscillator) and restarted when it grows past COUNTS_TABLE_MAX.
        """
        period = self.period_s
        table = self._counts
        if period != self._counts_period:
            table.clear()
            self._counts_period = period
        try:
            return [table[pulse] for pulse in pulses_us]
        except KeyError:
            if len(table) > COUNTS_TABLE_MAX:
                table.clear()
            for pulse in pulses_us:
                if pulse not in table:
                    table[pulse] = self.pulse_counts(pulse)
            return [table[pulse] for pulse in pulses_us]

    def set_pwm(self, channel: int, on: int, off: int) -> None:
        """Write a channel's ON and OFF counts (0..4095) in one block write."""
        register = channel_register(channel)
        data = [on & 0xFF, (on >> 8) & 0x0F, off & 0xFF, (off >> 8) & 0x0F]
        self.bus.write_i2c_block_data(self.address, register, data)

    def set_pulse_us(self, channel: int, pulse_us: float) -> None:
        """Send pulses of `pulse_us` on a channel (rising edge staggered per channel)."""
        on = stagger_on(channel)
        self.set_pwm(channel, on, (on + self.pulse_counts(pulse_us)) % STEPS)

    def set_channels(self, first_channel: int, counts: Sequence[int | None]) -> None:
        """Set consecutive channels (counts high per period, None = full off) in ONE write.

        An auto-increment block write from the first channel's ON_L: the bytes are the ones
        `set_pwm`/`set_full_off` would write channel by channel, and with MODE2.OCH clear the
        chip switches all of them at the transaction's STOP. At most BLOCK_MAX_CHANNELS.
        """
        if not 1 <= len(counts) <= BLOCK_MAX_CHANNELS:
            raise ValueError(
                f"PCA9685.set_channels: {len(counts)} channels, expected 1..{BLOCK_MAX_CHANNELS}"
            )
        if not 0 <= first_channel <= CHANNELS - len(counts):
            raise ValueError(
                f"PCA9685.set_channels: channels {first_channel}.."
                f"{first_channel + len(counts) - 1} are not within 0..{CHANNELS - 1}"
            )
        data: list[int] = []
        for channel, count in enumerate(counts, first_channel):
            if count is None:
                data += _FULL_OFF_BYTES
            else:
                on = _STAGGER_ON[channel]
                off = (on + count) % STEPS
                data += (on & 0xFF, (on >> 8) & 0x0F, off & 0xFF, (off >> 8) & 0x0F)
        self.bus.write_i2c_block_data(self.address, LED0_ON_L + 4 * first_channel, data)

    def set_full_off(self, channel: int) -> None:
        """Stop a channel's pulses (the output stays low: the servo goes limp)."""
        self.bus.write_i2c_block_data(self.address, channel_register(channel), [0, 0, 0, LED_FULL])

    def all_off(self) -> None:
        """Stop every channel's pulses with one write."""
        self.bus.write_i2c_block_data(self.address, ALL_LED_ON_L, [0, 0, 0, LED_FULL])
