"""The robot hat's KiCad project: zero ERC/DRC errors; its nets agree with firmware/hal/pins.py."""

from __future__ import annotations

import json
import shutil
import subprocess
from pathlib import Path

import pytest

from firmware.hal import pins
from hardware.hat.circuit import PCF8591_BATTERY_CHANNEL, build_circuit
from hardware.hat.schematic import schematic_text
from hardware.hat.sexpr import child, children, loads, number

HAT = Path(__file__).resolve().parents[2] / "hardware" / "hat-pcb"
SCH = HAT / "robot-hat.kicad_sch"
PCB = HAT / "robot-hat.kicad_pcb"
KICAD = shutil.which("kicad-cli")
needs_kicad = pytest.mark.skipif(KICAD is None, reason="kicad-cli (KiCad 9) is not installed")

# Physical header pin of each BCM GPIO (Raspberry Pi 40-pin header), written out independently.
HEADER_PIN = {
    2: 3,
    3: 5,
    4: 7,
    14: 8,
    15: 10,
    17: 11,
    18: 12,
    27: 13,
    22: 15,
    23: 16,
    24: 18,
    10: 19,
    9: 21,
    25: 22,
    11: 23,
    8: 24,
    7: 26,
    5: 29,
    6: 31,
    12: 32,
    13: 33,
    19: 35,
    16: 36,
    26: 37,
    20: 38,
    21: 40,
}
PCA_LED_PADS = (6, 7, 8, 9, 10, 11, 12, 13, 15, 16, 17, 18, 19, 20, 21, 22)


def _copy_project(tmp: Path) -> Path:
    out = tmp / "hat"
    shutil.copytree(HAT, out, ignore=shutil.ignore_patterns("fab", "*-backups", "*.kicad_prl"))
    return out


def _run(args: list[str]) -> subprocess.CompletedProcess[str]:
    assert KICAD is not None
    return subprocess.run([KICAD, *args], capture_output=True, text=True, timeout=300, check=False)


def _errors(report: Path) -> list[str]:
    data = json.loads(report.read_text())
    found = []
    for group in ("violations", "unconnected_items", "schematic_parity"):
        found += [f"{v['type']}: {v['description']}" for v in data.get(group, [])]
    for sheet in data.get("sheets", []):
        found += [f"{v['type']}: {v['description']}" for v in sheet.get("violations", [])]
    return found


@needs_kicad
def test_erc_has_no_errors(tmp_path: Path) -> None:
    project = _copy_project(tmp_path)
    report = tmp_path / "erc.json"
    done = _run(
        [
            "sch",
            "erc",
            "--format",
            "json",
            "--severity-error",
            "-o",
            str(report),
            str(project / SCH.name),
        ]
    )
    assert done.returncode == 0, done.stderr
    assert _errors(report) == []


@needs_kicad
def test_drc_has_no_errors(tmp_path: Path) -> None:
    project = _copy_project(tmp_path)
    report = tmp_path / "drc.json"
    done = _run(
        [
            "pcb",
            "drc",
            "--format",
            "json",
            "--severity-error",
            "--schematic-parity",
            "-o",
            str(report),
            str(project / PCB.name),
        ]
    )
    assert done.returncode == 0, done.stderr
    assert _errors(report) == []


def test_committed_schematic_is_what_the_generator_writes() -> None:
    # The schematic is generated from firmware/hal/pins.py: a changed pin map shows up here.
    from hardware.hat.project import DATE, REVISION, TITLE

    expected = schematic_text(build_circuit(), TITLE, REVISION, DATE)
    assert SCH.read_text() == expected, "run: .venv/bin/python hardware/hat-pcb/generate.py"


@pytest.fixture(scope="module")
def netlist(tmp_path_factory: pytest.TempPathFactory) -> dict[str, set[tuple[str, str]]]:
    """Net name -> {(reference, pin)} from KiCad's own netlist export of the schematic."""
    if KICAD is None:
        pytest.skip("kicad-cli (KiCad 9) is not installed")
    out = tmp_path_factory.mktemp("net") / "hat.net"
    done = _run(["sch", "export", "netlist", "--format", "kicadsexpr", "-o", str(out), str(SCH)])
    assert done.returncode == 0, done.stderr
    tree = loads(out.read_text())
    nets: dict[str, set[tuple[str, str]]] = {}
    for net in children(child(tree, "nets"), "net"):
        name = str(child(net, "name")[1]).removeprefix("/")
        nodes = {(str(child(n, "ref")[1]), str(child(n, "pin")[1])) for n in children(net, "node")}
        nets[name] = nodes
    return nets


def _net_of(nets: dict[str, set[tuple[str, str]]], ref: str, pin: str) -> str:
    found = [name for name, nodes in nets.items() if (ref, pin) in nodes]
    assert len(found) == 1, f"{ref}.{pin} is on {found}"
    return found[0]


def _through(nets: dict[str, set[tuple[str, str]]], ref: str, pin: str, prefix: str) -> set[str]:
    """Nets reached from a pin through one two-pin part whose reference starts with prefix."""
    reached = set()
    for other, p in nets[_net_of(nets, ref, pin)]:
        if other.startswith(prefix) and (other, p) != (ref, pin) and p in ("1", "2"):
            reached.add(_net_of(nets, other, "2" if p == "1" else "1"))
    return reached


def _servo_sig(ch: int) -> tuple[str, str]:
    return f"J{10 + ch // 4}", str(3 * (ch % 4) + 1)


def _strap(nets: dict[str, set[tuple[str, str]]], ref: str, pin: str) -> int:
    """Logic level of an address strap as built: GND, 3V3, or pulled down with an open jumper."""
    net = _net_of(nets, ref, pin)
    if net == "GND":
        return 0
    if net == "+3V3":
        return 1
    to_gnd = _through(nets, ref, pin, "R")
    assert "GND" in to_gnd, f"{ref}.{pin} ({net}) floats"
    return 0


def test_servo_headers_follow_the_pin_map(netlist: dict[str, set[tuple[str, str]]]) -> None:
    for ch in range(16):
        sig = _servo_sig(ch)
        assert _net_of(netlist, *sig) in _through(netlist, "U3", str(PCA_LED_PADS[ch]), "R")
        ref, p = sig
        assert _net_of(netlist, ref, str(int(p) + 1)) == "VSERVO"
        assert _net_of(netlist, ref, str(int(p) + 2)) == "GND"
    for ch, gpio in enumerate(pins.SERVO_GPIOS_2016):
        via_jumper = _through(netlist, "J1", str(HEADER_PIN[gpio]), "JP")
        assert via_jumper == {_net_of(netlist, *_servo_sig(ch))}, (ch, gpio)


def test_status_led_follows_the_pin_map(netlist: dict[str, set[tuple[str, str]]]) -> None:
    led = pins.RgbPins()
    assert led.active_low
    assert _net_of(netlist, "J6", "1") == "+3V3"  # common anode: a low GPIO lights it
    for gpio, cathode in zip(led.gpios, ("2", "3", "4"), strict=True):
        assert _net_of(netlist, "J6", cathode) in _through(
            netlist, "J1", str(HEADER_PIN[gpio]), "R"
        )


def test_i2c_bus_and_addresses_follow_the_pin_map(netlist: dict[str, set[tuple[str, str]]]) -> None:
    sda, scl = _net_of(netlist, "J1", "3"), _net_of(netlist, "J1", "5")
    for ref, sda_pin, scl_pin in (
        ("U3", "27", "26"),
        ("U4", "24", "23"),
        ("U5", "9", "10"),
        ("J5", "3", "4"),
    ):
        assert _net_of(netlist, ref, sda_pin) == sda
        assert _net_of(netlist, ref, scl_pin) == scl
    pca_pins = ("1", "2", "3", "4", "5", "24")
    pca = 0x40 | sum(_strap(netlist, "U3", p) << bit for bit, p in enumerate(pca_pins))
    assert pca == pins.PCA9685_ADDRESS
    assert 0x68 | _strap(netlist, "U4", "9") == pins.MPU6050_ADDRESS
    pcf = 0x48 | sum(_strap(netlist, "U5", p) << bit for bit, p in enumerate(("5", "6", "7")))
    assert pcf == pins.PCF8591_ADDRESS
    assert {_net_of(netlist, "U6", p) for p in "123"} == {"GND"}  # HAT ID EEPROM at 0x50
    assert (_net_of(netlist, "J1", "27"), _net_of(netlist, "J1", "28")) == ("ID_SD", "ID_SC")
    assert {_net_of(netlist, "J5", p) for p in "12"} == {"GND", "+3V3"}


def test_adc_channels(netlist: dict[str, set[tuple[str, str]]]) -> None:
    light = _net_of(netlist, "U5", str(pins.PCF8591_PHOTOCELL_CHANNEL + 1))
    assert ("J4", "1") in netlist[light]
    battery = _net_of(netlist, "U5", str(PCF8591_BATTERY_CHANNEL + 1))
    assert _through(netlist, "U5", str(PCF8591_BATTERY_CHANNEL + 1), "R") == {"VBAT", "GND"}
    assert battery == "VBAT_SENSE"


def test_board_outline_and_holes_follow_the_hat_spec() -> None:
    board = loads(PCB.read_text())
    xs, ys = [], []
    for item in children(board, "gr_line") + children(board, "gr_arc"):
        if child(item, "layer")[1] == "Edge.Cuts":
            for key in ("start", "end"):
                xs.append(number(child(item, key)[1]))
                ys.append(number(child(item, key)[2]))
    assert max(xs) - min(xs) == pytest.approx(65.0)
    assert max(ys) - min(ys) == pytest.approx(56.5)
    holes = []
    for fp in children(board, "footprint"):
        if str(fp[1]).endswith("MountingHole_2.75mm_M2.5"):
            at = child(fp, "at")
            holes.append((round(number(at[1]) - min(xs), 2), round(number(at[2]) - min(ys), 2)))
    assert sorted(holes) == [(3.5, 3.5), (3.5, 52.5), (61.5, 3.5), (61.5, 52.5)]
    assert children(board, "segment"), "the board has no routed tracks"
