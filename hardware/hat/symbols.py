"""The hat's schematic symbols: boxes with pins left and right, on the 2.54 mm grid."""

from __future__ import annotations

from dataclasses import dataclass

from hardware.hat.sexpr import SExpr, Sym, dumps

LIBRARY = "hat"
SYMBOL_VERSION = 20241209
GRID = 2.54
PIN_LENGTH = 2.54


@dataclass(frozen=True)
class Pin:
    """A symbol pin: pad number, name, electrical type and side ('L' or 'R')."""

    number: str
    name: str
    etype: str = "passive"
    side: str = "L"


@dataclass(frozen=True)
class Symbol:
    """A symbol: reference prefix, pins, default footprint and a one-line description."""

    name: str
    prefix: str
    pins: tuple[Pin, ...]
    footprint: str
    description: str
    power_flag: bool = False
    show_pin_names: bool = True

    @property
    def lib_id(self) -> str:
        """`hat:NAME` as schematics refer to it."""
        return f"{LIBRARY}:{self.name}"

    def side(self, side: str) -> list[Pin]:
        """Pins of one side, top to bottom."""
        return [p for p in self.pins if p.side == side]

    @property
    def rows(self) -> int:
        """Pin rows of the taller side."""
        return max(len(self.side("L")), len(self.side("R")), 1)

    @property
    def half_width(self) -> float:
        """Half the body width, a multiple of the grid, wide enough for the pin names."""
        if not self.show_pin_names:
            return GRID
        longest = max((len(p.name) for p in self.pins), default=1)
        cells = 1 + int(longest * 0.8 * 1.27 // GRID) + 1
        return max(2, cells) * GRID

    @property
    def top(self) -> float:
        """Y of the body's top edge (symbol coordinates, y up)."""
        return GRID * (self.rows + 1) / 2 if self.rows % 2 else GRID * (self.rows / 2 + 0.5)

    def pin_offset(self, pin: Pin) -> tuple[float, float]:
        """Connection point of a pin relative to the symbol origin (sheet axes: y down)."""
        column = self.side(pin.side)
        index = column.index(pin)
        x = -(self.half_width + PIN_LENGTH) if pin.side == "L" else self.half_width + PIN_LENGTH
        y_up = self.top - GRID * (index + 1)
        return x, -y_up

    def pin(self, number: str) -> Pin:
        """The pin with this pad number."""
        for p in self.pins:
            if p.number == number:
                return p
        raise KeyError(f"symbol {self.name}: no pin {number}")


def _text(size: float = 1.27, hide: bool = False, justify: str = "") -> SExpr:
    effects: list[SExpr] = [Sym("effects"), [Sym("font"), [Sym("size"), size, size]]]
    if justify:
        effects.append([Sym("justify"), Sym(justify)])
    if hide:
        effects.append([Sym("hide"), Sym("yes")])
    return effects


def _prop(name: str, value: str, x: float, y: float, hide: bool, justify: str = "") -> SExpr:
    return [Sym("property"), name, value, [Sym("at"), x, y, 0], _text(hide=hide, justify=justify)]


def symbol_sexpr(sym: Symbol, name: str | None = None) -> SExpr:
    """The `(symbol ...)` definition, named `name` (the lib_id inside a schematic)."""
    full = sym.name if name is None else name
    if sym.power_flag:
        return _power_flag(sym, full)
    hw, top = sym.half_width, sym.top
    bottom = top - GRID * (sym.rows + 1)
    node: list[SExpr] = [Sym("symbol"), full]
    if not sym.show_pin_names:
        node.append([Sym("pin_names"), [Sym("offset"), 0], [Sym("hide"), Sym("yes")]])
    else:
        node.append([Sym("pin_names"), [Sym("offset"), 1.016]])
    node += [
        [Sym("exclude_from_sim"), Sym("no")],
        [Sym("in_bom"), Sym("yes")],
        [Sym("on_board"), Sym("yes")],
        _prop("Reference", sym.prefix, 0, top + 1.27, False),
        _prop("Value", sym.name, 0, bottom - 1.27, False),
        _prop("Footprint", sym.footprint, 0, bottom - 3.81, True),
        _prop("Datasheet", "", 0, 0, True),
        _prop("Description", sym.description, 0, 0, True),
    ]
    body: SExpr = [
        Sym("rectangle"),
        [Sym("start"), -hw, top],
        [Sym("end"), hw, bottom],
        [Sym("stroke"), [Sym("width"), 0.254], [Sym("type"), Sym("default")]],
        [Sym("fill"), [Sym("type"), Sym("background")]],
    ]
    node.append([Sym("symbol"), f"{sym.name}_0_1", body])
    pins: list[SExpr] = [Sym("symbol"), f"{sym.name}_1_1"]
    for pin in sym.pins:
        x, y = sym.pin_offset(pin)
        pins.append(
            [
                Sym("pin"),
                Sym(pin.etype),
                Sym("line"),
                [Sym("at"), x, -y, 0 if pin.side == "L" else 180],
                [Sym("length"), PIN_LENGTH],
                [Sym("name"), pin.name, _text()],
                [Sym("number"), pin.number, _text()],
            ]
        )
    node.append(pins)
    node.append([Sym("embedded_fonts"), Sym("no")])
    return node


def _power_flag(sym: Symbol, full: str) -> SExpr:
    return [
        Sym("symbol"),
        full,
        [Sym("power")],
        [Sym("pin_numbers"), [Sym("hide"), Sym("yes")]],
        [Sym("pin_names"), [Sym("offset"), 0], [Sym("hide"), Sym("yes")]],
        [Sym("exclude_from_sim"), Sym("no")],
        [Sym("in_bom"), Sym("yes")],
        [Sym("on_board"), Sym("yes")],
        _prop("Reference", "#FLG", 0, 1.905, True),
        _prop("Value", "PWR_FLAG", 0, 3.81, False),
        _prop("Footprint", "", 0, 0, True),
        _prop("Datasheet", "", 0, 0, True),
        _prop("Description", sym.description, 0, 0, True),
        [
            Sym("symbol"),
            f"{sym.name}_0_0",
            [
                Sym("pin"),
                Sym("power_out"),
                Sym("line"),
                [Sym("at"), 0, 0, 90],
                [Sym("length"), 0],
                [Sym("name"), "pwr", _text()],
                [Sym("number"), "1", _text()],
            ],
        ],
        [
            Sym("symbol"),
            f"{sym.name}_0_1",
            [
                Sym("polyline"),
                [
                    Sym("pts"),
                    [Sym("xy"), 0, 0],
                    [Sym("xy"), 0, 1.27],
                    [Sym("xy"), -1.016, 1.905],
                    [Sym("xy"), 0, 2.54],
                    [Sym("xy"), 1.016, 1.905],
                    [Sym("xy"), 0, 1.27],
                ],
                [Sym("stroke"), [Sym("width"), 0], [Sym("type"), Sym("default")]],
                [Sym("fill"), [Sym("type"), Sym("none")]],
            ],
        ],
        [Sym("embedded_fonts"), Sym("no")],
    ]


def library_text(symbols: list[Symbol]) -> str:
    """The `.kicad_sym` library file."""
    node: list[SExpr] = [
        Sym("kicad_symbol_lib"),
        [Sym("version"), SYMBOL_VERSION],
        [Sym("generator"), "hat_generate"],
        [Sym("generator_version"), "9.0"],
        *[symbol_sexpr(s) for s in symbols],
    ]
    return dumps(node) + "\n"


def _two(name: str, prefix: str, footprint: str, description: str) -> Symbol:
    return Symbol(
        name,
        prefix,
        (Pin("1", "1"), Pin("2", "2", side="R")),
        footprint,
        description,
        show_pin_names=False,
    )


def _box(name: str, prefix: str, footprint: str, description: str, pins: list[Pin]) -> Symbol:
    return Symbol(name, prefix, tuple(pins), footprint, description)


def all_symbols() -> dict[str, Symbol]:
    """Every symbol of the project library, by name."""
    left, right = "L", "R"
    p_in, p_out, bidi, pwr, nc, pas = (
        "input",
        "output",
        "bidirectional",
        "power_in",
        "no_connect",
        "passive",
    )
    pca = [Pin(str(i + 1), f"A{i}", p_in, left) for i in range(5)] + [Pin("24", "A5", p_in, left)]
    pca += [Pin("23", "~{OE}", p_in, left), Pin("25", "EXTCLK", p_in, left)]
    pca += [Pin("26", "SCL", p_in, left), Pin("27", "SDA", bidi, left)]
    pca += [Pin("28", "VDD", pwr, left), Pin("14", "VSS", pwr, left)]
    led_pads = [6, 7, 8, 9, 10, 11, 12, 13, 15, 16, 17, 18, 19, 20, 21, 22]
    pca += [Pin(str(n), f"LED{i}", p_out, right) for i, n in enumerate(led_pads)]
    pcf = [
        Pin("1", "AIN0", p_in, left),
        Pin("2", "AIN1", p_in, left),
        Pin("3", "AIN2", p_in, left),
        Pin("4", "AIN3", p_in, left),
        Pin("5", "A0", p_in, left),
        Pin("6", "A1", p_in, left),
        Pin("7", "A2", p_in, left),
        Pin("8", "VSS", pwr, left),
        Pin("16", "VDD", pwr, right),
        Pin("14", "VREF", p_in, right),
        Pin("13", "AGND", pwr, right),
        Pin("12", "EXT", p_in, right),
        Pin("11", "OSC", bidi, right),
        Pin("10", "SCL", p_in, right),
        Pin("9", "SDA", bidi, right),
        Pin("15", "AOUT", p_out, right),
    ]
    mpu = [
        Pin("13", "VDD", pwr, left),
        Pin("8", "VLOGIC", pwr, left),
        Pin("18", "GND", pwr, left),
        Pin("10", "REGOUT", pas, left),
        Pin("20", "CPOUT", pas, left),
        Pin("9", "AD0", p_in, left),
        Pin("1", "CLKIN", p_in, left),
        Pin("11", "FSYNC", p_in, left),
        Pin("23", "SCL", p_in, right),
        Pin("24", "SDA", bidi, right),
        Pin("12", "INT", p_out, right),
        Pin("6", "AUX_DA", bidi, right),
        Pin("7", "AUX_CL", p_out, right),
        Pin("22", "CLKOUT", p_out, right),
        Pin("19", "RESV", nc, right),
        Pin("21", "RESV", nc, right),
    ]
    mpu += [Pin(str(n), "NC", nc, right) for n in (2, 3, 4, 5, 14, 15, 16, 17)]
    eeprom = [
        Pin("1", "A0", p_in, left),
        Pin("2", "A1", p_in, left),
        Pin("3", "A2", p_in, left),
        Pin("4", "VSS", pwr, left),
        Pin("8", "VCC", pwr, right),
        Pin("7", "WP", p_in, right),
        Pin("6", "SCL", p_in, right),
        Pin("5", "SDA", bidi, right),
    ]
    fet = [Pin(str(n), "S", pas, left) for n in (1, 2, 3)] + [Pin("4", "G", pas, left)]
    fet += [Pin(str(n), "D", pas, right) for n in (5, 6, 7, 8)]
    module = [Pin("3", "VIN", pas, left), Pin("4", "VIN", pas, left), Pin("1", "GND", pas, left)]
    module += [
        Pin("2", "GND", pas, left),
        Pin("7", "VOUT", pas, right),
        Pin("8", "VOUT", pas, right),
    ]
    module += [Pin("5", "GND", pas, right), Pin("6", "GND", pas, right)]
    pi_names = raspberry_pi_header_names()
    pi = [Pin(str(n), pi_names[n], pas, left if n % 2 else right) for n in range(1, 41)]
    servo = [
        Pin(str(3 * c + r + 1), f"S{c}_{('SIG', 'V+', 'GND')[r]}", pas, left if c < 2 else right)
        for c in range(4)
        for r in range(3)
    ]
    fp = "hat:"
    symbols = [
        _two("R", "R", fp + "R_0603_1608Metric", "Resistor"),
        _two("C", "C", fp + "C_0603_1608Metric", "Capacitor"),
        _two("CP", "C", fp + "CP_Radial_D8.0mm_P3.50mm", "Polarised capacitor, pin 1 +"),
        _two("Fuse", "F", fp + "Fuse_2410_6125Metric", "Fuse"),
        _two("SolderJumper", "JP", fp + "SolderJumper_2_Open", "Solder jumper, open"),
        _box(
            "PCA9685",
            "U",
            fp + "TSSOP-28_4.4x9.7mm_P0.65mm",
            "16-channel 12-bit PWM driver, I2C (NXP PCA9685PW)",
            pca,
        ),
        _box(
            "PCF8591",
            "U",
            fp + "SOIC-16_3.9x9.9mm_P1.27mm",
            "8-bit 4-channel ADC, I2C (NXP PCF8591T)",
            pcf,
        ),
        _box(
            "MPU-6050",
            "U",
            fp + "QFN-24_4x4mm_P0.5mm",
            "6-axis accelerometer + gyroscope, I2C (TDK InvenSense MPU-6050)",
            mpu,
        ),
        _box(
            "24C32",
            "U",
            fp + "SOIC-8_3.9x4.9mm_P1.27mm",
            "32 kbit I2C EEPROM (HAT ID EEPROM), e.g. CAT24C32",
            eeprom,
        ),
        _box(
            "AO4407A",
            "Q",
            fp + "SOIC-8_3.9x4.9mm_P1.27mm",
            "P-channel MOSFET -30 V -12 A SO-8 (AOS AO4407A)",
            fet,
        ),
        _box(
            "BuckModule",
            "U",
            fp + "BuckModule_2x4_P2.54mm_15.24mm",
            "Pre-built DC-DC step-down module on 2.54 mm headers",
            module,
        ),
        _box("RPi_GPIO", "J", fp + "RPi_GPIO_2x20_P2.54mm", "Raspberry Pi 40-pin GPIO header", pi),
        _box("Servo_3x4", "J", fp + "Servo_3x4_P2.54mm", "Four 3-pin servo headers", servo),
        _box(
            "Conn_01x02",
            "J",
            fp + "PinHeader_1x02_P2.54mm",
            "Connector 1x02",
            [Pin("1", "1"), Pin("2", "2")],
        ),
        _box(
            "Conn_01x04",
            "J",
            fp + "PinHeader_1x04_P2.54mm",
            "Connector 1x04",
            [Pin(str(i), str(i)) for i in range(1, 5)],
        ),
        _box("TestPoint", "TP", fp + "TestPoint_Pad_D1.5mm", "Test point", [Pin("1", "1")]),
        Symbol(
            "PWR_FLAG",
            "#FLG",
            (Pin("1", "pwr", "power_out"),),
            "",
            "Marks a net as driven by a power source",
            power_flag=True,
        ),
        Symbol("MountingHole", "H", (), fp + "MountingHole_2.75mm_M2.5", "Mounting hole"),
    ]
    return {s.name: s for s in symbols}


def raspberry_pi_header_names() -> dict[int, str]:
    """Function of each physical pin of the 40-pin header (GPIO numbers are BCM)."""
    fixed = {1: "3V3", 17: "3V3", 2: "5V", 4: "5V", 27: "ID_SD", 28: "ID_SC"}
    fixed.update({n: "GND" for n in (6, 9, 14, 20, 25, 30, 34, 39)})
    gpio = {
        3: 2,
        5: 3,
        7: 4,
        8: 14,
        10: 15,
        11: 17,
        12: 18,
        13: 27,
        15: 22,
        16: 23,
        18: 24,
        19: 10,
        21: 9,
        22: 25,
        23: 11,
        24: 8,
        26: 7,
        29: 5,
        31: 6,
        32: 12,
        33: 13,
        35: 19,
        36: 16,
        37: 26,
        38: 20,
        40: 21,
    }
    names = {n: f"GPIO{g}" for n, g in gpio.items()}
    names.update(fixed)
    return dict(sorted(names.items()))
