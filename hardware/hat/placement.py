"""Where each part sits on the 65 x 56.5 mm HAT (board mm from the top-left corner, y down)."""

from __future__ import annotations

from types import MappingProxyType

BOARD_W, BOARD_H = 65.0, 56.5
CORNER_R = 3.0
HOLES = ((3.5, 3.5), (61.5, 3.5), (3.5, 52.5), (61.5, 52.5))
# Copper stays this far from a hole centre: an M2.5 screw head / washer is 4.5 mm across.
HOLE_KEEPOUT_R = 2.4
HEADER_PIN2 = (8.37, 2.23)
SERVO_X0, SERVO_PITCH, SERVO_SIG_Y = 13.45, 2.54, 47.92
# The direct-GPIO solder jumpers sit on the bottom side, under the servo resistors' column:
# PWM lines reach the resistors on top, GPIO lines the jumpers on the bottom.
BOTTOM_SIDE = frozenset(f"JP{4 + ch}" for ch in range(9))


def _servo_rows() -> dict[str, tuple[float, float, float]]:
    rows: dict[str, tuple[float, float, float]] = {}
    for block in range(4):
        rows[f"J{10 + block}"] = (SERVO_X0 + 4 * SERVO_PITCH * block, SERVO_SIG_Y, 0.0)
    for ch in range(16):
        rows[f"R{10 + ch}"] = (SERVO_X0 + SERVO_PITCH * ch, 45.0, 270.0)
    for ch in range(9):
        rows[f"JP{4 + ch}"] = (SERVO_X0 + SERVO_PITCH * ch, 45.0, 270.0)
    return rows


PLACEMENT: MappingProxyType[str, tuple[float, float, float]] = MappingProxyType(
    {
        "J1": (*HEADER_PIN2, 0.0),
        **{f"H{i + 1}": (x, y, 0.0) for i, (x, y) in enumerate(HOLES)},
        # power: modules in the top corners, battery chain down the left edge
        "U1": (2.8, 9.5, 0.0),
        "U2": (44.3, 9.5, 0.0),
        "J2": (5.0, 24.5, 0.0),
        "F1": (14.3, 23.0, 0.0),
        "Q1": (14.5, 27.8, 0.0),
        "R1": (13.0, 31.75, 0.0),
        "Q2": (14.5, 36.5, 0.0),
        "R2": (8.5, 37.5, 270.0),
        "R3": (8.5, 41.0, 270.0),
        "J3": (3.0, 44.0, 0.0),
        "C1": (57.0, 24.5, 0.0),
        "C2": (57.0, 33.5, 0.0),
        "R4": (37.0, 21.0, 0.0),
        "R5": (37.0, 22.7, 0.0),
        "C3": (40.1, 21.8, 90.0),
        # PCA9685 and its straps in the middle, above the servo rows
        "U3": (32.0, 33.225, 0.0),
        "R6": (25.5, 28.6, 180.0),
        "R7": (25.5, 30.2, 180.0),
        "R8": (25.5, 31.8, 180.0),
        "JP1": (22.0, 26.5, 180.0),
        "JP2": (22.0, 29.1, 180.0),
        "JP3": (22.0, 31.7, 180.0),
        "C4": (37.0, 25.3, 0.0),
        "C5": (40.5, 25.0, 0.0),
        "R9": (37.5, 31.0, 90.0),
        "TP1": (40.0, 31.0, 0.0),
        **_servo_rows(),
        # sensors under the header
        "U4": (27.0, 12.0, 0.0),
        "C6": (31.0, 14.0, 90.0),
        "C7": (25.5, 17.4, 0.0),
        "C8": (28.5, 17.4, 0.0),
        "C9": (28.5, 7.8, 0.0),
        "U5": (29.7, 23.0, 90.0),
        "C10": (23.0, 20.8, 90.0),
        "R26": (23.0, 24.0, 90.0),
        "J4": (46.0, 31.0, 0.0),
        "J5": (46.0, 24.5, 0.0),
        # status LED connector and resistors, EEPROM
        "J6": (62.7, 39.4, 270.0),
        "R27": (59.6, 40.2, 90.0),
        "R28": (59.6, 43.2, 90.0),
        "R29": (59.6, 46.2, 90.0),
        "U6": (37.0, 14.0, 0.0),
        "C11": (39.5, 9.0, 0.0),
        "R30": (31.5, 9.5, 90.0),
        "R31": (41.5, 12.0, 90.0),
        "R32": (39.5, 18.6, 0.0),
        "JP13": (36.2, 18.2, 0.0),
    }
)

# Hand-placed copper where the router's net order would trap a pad: the MPU-6050's AD0 and
# FSYNC (both GND) leave straight down between VLOGIC and REGOUT to the caps' GND pads.
# (net, layer 0 = top, polyline of board mm; the first and last points are pad centres)
PREROUTES: tuple[tuple[str, int, tuple[tuple[float, float], ...]], ...] = (
    ("GND", 0, ((26.75, 14.0), (26.75, 16.75), (26.3, 17.2), (26.3, 17.4))),
    ("GND", 0, ((27.75, 14.0), (27.75, 15.0), (29.3, 16.55), (29.3, 17.4))),
)
