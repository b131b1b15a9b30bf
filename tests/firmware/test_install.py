"""install.sh in a throw-away Debian bookworm root, and the commands it puts on the PATH.

The root (tests/firmware/pi_root.py, cached) has no Pi hardware and no running systemd, as a
CI machine: install.sh installs into it, then the firmware's user runs the installed
`tol-firmware` (--mock) from the PATH, and `systemd-analyze verify` reads the installed units.
"""

from __future__ import annotations

import json
import re
import shutil
import subprocess
import sys
import tempfile
import tomllib
from collections.abc import Iterator
from importlib import import_module
from pathlib import Path

import pytest

from tests.firmware.pi_root import CACHE, RootSession, build, debian_arch, why_not_usable

ROOT = Path(__file__).resolve().parents[2]
USER = "pi"
REPO_IN_ROOT = "/home/pi/tol"
ETC = "/etc/tol-firmware"
ROBOT_TOML = """\
# spider's robot.toml from its build pack; local edits below
name = "spider"
marker_id = 7

[tracking]
url = "http://127.0.0.1:9"  # no arena in the test root

[hardware]
servo_backend = "pca9685"

[hardware.led]
enabled = false

[[hardware.servos]]
channel = 0

[[hardware.servos]]
channel = 1
"""
# Where the docs may name a command: the console script, never the venv's path or `-m`.
DOCS = [
    "README.md",
    "firmware/README.md",
    "arena/README.md",
    *sorted(str(p.relative_to(ROOT)) for p in (ROOT / "docs").glob("*.md")),
]
OLD_SPELLINGS = re.compile(r"python3? -m (firmware|arena)\b|/opt/tol-firmware/venv/bin/tol-")


def test_every_console_script_is_installed_and_importable() -> None:
    scripts = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["scripts"]
    assert {"tol-firmware", "tol-arena"} <= set(scripts)
    for name, target in scripts.items():
        module, _, function = target.partition(":")
        assert callable(getattr(import_module(module), function)), name
        assert (Path(sys.executable).parent / name).is_file(), f"{name} not in the venv"


def test_the_docs_spell_the_installed_commands() -> None:
    found = [
        f"{name}:{number}: {line.strip()}"
        for name in DOCS
        if (ROOT / name).is_file()
        for number, line in enumerate((ROOT / name).read_text().splitlines(), 1)
        if OLD_SPELLINGS.search(line)
    ]
    assert found == []


def _repo_files() -> list[str]:
    """The worktree's files as a clone has them (tracked, or new and not ignored)."""
    listed = subprocess.run(
        ["git", "ls-files", "--cached", "--others", "--exclude-standard", "-z"],
        cwd=ROOT,
        capture_output=True,
        check=True,
    )
    return [name for name in listed.stdout.decode().split("\0") if name]


@pytest.fixture
def root_session() -> Iterator[RootSession]:
    """A fresh copy of the cached bookworm root with a user `pi` and the repo in its home."""
    reason = why_not_usable()
    if reason is not None:
        pytest.skip(f"install.sh in a throw-away root: {reason}")
    lower = build(debian_arch(), CACHE / f"debootstrap-{debian_arch()}.log")
    folder = Path(tempfile.mkdtemp(prefix="tol-pi-root-"))
    try:
        session = RootSession.create(lower, folder)
        session.copy_files(ROOT, _repo_files(), REPO_IN_ROOT)
        session.put("/home/pi/robot.toml", ROBOT_TOML.encode())
        made = session.run(["useradd", "--create-home", "--shell", "/bin/bash", USER])
        assert made.returncode == 0, made.stderr
        yield session
    finally:
        shutil.rmtree(folder, ignore_errors=True)


def test_install_sh_in_a_bookworm_root(root_session: RootSession) -> None:
    """Install, then use it as on the Pi: one test, so the install runs once (1-2 min)."""
    session = root_session
    pip_cache = CACHE / "pip"
    pip_cache.mkdir(parents=True, exist_ok=True)
    install = session.run(
        ["bash", f"{REPO_IN_ROOT}/firmware/deploy/install.sh", "--config", "/home/pi/robot.toml"],
        binds={pip_cache: "/root/.cache/pip"},
    )
    assert install.returncode == 0, install.stdout[-4000:] + install.stderr[-4000:]
    assert "no raspi-config (not Raspberry Pi OS)" in install.stdout
    assert "not a Raspberry Pi: pigpiod not installed" in install.stdout
    assert "systemd is not running here: units enabled, not started" in install.stdout
    assert "/etc/tol-firmware/robot.key: made a new key" in install.stdout
    assert re.search(r'public_key = "[0-9a-f]{64}"', install.stdout)
    _firmware_runs_from_the_path_as_the_service_user(session)
    _calibrate_as_the_service_user_saves_in_place(session)
    _systemd_analyze_verifies_the_units(session)


def _firmware_runs_from_the_path_as_the_service_user(session: RootSession) -> None:
    which = session.run(["sh", "-c", "command -v tol-firmware"], user=USER)
    assert which.stdout.strip() == "/usr/local/bin/tol-firmware", which.stderr
    config = f"{ETC}/robot.toml"
    selftest = session.run(["tol-firmware", "selftest", "--config", config, "--mock"], user=USER)
    assert selftest.returncode == 0 and "selftest passed" in selftest.stdout, selftest.stderr
    run = session.run(
        ["tol-firmware", "run", "--config", config, "--mock", "--duration", "1"], user=USER
    )
    assert run.returncode == 0, run.stderr
    log = session.upper / "var/log/tol-firmware/firmware.log"
    events = [json.loads(line)["event"] for line in log.read_text().splitlines()]
    assert events[0] == "start" and events[-1] == "stop"
    beat = session.upper / "run/tol-firmware/heartbeat"  # in the folder of install's tmpfiles.d
    assert beat.stat().st_size == 24


def _calibrate_as_the_service_user_saves_in_place(session: RootSession) -> None:
    config = f"{ETC}/robot.toml"
    calibrate = session.run(
        ["tol-firmware", "calibrate", "--config", config, "--mock"], user=USER, answers="+\nq\n"
    )
    assert calibrate.returncode == 0, calibrate.stderr
    owner = session.run(["stat", "-c", "%U:%G %a", ETC, config, f"{ETC}/robot.key"])
    assert owner.stdout.split("\n")[:3] == [
        f"{USER}:{USER} 755",
        f"{USER}:{USER} 600",  # only the firmware's user reads the config
        f"{USER}:{USER} 600",  # ... and the robot's private key, made by install.sh
    ]
    text = (session.upper / config.lstrip("/")).read_text()
    assert text == ROBOT_TOML.replace("channel = 0\n", "channel = 0\ntrim_deg = 1.0\n")


def _systemd_analyze_verifies_the_units(session: RootSession) -> None:
    names = ["tol-firmware.service", "tol-watchdog.service"]
    enabled = session.run(["systemctl", "is-enabled", *names])
    assert enabled.stdout.split() == ["enabled", "enabled"], enabled.stderr
    verify = session.run(
        ["systemd-analyze", "verify", *[f"/etc/systemd/system/{n}" for n in names]]
    )
    assert verify.returncode == 0, verify.stderr
    assert "tol-" not in verify.stdout + verify.stderr, verify.stderr  # no warning on our units
