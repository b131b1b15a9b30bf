"""selftest and calibrate on the mocks; the operator's answers come from an input stream."""

from __future__ import annotations

import contextlib
import io
import math
import os
import pwd
import shutil
import signal
import stat
import subprocess
import sys
import tempfile
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest

import firmware.cli
from firmware.cli import main
from firmware.config import RobotConfig, load_config
from firmware.hal.mock.chips import MockPCA9685
from firmware.runtime.hardware import RobotHardware, open_hardware
from tests.firmware.test_firmware_hil import ROOT, _firmware, _heartbeat_running, _write
from tests.waiting import SAFETY_TIMEOUT_S, wait_until

NOBODY = 65534  # Debian's nobody:nogroup


def test_selftest_reports_the_chips_and_moves(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    config = _write(tmp_path)
    assert main(["selftest", "--config", str(config), "--mock", "--move"], io.StringIO("\n")) == 0
    out = capsys.readouterr().out
    assert "I2C bus 1: 0x40 0x48 0x68" in out
    assert "IMU MPU-6050 at 0x68: accel" in out
    assert "light (pcf8591) at 0x48: level 0.498, raw 128" in out
    assert "T pose" in out and "selftest passed" in out


class _Operator:
    """Answers, noting first what the servos and the PCA9685 do while it is asked."""

    def __init__(self, opened: list[RobotHardware], answer: str) -> None:
        self.lines = io.StringIO(answer)
        self.opened = opened
        self.seen: list[tuple[bool, list[float], list[float | None]]] = []

    def readline(self) -> str:
        hardware = self.opened[-1]
        assert hardware.mock is not None
        chip = hardware.mock.chips["pca9685"]
        assert isinstance(chip, MockPCA9685)
        pulses = [chip.pulse_us(c.channel) for c in hardware.servos.calibrations]
        self.seen.append((hardware.servos.relaxed, hardware.servos.positions.tolist(), pulses))
        return self.lines.readline()


@pytest.mark.parametrize("answer", ["\n", ""], ids=["enter", "end-of-input"])
def test_selftest_move_holds_the_t_pose_until_enter(
    tmp_path: Path,
    monkeypatch: pytest.MonkeyPatch,
    capsys: pytest.CaptureFixture[str],
    answer: str,
) -> None:
    """The horns are fitted in the T pose (docs/build-a-robot.md): it holds until Enter."""
    opened: list[RobotHardware] = []

    def keep(config: RobotConfig, *args: Any) -> RobotHardware:
        opened.append(open_hardware(config, *args))
        return opened[-1]

    monkeypatch.setattr(firmware.cli, "open_hardware", keep)
    config = _write(tmp_path)
    operator = _Operator(opened, answer)
    assert main(["selftest", "--config", str(config), "--mock", "--move"], operator) == 0
    assert len(operator.seen) == 1
    relaxed, positions, pulses = operator.seen[0]
    assert not relaxed and positions == [0.0, 0.0, 0.0]
    zero_pulses = [round(c.calibration.pulse_us(0.0)) for c in load_config(config).hardware.servos]
    assert pulses == pytest.approx(zero_pulses, abs=5.0)  # 4.9 us per PCA9685 step at 50 Hz
    assert opened[-1].servos.relaxed
    out = capsys.readouterr().out
    assert "press Enter to relax the servos" in out and "servos relaxed" in out


def test_selftest_and_calibrate_refuse_while_the_firmware_drives_the_servos(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    config = _write(tmp_path)
    before = config.read_text()
    process = _firmware(config, "--mock")
    try:
        wait_until(lambda: _heartbeat_running(tmp_path), "the firmware to tick")
        assert main(["selftest", "--config", str(config), "--mock"], io.StringIO()) == 2
        err = capsys.readouterr().err
        assert f"tol-firmware run (pid {process.pid})" in err
        assert "sudo systemctl stop tol-firmware" in err
        answers = io.StringIO("+\nq\n")
        assert main(["calibrate", "--config", str(config), "--mock"], answers) == 2
        assert "sudo systemctl stop tol-firmware" in capsys.readouterr().err
        assert config.read_text() == before
    finally:
        process.send_signal(signal.SIGTERM)
        assert process.wait(timeout=SAFETY_TIMEOUT_S) == 0
    assert main(["selftest", "--config", str(config), "--mock"], io.StringIO()) == 0


COMMENTED = """\
# spider9's config, edited by hand: keep these notes
name = "hil"  # the robot's name
marker_id = 5

[hardware]
servo_backend = "pca9685"
light = "pcf8591"

[hardware.led]
enabled = false

[[hardware.servos]]
channel = 0
pulse_at_minus_us = 900.0   # measured with the scope
pulse_at_zero_us = 1500.0
pulse_at_plus_us = 2100.0

# the front right leg
[[hardware.servos]]
channel = 1
inverted = true  # mounted upside down

[[hardware.servos]]
channel = 5
trim_deg = 5.0

[paths]
checkpoint = "checkpoint.json"
log = "firmware.log"
heartbeat = "heartbeat"
"""


def test_calibrate_edits_the_file_in_place_keeping_comments_owner_and_mode(
    tmp_path: Path,
) -> None:
    config = tmp_path / "robot.toml"
    config.write_text(COMMENTED)
    config.chmod(0o640)
    if os.geteuid() == 0:  # as the service's user would own it
        os.chown(config, NOBODY, NOBODY)
    before = config.stat()
    answers = io.StringIO("+\n+\n\n-3.5\ni\n\nq\n")
    assert main(["calibrate", "--config", str(config), "--mock"], answers) == 0
    expected = COMMENTED.replace(
        "pulse_at_plus_us = 2100.0\n", "pulse_at_plus_us = 2100.0\ntrim_deg = 2.0\n"
    ).replace(
        "inverted = true  # mounted upside down\n",
        "inverted = false  # mounted upside down\ntrim_deg = -3.5\n",
    )
    assert config.read_text() == expected
    after = config.stat()
    assert (after.st_uid, after.st_gid) == (before.st_uid, before.st_gid)
    assert stat.S_IMODE(after.st_mode) == 0o640
    assert sorted(p.name for p in tmp_path.iterdir() if p.name.endswith(".tmp")) == []


@pytest.fixture
def shared_folder() -> Iterator[Path]:
    """A folder outside pytest's private tmp, so that another user can reach it."""
    folder = Path(tempfile.mkdtemp(prefix="tol-calibrate-"))
    try:
        yield folder
    finally:
        folder.chmod(0o755)
        shutil.rmtree(folder)


@contextlib.contextmanager
def _acting_as(uid: int) -> Iterator[None]:
    """Root acting as another user (effective ids) for a while; nothing to do for that user."""
    if os.geteuid() == uid:
        yield
        return
    os.setegid(uid)
    os.seteuid(uid)
    try:
        yield
    finally:
        os.seteuid(0)
        os.setegid(0)


def test_calibrate_says_how_before_moving_when_the_folder_is_not_writable(
    shared_folder: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """Today's install: /etc/tol-firmware is root's, robot.toml the service user's."""
    config = _write(shared_folder)
    before = config.read_text()
    user = NOBODY if os.geteuid() == 0 else os.geteuid()
    os.chown(config, user, user if os.geteuid() == 0 else os.getegid())
    shared_folder.chmod(0o555)
    with _acting_as(user):
        status = main(["calibrate", "--config", str(config), "--mock"], io.StringIO("+\nq\n"))
    captured = capsys.readouterr()
    assert status == 2, captured.err
    name = pwd.getpwuid(user).pw_name
    assert f"its folder {shared_folder} is not writable by {name}" in captured.err
    assert f"sudo chown {name} {shared_folder}" in captured.err
    assert f"sudo tol-firmware calibrate --config {config}" in captured.err
    assert "servo 0" not in captured.out  # refused before any servo moved
    assert config.read_text() == before


def test_calibrate_saves_trims_from_stdin(tmp_path: Path) -> None:
    config = _write(tmp_path)
    answers = "+\n+\n\n-3.5\ni\n\nq\n"
    result = subprocess.run(
        [sys.executable, "-m", "firmware", "calibrate", "--config", str(config), "--mock"],
        input=answers.encode(),
        cwd=ROOT,
        capture_output=True,
        timeout=SAFETY_TIMEOUT_S,
    )
    assert result.returncode == 0, result.stderr.decode()
    servos = load_config(config).hardware.servos
    assert math.degrees(servos[0].calibration.trim_rad) == 2.0
    assert math.degrees(servos[1].calibration.trim_rad) == -3.5
    assert not servos[1].calibration.inverted  # it was inverted; 'i' flipped it
    assert math.degrees(servos[2].calibration.trim_rad) == 5.0  # untouched


def test_bad_config_is_an_error_message_not_a_traceback(tmp_path: Path) -> None:
    bad = tmp_path / "robot.toml"
    bad.write_text('name = "x"\nmarker_id = 1\n[hardware]\nservo_backend = "nope"\n')
    err = io.StringIO()
    sys_stderr, sys.stderr = sys.stderr, err
    try:
        assert main(["run", "--config", str(bad), "--mock"]) == 2
    finally:
        sys.stderr = sys_stderr
    assert "hardware.servo_backend: expected one of pigpio, pca9685, got 'nope'" in err.getvalue()
