#!/usr/bin/env bash
# Install the Triangle of Life firmware on Raspberry Pi OS Bookworm (run as root from the repo).
#   sudo firmware/deploy/install.sh [--config robot.toml] [--user pi]
# --config installs robot.toml as /etc/tol-firmware/robot.toml, with the genome it names.
# Enables I2C, installs pigpiod (except on a Pi 5, where servos go through a PCA9685),
# makes /opt/tol-firmware/venv with only the robot's dependencies (.[robot]), and installs
# the systemd units tol-firmware.service and tol-watchdog.service.
set -euo pipefail

CONFIG=""
RUN_USER="${SUDO_USER:-pi}"
while [[ $# -gt 0 ]]; do
  case "$1" in
    --config) CONFIG="$2"; shift 2 ;;
    --user) RUN_USER="$2"; shift 2 ;;
    *) echo "usage: $0 [--config robot.toml] [--user NAME]" >&2; exit 2 ;;
  esac
done

if [[ $EUID -ne 0 ]]; then echo "run with sudo" >&2; exit 1; fi
REPO="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
PREFIX=/opt/tol-firmware
ETC=/etc/tol-firmware
MODEL="$(tr -d '\0' < /proc/device-tree/model 2>/dev/null || echo unknown)"
echo "installing on: $MODEL"

apt-get update
apt-get install -y python3-venv python3-dev i2c-tools git

# I2C on (raspi-config nonint: 0 means enable).
raspi-config nonint do_i2c 0
usermod -aG i2c,gpio "$RUN_USER"

if [[ "$MODEL" == *"Raspberry Pi 5"* ]]; then
  echo "Raspberry Pi 5: pigpiod does not run here; use servo_backend = \"pca9685\" and"
  echo "[hardware.led] enabled = false in robot.toml."
else
  apt-get install -y pigpio
  systemctl enable --now pigpiod
fi

install -d -m 0755 "$PREFIX" "$ETC" /var/lib/tol-firmware /var/log/tol-firmware
chown "$RUN_USER" /var/lib/tol-firmware /var/log/tol-firmware
python3 -m venv "$PREFIX/venv"
"$PREFIX/venv/bin/pip" install --upgrade pip
"$PREFIX/venv/bin/pip" install -c "$REPO/constraints.txt" "$REPO[robot]"

if [[ -n "$CONFIG" ]]; then
  install -m 0644 -o "$RUN_USER" "$CONFIG" "$ETC/robot.toml"
  # The robot's genome ([mating] genome): a relative path is relative to robot.toml, so a
  # build pack's genome.json goes beside it here.
  GENOME="$(python3 -c 'import sys, tomllib
print(tomllib.load(open(sys.argv[1], "rb")).get("mating", {}).get("genome", ""))' "$CONFIG")"
  if [[ -n "$GENOME" && "$GENOME" != /* ]]; then
    install -D -m 0644 -o "$RUN_USER" "$(dirname "$CONFIG")/$GENOME" "$ETC/$GENOME"
  fi
elif [[ ! -f "$ETC/robot.toml" ]]; then
  echo "no $ETC/robot.toml yet: copy robot.toml from the robot's build pack there" >&2
fi

for unit in tol-firmware.service tol-watchdog.service; do
  sed "s/@USER@/$RUN_USER/g" "$REPO/firmware/deploy/$unit" > "/etc/systemd/system/$unit"
done
systemctl daemon-reload
systemctl enable tol-watchdog.service tol-firmware.service
echo "installed. Next: $PREFIX/venv/bin/tol-firmware selftest --config $ETC/robot.toml"
echo "then: sudo systemctl start tol-watchdog tol-firmware; journalctl -fu tol-firmware"
