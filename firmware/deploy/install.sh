#!/usr/bin/env bash
# Install the Triangle of Life firmware on Raspberry Pi OS Bookworm (run as root from the repo).
#   sudo firmware/deploy/install.sh [--config robot.toml] [--user pi]
# --config installs robot.toml as /etc/tol-firmware/robot.toml, with the genome it names.
# Enables I2C, installs pigpiod (except on a Pi 5, where servos go through a PCA9685),
# makes /opt/tol-firmware/venv with only the robot's dependencies (.[robot]), links
# tol-firmware into /usr/local/bin, gives the firmware's user its folders (/etc/tol-firmware
# included, so `calibrate` can save robot.toml in place) and installs the systemd units
# tol-firmware.service and tol-watchdog.service.
# Off a Pi (a CI root, a container) it installs the same files and says what it skipped:
# no raspi-config means no I2C switch, no Raspberry Pi model means no pigpiod, and without a
# running systemd the units are enabled but not started.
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
if ! id "$RUN_USER" >/dev/null 2>&1; then
  echo "no user $RUN_USER: pass --user NAME (the user the firmware runs as)" >&2
  exit 2
fi
RUN_GROUP="$(id -gn "$RUN_USER")"
REPO="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
PREFIX=/opt/tol-firmware
ETC=/etc/tol-firmware
BIN=/usr/local/bin
MODEL=unknown
[[ -r /proc/device-tree/model ]] && MODEL="$(tr -d '\0' < /proc/device-tree/model)"
SYSTEMD_RUNNING=false
[[ -d /run/systemd/system ]] && SYSTEMD_RUNNING=true
echo "installing on: $MODEL (for user $RUN_USER)"

apt-get update
apt-get install -y python3-venv python3-dev i2c-tools git

# I2C on (raspi-config nonint: 0 means enable).
if command -v raspi-config >/dev/null; then
  raspi-config nonint do_i2c 0
else
  echo "no raspi-config (not Raspberry Pi OS): I2C not switched on here;"
  echo "on a Pi put dtparam=i2c_arm=on in /boot/firmware/config.txt"
fi
for group in i2c gpio; do
  getent group "$group" >/dev/null || groupadd --system "$group"
done
usermod -aG i2c,gpio "$RUN_USER"

if [[ "$MODEL" == *"Raspberry Pi 5"* ]]; then
  echo "Raspberry Pi 5: pigpiod does not run here; use servo_backend = \"pca9685\" and"
  echo "[hardware.led] enabled = false in robot.toml."
elif [[ "$MODEL" == *"Raspberry Pi"* ]]; then
  apt-get install -y pigpio
  if $SYSTEMD_RUNNING; then systemctl enable --now pigpiod; else systemctl enable pigpiod; fi
else
  echo "not a Raspberry Pi: pigpiod not installed (tol-firmware --mock needs none)"
fi

install -d -m 0755 "$PREFIX"
install -d -m 0755 -o "$RUN_USER" -g "$RUN_GROUP" "$ETC" /var/lib/tol-firmware /var/log/tol-firmware
# The folder for the heartbeat and servos.lock, made at every boot (systemd-tmpfiles), so that
# `tol-firmware run` or `selftest` by hand find it when the service has not run yet.
echo "d /run/tol-firmware 0755 $RUN_USER $RUN_GROUP -" > /etc/tmpfiles.d/tol-firmware.conf
systemd-tmpfiles --create /etc/tmpfiles.d/tol-firmware.conf
python3 -m venv "$PREFIX/venv"
"$PREFIX/venv/bin/pip" install --upgrade pip
"$PREFIX/venv/bin/pip" install -c "$REPO/constraints.txt" "$REPO[robot]"
ln -sfn "$PREFIX/venv/bin/tol-firmware" "$BIN/tol-firmware"

if [[ -n "$CONFIG" ]]; then
  # 0600: only the firmware's user reads the robot's config (docs/security.md).
  install -m 0600 -o "$RUN_USER" -g "$RUN_GROUP" "$CONFIG" "$ETC/robot.toml"
  # The robot's genome ([mating] genome): a relative path is relative to robot.toml, so a
  # build pack's genome.json goes beside it here.
  GENOME="$(python3 -c 'import sys, tomllib
print(tomllib.load(open(sys.argv[1], "rb")).get("mating", {}).get("genome", ""))' "$CONFIG")"
  if [[ -n "$GENOME" && "$GENOME" != /* ]]; then
    install -D -m 0644 -o "$RUN_USER" -g "$RUN_GROUP" "$(dirname "$CONFIG")/$GENOME" "$ETC/$GENOME"
  fi
elif [[ ! -f "$ETC/robot.toml" ]]; then
  echo "no $ETC/robot.toml yet: copy robot.toml from the robot's build pack there" >&2
fi
if [[ -f "$ETC/robot.toml" ]]; then
  # The robot's own key pair, made here and never copied anywhere (mode 0600, the firmware's
  # user): prints the public key to register with the arena. A key already there is kept.
  runuser -u "$RUN_USER" -- "$PREFIX/venv/bin/tol-firmware" keygen --config "$ETC/robot.toml"
fi

for unit in tol-firmware.service tol-watchdog.service; do
  sed "s/@USER@/$RUN_USER/g" "$REPO/firmware/deploy/$unit" > "/etc/systemd/system/$unit"
done
if $SYSTEMD_RUNNING; then systemctl daemon-reload; fi
systemctl enable tol-watchdog.service tol-firmware.service
if ! $SYSTEMD_RUNNING; then echo "systemd is not running here: units enabled, not started"; fi
echo "installed. Next: tol-firmware selftest --config $ETC/robot.toml"
echo "then: sudo systemctl start tol-watchdog tol-firmware; journalctl -fu tol-firmware"
