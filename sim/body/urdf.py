"""URDF of a body: the same links, joints, masses and inertias as the PyBullet build.

Link `core` is the core's rigid link; every hinge adds a link named after the hinge
(`<hinge id>_link`) and a revolute joint named after the hinge. Inertias are written about
their principal axes (the inertial origin's rpy turns them), so tools that ignore
off-diagonal terms still get them right; load it into PyBullet with
URDF_USE_INERTIA_FROM_FILE, or PyBullet recomputes inertia from the collision boxes.
Passive hinges carry effort 0, a nominal velocity limit of 10 rad/s and their damping and
pin friction in <dynamics>. Colours become one material per colour.
"""

from __future__ import annotations

import math
from pathlib import Path
from xml.sax.saxutils import quoteattr

import numpy as np

from genome.genome import Genome
from sim.body.builder import link_inertia, quaternion_of
from sim.body.layout import COLLISION_SHRINK_M, BodyLayout, RigidLink, body_layout
from sim.world.physics import DEFAULT_PHYSICS, PhysicsSettings

PASSIVE_VELOCITY_LIMIT = 10.0


def _rpy(rotation: np.ndarray) -> tuple[float, float, float]:
    """URDF roll-pitch-yaw (R = Rz(yaw) Ry(pitch) Rx(roll)) of a rotation matrix."""
    m = rotation
    pitch = math.asin(max(-1.0, min(1.0, -m[2, 0])))
    if abs(m[2, 0]) < 1.0 - 1e-12:
        roll = math.atan2(m[2, 1], m[2, 2])
        yaw = math.atan2(m[1, 0], m[0, 0])
    else:  # gimbal lock: put everything in yaw
        roll = 0.0
        yaw = math.atan2(-m[0, 1], m[1, 1])
    return roll, pitch, yaw


def _f(value: float) -> str:
    return f"{value:.9g}"


def _vec(values: object) -> str:
    return " ".join(_f(float(v)) for v in values)  # type: ignore[attr-defined]


def link_name(link: RigidLink) -> str:
    """The URDF name of a link."""
    return "core" if link.joint is None else f"{link.joint.part_id}_link"


def _link_xml(
    link: RigidLink, materials: dict[tuple[float, float, float], str], armature_kg_m2: float
) -> list[str]:
    rows = [f"  <link name={quoteattr(link_name(link))}>"]
    i, axes = link_inertia(link, armature_kg_m2)  # with the servo's armature, as the build
    rows += [
        "    <inertial>",
        f'      <origin xyz="{_vec(link.com_offset())}" rpy="{_vec(_rpy(axes))}"/>',
        f'      <mass value="{_f(link.mass)}"/>',
        f'      <inertia ixx="{_f(i[0])}" ixy="0" ixz="0" iyy="{_f(i[1])}" iyz="0" '
        f'izz="{_f(i[2])}"/>',
        "    </inertial>",
    ]
    for box in link.boxes:
        origin = (
            f'<origin xyz="{_vec(box.centre - link.origin)}" rpy="{_vec(_rpy(box.rotation))}"/>'
        )
        shrunk = [max(s - COLLISION_SHRINK_M, s / 2) for s in box.size]
        rows += [
            f"    <visual name={quoteattr(f'{box.part_id}_{box.half}')}>",
            f"      {origin}",
            f'      <geometry><box size="{_vec(box.size)}"/></geometry>',
            f"      <material name={quoteattr(materials[box.rgb])}/>",
            "    </visual>",
            f"    <collision name={quoteattr(f'{box.part_id}_{box.half}')}>",
            f"      {origin}",
            f'      <geometry><box size="{_vec(shrunk)}"/></geometry>',
            "    </collision>",
        ]
    rows.append("  </link>")
    return rows


def layout_urdf(layout: BodyLayout, name: str, settings: PhysicsSettings = DEFAULT_PHYSICS) -> str:
    """URDF text of a body layout."""
    colours = sorted({box.rgb for link in layout.links for box in link.boxes})
    materials = {rgb: f"colour_{i}" for i, rgb in enumerate(colours)}
    rows = ['<?xml version="1.0"?>', f"<robot name={quoteattr(name)}>"]
    for rgb, material in materials.items():
        rows.append(f'  <material name="{material}"><color rgba="{_vec((*rgb, 1.0))}"/></material>')
    for link in layout.links:
        rows += _link_xml(link, materials, settings.servo_model.armature_kg_m2)
    for link in layout.links[1:]:
        joint = link.joint
        assert joint is not None
        parent = layout.links[link.parent]
        effort = joint.torque_nm if joint.active else 0.0
        velocity = joint.speed_rad_s if joint.active else PASSIVE_VELOCITY_LIMIT
        rows += [
            f'  <joint name={quoteattr(joint.part_id)} type="revolute">',
            f"    <parent link={quoteattr(link_name(parent))}/>",
            f"    <child link={quoteattr(link_name(link))}/>",
            f'    <origin xyz="{_vec(link.origin - parent.origin)}" rpy="0 0 0"/>',
            f'    <axis xyz="{_vec(joint.axis)}"/>',
            f'    <limit lower="{_f(joint.lower)}" upper="{_f(joint.upper)}" '
            f'effort="{_f(effort)}" velocity="{_f(velocity)}"/>',
        ]
        if not joint.active:
            rows.append(
                f'    <dynamics damping="{_f(settings.passive_damping)}" '
                f'friction="{_f(settings.passive_friction_nm)}"/>'
            )
        rows.append("  </joint>")
    rows.append("</robot>")
    return "\n".join(rows) + "\n"


def genome_urdf(genome: Genome, settings: PhysicsSettings = DEFAULT_PHYSICS) -> str:
    """URDF text of a genome's body."""
    return layout_urdf(body_layout(genome.body), genome.name or "robot", settings)


def write_urdf(genome: Genome, path: Path) -> None:
    """Write a genome's URDF (temp file, then rename)."""
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(genome_urdf(genome), encoding="utf-8")
    tmp.replace(path)


__all__ = ["genome_urdf", "layout_urdf", "link_name", "quaternion_of", "write_urdf"]
