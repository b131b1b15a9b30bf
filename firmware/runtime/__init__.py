"""The robot's runtime: tick-driven core, real-time runner, checkpoints, watchdog, logs."""

from firmware.runtime.checkpoint import Checkpoint, load_checkpoint, save_checkpoint
from firmware.runtime.core import Evaluation, RobotCore, TickOutput, WindowEnd
from firmware.runtime.hardware import RecordingBackend, RobotHardware, open_hardware
from firmware.runtime.heartbeat import HeartbeatWriter, read_beat
from firmware.runtime.learners import make_brain, make_learner
from firmware.runtime.runner import JitterStats, RealTimeRunner
from firmware.runtime.service import BusFault, FirmwareRun, RunOptions
from firmware.runtime.watchdog import Watchdog

__all__ = [
    "BusFault",
    "Checkpoint",
    "Evaluation",
    "FirmwareRun",
    "HeartbeatWriter",
    "JitterStats",
    "RealTimeRunner",
    "RecordingBackend",
    "RobotCore",
    "RobotHardware",
    "RunOptions",
    "TickOutput",
    "Watchdog",
    "WindowEnd",
    "load_checkpoint",
    "make_brain",
    "make_learner",
    "open_hardware",
    "read_beat",
    "save_checkpoint",
]
