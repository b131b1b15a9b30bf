"""The twin's per-tick shortcuts give what the plain emulation and per-joint calls give."""

from __future__ import annotations

import math

import numpy as np
import pybullet as pb
import pytest

from firmware.hal import mpu6050 as mpu
from firmware.hal import pca9685 as pca
from firmware.hal.mock.chips import MockPCA9685, MockPCF8591
from firmware.hal.mock.smbus import MockSMBus
from firmware.hal.pins import PCA9685_ADDRESS
from genome.formats import read_zoo
from sim.twin.buses import TwinMPU6050, TwinPCA9685, TwinPCF8591, TwinSMBus
from sim.world.physics import PhysicsSettings
from sim.world.robot import SimRobot
from sim.world.scene import World
from sim.world.servo_models import IdealServo


def test_the_twin_mpu6050_latches_the_bytes_encode_sample_gives() -> None:
    rng = np.random.default_rng(3)
    chip = TwinMPU6050()
    chip.registers[mpu.PWR_MGMT_1] = mpu.CLKSEL_PLL_XGYRO
    for _ in range(400):
        accel, gyro = mpu.AccelRange(int(rng.integers(4))), mpu.GyroRange(int(rng.integers(4)))
        chip.registers[mpu.ACCEL_CONFIG] = accel.value << mpu.FS_SEL_SHIFT
        chip.registers[mpu.GYRO_CONFIG] = gyro.value << mpu.FS_SEL_SHIFT
        chip.temperature_c = float(rng.choice([25.0, -40.0, 85.0]))
        scale = float(rng.choice([1.0, 100.0]))  # x100: past full scale, saturating
        a = tuple(float(v) for v in rng.normal(0.0, 10.0 * scale, 3))
        w = tuple(float(v) for v in rng.normal(0.0, 2.0 * scale, 3))
        chip.acceleration, chip.rotation_rate = (a[0], a[1], a[2]), (w[0], w[1], w[2])
        sample = mpu.ImuSample(chip.acceleration, chip.rotation_rate, chip.temperature_c)
        expected = mpu.encode_sample(sample, accel, gyro, chip.chip)
        assert chip.read_block(mpu.ACCEL_XOUT_H, mpu.SAMPLE_BYTES) == expected
        assert chip.read_block(mpu.ACCEL_XOUT_H, mpu.SAMPLE_BYTES) == expected  # held


def test_twin_pca9685_block_writes_land_like_the_mock_chip_s() -> None:
    rng = np.random.default_rng(5)
    twin, mock = TwinPCA9685(), MockPCA9685()
    twin_bus, mock_bus = TwinSMBus([twin], lambda: 1.0), MockSMBus([mock], clock=lambda: 1.0)
    for _ in range(300):
        register = int(rng.choice([pca.MODE1, pca.LED0_ON_L + int(rng.integers(70)), 0xFA]))
        data = rng.integers(0, 256, int(rng.integers(1, 33))).tolist()
        if register == pca.MODE1:
            data = [int(rng.choice([pca.MODE1_AI, 0, pca.MODE1_AI | pca.MODE1_SLEEP]))]
        twin_bus.write_i2c_block_data(PCA9685_ADDRESS, register, data)
        mock_bus.write_i2c_block_data(PCA9685_ADDRESS, register, data)
        assert twin.registers == mock.registers
        # A plain read answers from the register pointer: both chips' pointers agree.
        address = PCA9685_ADDRESS
        assert twin_bus.read_byte(address) == mock_bus.read_byte(address)


def test_the_twin_pcf8591_converts_like_the_noise_free_mock_chip() -> None:
    rng = np.random.default_rng(8)
    twin, mock = TwinPCF8591(reference_v=3.3), MockPCF8591(reference_v=3.3)
    for _ in range(300):
        if rng.random() < 0.3:
            channel, volts = int(rng.integers(4)), float(rng.uniform(-0.5, 4.0))
            twin.set_voltage(channel, volts)
            mock.set_voltage(channel, volts)
        if rng.random() < 0.3:
            control = int(rng.integers(4)) | int(rng.choice([0, 0x04]))  # 0x04: auto-increment
            twin.i2c_write([control], 0.0)
            mock.i2c_write([control], 0.0)
        length = int(rng.integers(0, 4))
        assert twin.i2c_read(length, 0.0) == mock.i2c_read(length, 0.0)


IDEAL = PhysicsSettings(servo="ideal")


def _reference_targets(robot: SimRobot, targets: list[float | None], powered: list[bool]) -> None:
    """The former one call per joint, with the speed limit in every command (ideal motor)."""
    s = IdealServo()
    for i, (joint, target) in enumerate(zip(robot.active_joints, targets, strict=True)):
        if target is None:
            if powered[i]:
                pb.setJointMotorControl2(
                    robot.body_id,
                    joint,
                    pb.VELOCITY_CONTROL,
                    targetVelocity=0.0,
                    force=s.limp_friction_nm,
                    physicsClientId=robot.client,
                )
                powered[i] = False
            continue
        pb.setJointMotorControl2(
            robot.body_id,
            joint,
            pb.POSITION_CONTROL,
            targetPosition=target,
            force=robot._torque[i],
            positionGain=s.position_gain,
            velocityGain=s.velocity_gain,
            maxVelocity=robot._speed[i],
            physicsClientId=robot.client,
        )
        powered[i] = True


def test_batched_joint_commands_move_the_body_exactly_like_per_joint_commands() -> None:
    body = read_zoo("spider9").body
    runs = []
    for batched in (True, False):
        with World(settings=IDEAL) as world:
            robot = world.add_robot(body, "spider9")
            powered = [False] * robot.hinge_count
            trace = []
            for tick in range(120):
                # Fast swings (the speed limit binds), some servos limp for a while.
                targets: list[float | None] = [
                    None if (tick // 20 + i) % 4 == 0 else 0.7 * math.sin(0.4 * tick + i)
                    for i in range(robot.hinge_count)
                ]
                if batched:
                    robot.set_targets(targets)
                else:
                    _reference_targets(robot, targets, powered)
                world.step()
                trace.append(robot.joint_angles().tolist() + robot.core_motion()[0].tolist())
            runs.append(trace)
    assert runs[0] == runs[1]


def test_one_core_state_read_serves_the_tracker_and_the_light_sensor() -> None:
    with World() as world:
        robot = world.add_robot(read_zoo("spider9").body, "spider9")
        robot.set_targets([0.4] * robot.hinge_count)
        for _ in range(30):
            world.step()
        motion = robot.core_state()
        assert robot.fix(1.0, motion) == robot.fix(1.0)
        centre, rotation, velocity, angular = robot.core_motion()
        assert centre.tolist() == list(motion.centre)
        assert rotation.ravel().tolist() == list(motion.rotation)
        assert (velocity.tolist(), angular.tolist()) == (
            list(motion.velocity),
            list(motion.angular),
        )
        link, point, facing = robot.layout.light_sensor or (0, np.zeros(3), np.array([0, 0, 1.0]))
        origin = robot.layout.links[link].origin
        position, direction = robot.light_sensor(motion)
        assert position == pytest.approx((centre + rotation @ (point - origin)).tolist(), abs=1e-12)
        assert direction == pytest.approx((rotation @ facing).tolist(), abs=1e-12)
        assert robot.light_sensor() == (position, direction)
