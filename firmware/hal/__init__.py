"""Hardware drivers over bus objects (pigpio, SMBus); mock buses emulating the chips in mock/."""

from firmware.hal.buses import (
    BusOpenError,
    DeviceError,
    HalError,
    PigpioLike,
    SMBusLike,
    i2c_scan,
    open_pigpio,
    open_smbus,
)
from firmware.hal.i2c_retry import Reading, RetryPolicy, StaleGuard, with_retries
from firmware.hal.light import (
    BH1750,
    PCF8591,
    BH1750Mode,
    LightReading,
    LightSensor,
    PCF8591Photocell,
)
from firmware.hal.mock import (
    ManualClock,
    MockBH1750,
    MockMPU6050,
    MockPCA9685,
    MockPCF8591,
    MockPi,
    MockPigpioError,
    MockSMBus,
)
from firmware.hal.mpu6050 import MPU6050, AccelRange, GyroBias, GyroRange, ImuChip, ImuSample
from firmware.hal.pca9685 import PCA9685
from firmware.hal.pins import PinMap, RgbPins
from firmware.hal.servo_calibration import ServoCalibration
from firmware.hal.servos import (
    PCA9685Servos,
    PigpioServos,
    ServoBackend,
    ServoBank,
    relax_on_signals,
)
from firmware.hal.status_led import LifeLed, StatusLed

__all__ = [
    "BH1750",
    "MPU6050",
    "PCA9685",
    "PCF8591",
    "AccelRange",
    "BH1750Mode",
    "BusOpenError",
    "DeviceError",
    "GyroBias",
    "GyroRange",
    "HalError",
    "ImuChip",
    "ImuSample",
    "LifeLed",
    "LightReading",
    "LightSensor",
    "ManualClock",
    "MockBH1750",
    "MockMPU6050",
    "MockPCA9685",
    "MockPCF8591",
    "MockPi",
    "MockPigpioError",
    "MockSMBus",
    "PCA9685Servos",
    "PCF8591Photocell",
    "PigpioLike",
    "PigpioServos",
    "PinMap",
    "Reading",
    "RetryPolicy",
    "RgbPins",
    "SMBusLike",
    "ServoBackend",
    "ServoBank",
    "ServoCalibration",
    "StaleGuard",
    "StatusLed",
    "i2c_scan",
    "open_pigpio",
    "open_smbus",
    "relax_on_signals",
    "with_retries",
]
