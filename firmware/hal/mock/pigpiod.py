"""A loopback fake of the pigpio daemon: the REAL pigpio client talks to it over TCP.

pigpiod keeps sending servo pulses after its client dies, and so does this fake: that is what
lets tests kill -9 the firmware and watch the separate watchdog switch the pulses off. The
socket protocol is pigpio's: each command is 16 bytes, four little-endian uint32 (cmd, p1, p2,
p3 = length of extension bytes that follow), each answer 16 bytes with the signed result in
the last four. Servo, mode and level commands are emulated (with pigpiod's range checks);
every servo pulse change is appended to a CSV log `time_s,gpio,pulse_us` (time.monotonic,
which is the same clock in every process), flushed per line.

Run: `python -m firmware.hal.mock.pigpiod --port 0 --port-file PORT --log pulses.csv`.
"""

from __future__ import annotations

import argparse
import contextlib
import signal
import socket
import socketserver
import struct
import sys
import threading
import time
from pathlib import Path
from typing import IO

# pigpio socket command numbers (pigpio.py _PI_CMD_*).
CMD_MODES = 0
CMD_WRITE = 4
CMD_SERVO = 8
CMD_BR1 = 10
CMD_TICK = 16
CMD_HWVER = 17
CMD_NC = 21
CMD_PIGPV = 26
CMD_GPW = 84
CMD_NOIB = 99
# pigpio error codes.
PI_BAD_USER_GPIO = -2
PI_BAD_GPIO = -3
PI_BAD_MODE = -4
PI_BAD_LEVEL = -5
PI_BAD_PULSEWIDTH = -7
PI_UNKNOWN_COMMAND = -88
PI_NOT_SERVO_GPIO = -93

HARDWARE_REVISION = 0xA02082  # a Raspberry Pi 3 B
PIGPIO_VERSION = 79
COMMAND = struct.Struct("<IIII")


class PigpiodState:
    """The emulated GPIOs shared by every connection, and the pulse log."""

    def __init__(self, log: IO[str] | None = None) -> None:
        self._lock = threading.Lock()
        self._log = log
        self.servo: dict[int, int] = {}
        self.modes: dict[int, int] = {}
        self.levels: dict[int, int] = {}
        self._next_handle = 0
        if log is not None:
            log.write("time_s,gpio,pulse_us\n")
            log.flush()

    def _record(self, gpio: int, pulse_us: int) -> None:
        if self._log is not None:
            self._log.write(f"{time.monotonic():.6f},{gpio},{pulse_us}\n")
            self._log.flush()

    def command(self, cmd: int, p1: int, p2: int) -> int:
        """The result pigpiod would give for one command."""
        with self._lock:
            return self._command(cmd, p1, p2)

    def _command(self, cmd: int, p1: int, p2: int) -> int:
        if cmd == CMD_SERVO:
            if not 0 <= p1 < 32:
                return PI_BAD_USER_GPIO
            if p2 != 0 and not 500 <= p2 <= 2500:
                return PI_BAD_PULSEWIDTH
            if p2 == 0:
                self.servo.pop(p1, None)
            else:
                self.servo[p1] = p2
            self.modes[p1] = 1
            self._record(p1, p2)
            return 0
        if cmd == CMD_GPW:
            if not 0 <= p1 < 32:
                return PI_BAD_USER_GPIO
            return self.servo.get(p1, PI_NOT_SERVO_GPIO)
        if cmd == CMD_MODES:
            if not 0 <= p1 < 54:
                return PI_BAD_GPIO
            if not 0 <= p2 < 8:
                return PI_BAD_MODE
            self.modes[p1] = p2
            return 0
        if cmd == CMD_WRITE:
            if not 0 <= p1 < 54:
                return PI_BAD_GPIO
            if p2 not in (0, 1):
                return PI_BAD_LEVEL
            if self.servo.pop(p1, None) is not None:
                self._record(p1, 0)
            self.modes[p1] = 1
            self.levels[p1] = p2
            return 0
        if cmd == CMD_BR1:
            return sum(level << gpio for gpio, level in self.levels.items() if gpio < 32)
        if cmd == CMD_TICK:
            return int(time.monotonic() * 1e6) & 0x7FFFFFFF
        if cmd == CMD_HWVER:
            return HARDWARE_REVISION
        if cmd == CMD_PIGPV:
            return PIGPIO_VERSION
        if cmd == CMD_NOIB:
            self._next_handle += 1
            return self._next_handle
        return PI_UNKNOWN_COMMAND

    def pulse_us(self, gpio: int) -> int:
        """The pulse width a GPIO sends now (0 = none)."""
        with self._lock:
            return self.servo.get(gpio, 0)


def _receive(connection: socket.socket, count: int) -> bytes | None:
    data = b""
    while len(data) < count:
        chunk = connection.recv(count - len(data))
        if not chunk:
            return None
        data += chunk
    return data


class _Handler(socketserver.BaseRequestHandler):
    server: _Server

    def handle(self) -> None:
        connection: socket.socket = self.request
        with contextlib.suppress(OSError):
            while True:
                frame = _receive(connection, COMMAND.size)
                if frame is None:
                    return
                cmd, p1, p2, p3 = COMMAND.unpack(frame)
                if p3 and _receive(connection, p3) is None:
                    return
                if cmd == CMD_NC:
                    return  # closing a notification handle: pigpiod sends nothing back
                result = self.server.state.command(cmd, p1, p2)
                connection.sendall(COMMAND.pack(cmd, p1, p2, result & 0xFFFFFFFF))


class _Server(socketserver.ThreadingTCPServer):
    daemon_threads = True
    allow_reuse_address = True

    def __init__(self, address: tuple[str, int], state: PigpiodState) -> None:
        self.state = state
        super().__init__(address, _Handler)


class MockPigpiod:
    """A fake pigpiod on loopback, in a background thread (`with MockPigpiod() as d: d.port`)."""

    def __init__(self, port: int = 0, log: IO[str] | None = None) -> None:
        self.state = PigpiodState(log)
        self._server = _Server(("127.0.0.1", port), self.state)
        self.port: int = self._server.server_address[1]
        self._thread = threading.Thread(target=self._server.serve_forever, daemon=True)

    def start(self) -> MockPigpiod:
        """Start answering."""
        self._thread.start()
        return self

    def stop(self) -> None:
        """Stop answering and close the socket."""
        self._server.shutdown()
        self._server.server_close()

    def __enter__(self) -> MockPigpiod:
        return self.start()

    def __exit__(self, *exc: object) -> None:
        self.stop()


def main(argv: list[str] | None = None) -> int:
    """Run a fake pigpiod in the foreground until SIGTERM / Ctrl-C."""
    parser = argparse.ArgumentParser(prog="python -m firmware.hal.mock.pigpiod")
    parser.add_argument("--port", type=int, default=8888, help="TCP port (0: any free one)")
    parser.add_argument("--port-file", type=Path, help="write the port number here once ready")
    parser.add_argument("--log", type=Path, help="append every pulse change to this CSV")
    args = parser.parse_args(argv)
    log = args.log.open("w", encoding="utf-8") if args.log else None
    daemon = MockPigpiod(args.port, log)
    if args.port_file:
        temp = args.port_file.with_suffix(".tmp")
        temp.write_text(f"{daemon.port}\n")
        temp.replace(args.port_file)
    print(f"mock pigpiod on 127.0.0.1:{daemon.port}", file=sys.stderr, flush=True)
    stop = threading.Event()
    signal.signal(signal.SIGTERM, lambda signum, frame: stop.set())
    daemon.start()
    try:
        while not stop.wait(0.5):
            pass
    except KeyboardInterrupt:
        pass
    finally:
        daemon.stop()
        if log is not None:
            log.close()
    return 0


if __name__ == "__main__":
    sys.exit(main())
