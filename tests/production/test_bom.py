"""The bill of materials is complete: servo extension leads by the body tree, SD card, charger,
the light sensor the body asks for, and the hat's own components."""

from __future__ import annotations

import csv
from pathlib import Path

import pytest

from genome.body import Part
from genome.formats import parse_text, read_genome
from hardware.hat.bom import is_bought
from hardware.hat.circuit import build_circuit
from production.pack import PackOptions, build_pack
from production.plan import EXTENSION_LEADS_MM

EYE = "0 CoreComponent Core 0\n\t0 ActiveHinge Hip 0\n\t\t0 LightSensor Eye 0\n"


def _rows(out: Path) -> list[dict[str, str]]:
    return list(csv.DictReader((out / "bom.csv").open()))


def _depths(part: Part, depth: int = 0) -> dict[str, int]:
    """Connections between the core and every part, walked from the genome's own tree."""
    out = {part.id: depth}
    for _, child in part.children:
        out |= _depths(child, depth + 1)
    return out


@pytest.mark.parametrize("name", ["spider9", "snake9", "babyC"])
def test_hinges_more_than_one_segment_out_get_an_extension_lead(name: str, tmp_path: Path) -> None:
    genome = read_genome(name)
    summary = build_pack(genome, tmp_path)
    depth = _depths(genome.body.root)
    far = {h.id for h in genome.body.active_hinges() if depth[h.id] > 1}
    leads = [r for r in _rows(tmp_path) if r["item"].startswith("Servo extension lead")]
    ids = [i for r in leads for i in r["part_ids"].split()]
    assert sorted(ids) == sorted(far)  # one lead each, only for those
    assert sum(int(r["quantity"]) for r in leads) == len(far)
    for w in summary.plan.wiring:
        assert w.segments == depth[w.hinge_id]
        if w.extension_mm is not None:
            assert w.extension_mm >= w.route_mm
            assert f"Servo extension lead {w.extension_mm} mm" in {
                r["item"].split(" (")[0] for r in leads if w.hinge_id in r["part_ids"].split()
            }
    html = (tmp_path / "assembly.html").read_text()
    assert html.count("mm extension lead</td>") == len(far)


def test_spider9_needs_four_300_mm_leads(tmp_path: Path) -> None:
    build_pack(read_genome("spider9"), tmp_path)
    leads = [r for r in _rows(tmp_path) if r["item"].startswith("Servo extension lead")]
    assert [(r["item"].split(" (")[0], r["quantity"]) for r in leads] == [
        ("Servo extension lead 300 mm", "4")
    ]
    assert 300 in EXTENSION_LEADS_MM


def test_the_bom_lists_what_a_robot_needs_beyond_the_prints(tmp_path: Path) -> None:
    build_pack(read_genome("spider9"), tmp_path)
    items = {r["item"]: r for r in _rows(tmp_path)}
    assert any("microSD card" in item for item in items)
    assert any("charger" in item for item in items)
    photocell = [r for item, r in items.items() if item.startswith("Photocell")]
    assert len(photocell) == 1 and "J4" in photocell[0]["note"]
    assert not any("BH1750" in item for item in items)


def test_a_light_sensor_part_brings_a_bh1750(tmp_path: Path) -> None:
    genome = parse_text(EYE, "txt", "eye.txt").genome
    build_pack(genome, tmp_path, PackOptions(name="eye"))
    items = {r["item"]: r for r in _rows(tmp_path)}
    bh1750 = [r for item, r in items.items() if "BH1750" in item]
    assert len(bh1750) == 1 and bh1750[0]["part_ids"] == "Eye"
    assert not any(item.startswith("Photocell") for item in items)


def test_the_hats_own_components_are_in_the_bom(tmp_path: Path) -> None:
    build_pack(read_genome("snake5"), tmp_path)
    hat_rows = [r for r in _rows(tmp_path) if r["category"] == "hat"]
    circuit = build_circuit()
    bought = [p for p in circuit.parts if p.fitted and is_bought(circuit, p)]
    assert sum(int(r["quantity"]) for r in hat_rows) == len(bought)
    refs = sorted(ref for r in hat_rows for ref in r["part_ids"].split())
    assert refs == sorted(p.ref for p in bought)
    for chip in ("PCA9685PW", "MPU-6050", "PCF8591T"):
        assert any(r["item"] == chip for r in hat_rows)
    # Copper-only parts are not bought.
    assert not any(ref.startswith(("JP", "TP", "H")) for ref in refs)
    html = (tmp_path / "assembly.html").read_text()
    assert "The hat&#x27;s components" in html and "PCA9685PW" in html
