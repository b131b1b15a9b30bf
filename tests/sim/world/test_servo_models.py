"""Servo models: the laws by hand, per-sub-step application, latency, and the rig's figures."""

from __future__ import annotations

import math

import pytest

from genome.formats import read_zoo
from genome.parts import MG90S
from sim.world.physics import PhysicsSettings
from sim.world.scene import World
from sim.world.servo_models import MG90SServo, RevolveServo, servo_model
from sim.world.servo_test import servo_test


def test_the_mg90s_datasheet_line_at_the_hat_voltage() -> None:
    torque, speed = MG90S.datasheet.at(4.8)
    assert torque == pytest.approx(0.1765, abs=1e-4) and speed == pytest.approx(10.472, abs=1e-3)
    torque, speed = MG90S.datasheet.at(6.0)
    assert torque == pytest.approx(0.2157, abs=1e-4) and speed == pytest.approx(13.090, abs=1e-3)
    servo = MG90SServo()  # 5 V: a sixth of the way from 4.8 to 6 V
    assert servo.stall_torque_nm == pytest.approx(0.1765 + (0.2157 - 0.1765) / 6, abs=1e-4)
    assert servo.dead_band_rad == pytest.approx(math.radians(0.45), abs=1e-4)  # 2.5 us


def test_the_mg90s_law_by_hand() -> None:
    servo = MG90SServo()
    stall, free = servo.stall_torque_nm, servo.no_load_speed_rad_s
    velocities, forces = servo.drive(
        [0.5, 0.0, 0.1, 0.0, None],
        [0.0, 0.5, 0.1 + 0.5 * servo.band_rad, 0.0001, 0.3],
        [0.0, -2.0, 0.0, 1.0, 4.0],
    )
    # Far below the target, at rest: full drive, the stall torque.
    assert velocities[0] == pytest.approx(free) and forces[0] == pytest.approx(stall)
    # Far above, already turning back at 2 rad/s: full reverse, the line's torque at that speed.
    assert velocities[1] == pytest.approx(-free)
    assert forces[1] == pytest.approx(stall * abs(-1.0 + 2.0 / free))
    # Half the proportional band away: half drive.
    assert velocities[2] == pytest.approx(-0.5 * free)
    # Inside the dead band: no drive; back-EMF braking and the gears' friction.
    assert velocities[3] == 0.0
    assert forces[3] == pytest.approx(servo.gear_friction_nm + stall * 1.0 / free)
    # Unpowered: the gears hold with their friction only.
    assert velocities[4] == 0.0 and forces[4] == servo.gear_friction_nm


def test_the_revolve_law_by_hand() -> None:
    servo = RevolveServo()
    velocities, forces = servo.drive([0.5, -0.7, None], [0.0, 0.7, 0.0], [0.0, 0.0, 0.0])
    assert velocities[:2] == pytest.approx([0.9 * 0.5, 0.9 * -1.4])
    assert forces[:2] == pytest.approx([0.17658, 0.17658], abs=1e-5)
    assert velocities[2] == 0.0 and forces[2] == 0.0  # Revolve's joints have no friction


def test_an_unknown_servo_is_refused_with_the_names() -> None:
    with pytest.raises(ValueError, match="'mg91' is not one of mg90s, revolve, ideal"):
        PhysicsSettings(servo="mg91")
    with pytest.raises(ValueError, match="not one of"):
        servo_model("")


def test_the_law_runs_at_every_sub_step_and_acts_one_frame_late() -> None:
    settings = PhysicsSettings(servo="mg90s")
    with World(settings=settings) as world:
        robot = world.add_robot(read_zoo("snake5").body, "snake5")
        calls: list[int] = []
        assert isinstance(robot._law, MG90SServo)
        law: MG90SServo = robot._law

        class Counting:
            def __getattr__(self, name: str) -> object:
                return getattr(law, name)

            def drive(self, *args: object) -> tuple[list[float], list[float]]:
                calls.append(world.ticks)
                return law.drive(*args)  # type: ignore[arg-type]

        robot._law = Counting()  # type: ignore[assignment]
        for _ in range(25):  # settle at rest
            robot.set_targets([0.0] * robot.hinge_count)
            world.step()
        assert calls.count(3) == settings.steps_per_tick  # every sub-step, every tick
        before = robot.servo_angles()
        robot.set_targets([0.6] * robot.hinge_count)
        world.step()  # the pulse is on its way: the servos still act on the old command
        first = robot.servo_angles()
        world.step()
        second = robot.servo_angles()
    assert max(abs(a - b) for a, b in zip(first, before, strict=True)) < math.radians(1.0)
    assert min(b - a for a, b in zip(first, second, strict=True)) > math.radians(5.0)


def test_the_rig_measures_the_mg90s_as_its_datasheet_within_15_percent() -> None:
    result = servo_test("mg90s")
    sheet = result.datasheet
    assert sheet is not None and sheet["voltage_v"] == 5.0
    for key in ("no_load_60deg_s", "no_load_speed_rad_s", "stall_torque_nm"):
        assert getattr(result, key) == pytest.approx(sheet[key], rel=0.15), key
    assert result.latency_s == pytest.approx(0.02, abs=0.005)  # one 50 Hz frame
    # The measured points lie on the torque-speed line.
    for point in result.torque_speed:
        line = sheet["stall_torque_nm"] * (1 - point.speed_rad_s / sheet["no_load_speed_rad_s"])
        assert point.torque_nm == pytest.approx(line, abs=0.01)
    assert [p.speed_rad_s for p in result.torque_speed] == sorted(
        p.speed_rad_s for p in result.torque_speed
    )


def test_the_rig_measures_revolve_s_slow_p_law_and_the_robogen_torque() -> None:
    result = servo_test("revolve")
    assert result.stall_torque_nm == pytest.approx(1.8 * 9.81 / 100, rel=0.02)
    # velocity = 0.9 (target - angle): 0.94 rad/s at the start of a 60 deg step.
    assert result.no_load_speed_rad_s == pytest.approx(0.9 * math.radians(60.0), rel=0.05)
    assert result.no_load_60deg_s > 3.0  # a first-order lag of 1.1 s


def test_the_ideal_motor_gives_more_than_its_nominal_torque() -> None:
    # PyBullet sizes a motor's impulse with the whole 20 ms tick while stepping 4 ms sub-steps,
    # so its 0.177 N m position motor pushes a flywheel with up to five times that (the rig's
    # first tick reaches the speed limit, so it reads a lower bound).
    result = servo_test("ideal")
    assert result.stall_torque_nm > 2.5 * MG90S.torque_nm
    assert result.no_load_speed_rad_s == pytest.approx(MG90S.speed_rad_s, rel=0.01)
