"""The hat's circuit: every part and the net on each of its pins, from the firmware pin map."""

from __future__ import annotations

from dataclasses import dataclass, field
from types import MappingProxyType

from firmware.hal.pins import PinMap
from hardware.hat.symbols import Symbol, all_symbols, raspberry_pi_header_names

# The battery divider feeds this PCF8591 input (the photocell keeps channel 0 as in 2016).
PCF8591_BATTERY_CHANNEL = 1
BATTERY_DIVIDER_OHMS = (100_000, 47_000)
SERVO_CHANNELS = 16
GND, V3V3, V5, VSERVO, VBAT = "GND", "+3V3", "+5V", "VSERVO", "VBAT"
NO_CONNECT = ""


@dataclass(frozen=True)
class Part:
    """One component: reference, symbol, value, footprint, pin -> net ('' = no connection)."""

    ref: str
    symbol: str
    value: str
    nets: MappingProxyType[str, str]
    section: str
    footprint: str = ""
    note: str = ""
    fitted: bool = True


@dataclass(frozen=True)
class Circuit:
    """All parts of the hat and the symbol library they use."""

    parts: tuple[Part, ...]
    symbols: MappingProxyType[str, Symbol] = field(
        default_factory=lambda: MappingProxyType(all_symbols())
    )

    def part(self, ref: str) -> Part:
        """The part with this reference."""
        for p in self.parts:
            if p.ref == ref:
                return p
        raise KeyError(f"circuit: no part {ref}")

    def footprint_of(self, part: Part) -> str:
        """Footprint name (without library) of a part."""
        full = part.footprint or self.symbols[part.symbol].footprint
        return full.split(":", 1)[1]

    def nets(self) -> dict[str, list[tuple[str, str]]]:
        """Net name -> (reference, pin) pairs, in part order."""
        out: dict[str, list[tuple[str, str]]] = {}
        for p in self.parts:
            for pin, net in p.nets.items():
                if net:
                    out.setdefault(net, []).append((p.ref, pin))
        return out


class _Builder:
    """Collects parts while the circuit is described; refs are numbered per prefix."""

    def __init__(self) -> None:
        self.parts: list[Part] = []
        self.symbols = all_symbols()
        self.count: dict[str, int] = {}
        self.section = ""

    def add(
        self,
        symbol: str,
        value: str,
        nets: dict[str, str],
        note: str = "",
        footprint: str = "",
        ref: str = "",
    ) -> str:
        sym = self.symbols[symbol]
        if not ref:
            n = self.count.get(sym.prefix, 0) + 1
            self.count[sym.prefix] = n
            ref = f"{sym.prefix}{n}"
        pins = {p.number for p in sym.pins}
        unknown = set(nets) - pins
        if unknown:
            raise ValueError(f"circuit: {ref} ({symbol}) has no pins {sorted(unknown)}")
        full = {pin: nets.get(pin, NO_CONNECT) for pin in sorted(pins, key=_pin_key)}
        self.parts.append(
            Part(ref, symbol, value, MappingProxyType(full), self.section, footprint, note)
        )
        return ref

    def two(self, symbol: str, value: str, a: str, b: str, note: str = "", fp: str = "") -> str:
        return self.add(symbol, value, {"1": a, "2": b}, note, fp)


def _pin_key(number: str) -> tuple[int, str]:
    return (int(number), "") if number.isdigit() else (10_000, number)


def gpio_net(gpio: int) -> str:
    """Net name of a BCM GPIO line on the header."""
    return f"GPIO{gpio}"


def header_pin_of_gpio(gpio: int) -> int:
    """Physical header pin of a BCM GPIO."""
    for pin, name in raspberry_pi_header_names().items():
        if name == f"GPIO{gpio}":
            return pin
    raise ValueError(f"GPIO {gpio} is not on the 40-pin header")


def servo_pin(channel: int, row: int) -> tuple[str, str]:
    """(reference, pin) of a servo header: row 0 signal, 1 V+, 2 GND."""
    block, column = divmod(channel, 4)
    return f"J{10 + block}", str(3 * column + row + 1)


def build_circuit(pins: PinMap | None = None) -> Circuit:
    """The hat for a pin map (the firmware's defaults when None)."""
    pm = PinMap() if pins is None else pins
    if pm.pca9685_address & ~0x07 != 0x40:
        raise ValueError("circuit: the hat straps PCA9685 A0..A2 only (0x40..0x47)")
    if pm.pcf8591_address & ~0x07 != 0x48:
        raise ValueError("circuit: PCF8591 addresses are 0x48..0x4f")
    if pm.mpu6050_address not in (0x68, 0x69):
        raise ValueError("circuit: MPU-6050 addresses are 0x68 or 0x69")
    if pm.pcf8591_channel == PCF8591_BATTERY_CHANNEL:
        raise ValueError(f"circuit: PCF8591 channel {PCF8591_BATTERY_CHANNEL} is the battery's")
    if len(pm.servo_gpios) > SERVO_CHANNELS:
        raise ValueError(f"circuit: at most {SERVO_CHANNELS} direct servo GPIOs")
    b = _Builder()
    _header(b, pm)
    _power(b)
    _servo_driver(b, pm)
    _sensors(b, pm)
    _status_led(b, pm)
    _eeprom(b)
    b.section = "mechanical"
    for i in range(4):
        b.add("MountingHole", "M2.5", {}, ref=f"H{i + 1}")
    return Circuit(tuple(b.parts))


def _header(b: _Builder, pm: PinMap) -> None:
    b.section = "header"
    used = {
        pm.status_led.red,
        pm.status_led.green,
        pm.status_led.blue,
        *pm.servo_gpios,
        2,
        3,
    }
    nets: dict[str, str] = {}
    for pin, name in raspberry_pi_header_names().items():
        if name == "3V3":
            nets[str(pin)] = V3V3
        elif name == "5V":
            nets[str(pin)] = V5
        elif name == "GND":
            nets[str(pin)] = GND
        elif name in ("ID_SD", "ID_SC"):
            nets[str(pin)] = name
        elif name == "GPIO2":
            nets[str(pin)] = "SDA"
        elif name == "GPIO3":
            nets[str(pin)] = "SCL"
        elif int(name[4:]) in used:
            nets[str(pin)] = name
    b.add(
        "RPi_GPIO",
        "RPi GPIO 2x20 socket",
        nets,
        "2x20 female, 2.54 mm, fitted on the bottom",
        ref="J1",
    )
    b.add("PWR_FLAG", "PWR_FLAG", {"1": V3V3}, ref="#FLG1")
    b.add("PWR_FLAG", "PWR_FLAG", {"1": GND}, ref="#FLG2")


def _power(b: _Builder) -> None:
    b.section = "power"
    b.add(
        "Conn_01x02",
        "2S LiPo 7.4 V",
        {"1": "VBAT_IN", "2": GND},
        "screw terminal; XT30 pigtail to the battery",
        "hat:TerminalBlock_1x02_P5.08mm",
        "J2",
    )
    b.two("Fuse", "10 A fast", "VBAT_IN", "VBAT_FUSED", "Littelfuse 0451010.MRL (NANO2 451)")
    # Q1 reverse-polarity: drain to the battery, source to the load, gate to GND.
    b.add(
        "AO4407A",
        "AO4407A",
        {
            "1": "VBAT_PROT",
            "2": "VBAT_PROT",
            "3": "VBAT_PROT",
            "4": "Q1_GATE",
            **{n: "VBAT_FUSED" for n in "5678"},
        },
        "reverse-polarity protection",
    )
    b.two("R", "10k", "Q1_GATE", GND)
    # Q2 high-side switch: source to the protected battery, gate pulled up, switch pulls it down.
    b.add(
        "AO4407A",
        "AO4407A",
        {
            "1": "VBAT_PROT",
            "2": "VBAT_PROT",
            "3": "VBAT_PROT",
            "4": "Q2_GATE",
            **{n: VBAT for n in "5678"},
        },
        "power switch",
    )
    b.two("R", "100k", "VBAT_PROT", "Q2_GATE")
    b.two("R", "10k", "Q2_GATE", "POWER_SW")
    b.add(
        "Conn_01x02",
        "POWER",
        {"1": "POWER_SW", "2": GND},
        "to the core's on/off switch (closed = on; signal current only)",
        ref="J3",
    )
    b.add("PWR_FLAG", "PWR_FLAG", {"1": VBAT}, ref="#FLG3")
    b.add(
        "BuckModule",
        "5V 3A (Pi)",
        {"1": GND, "2": GND, "3": VBAT, "4": VBAT, "5": GND, "6": GND, "7": V5, "8": V5},
        "buck module 5.1 V >= 3 A continuous, 6-9 V in",
        ref="U1",
    )
    b.add(
        "BuckModule",
        "6V 5A (servos)",
        {"1": GND, "2": GND, "3": VBAT, "4": VBAT, "5": GND, "6": GND, "7": VSERVO, "8": VSERVO},
        "buck module 5-6 V >= 5 A continuous, 6-9 V in",
        ref="U2",
    )
    b.two("CP", "1000uF 10V", VSERVO, GND, "low-ESR radial, D8 mm, pitch 3.5 mm")
    b.two("CP", "1000uF 10V", VSERVO, GND, "low-ESR radial, D8 mm, pitch 3.5 mm")
    top, bottom = BATTERY_DIVIDER_OHMS
    b.two("R", f"{top // 1000}k", VBAT, "VBAT_SENSE", "battery divider top")
    b.two("R", f"{bottom // 1000}k", "VBAT_SENSE", GND, "battery divider bottom")
    b.two("C", "100nF", "VBAT_SENSE", GND)


def _servo_driver(b: _Builder, pm: PinMap) -> None:
    b.section = "servos"
    straps = {}
    for bit in range(6):
        high = bool(pm.pca9685_address >> bit & 1)
        if bit < 3:
            net = f"PCA_A{bit}"
            straps[str(bit + 1)] = net
            b.two("R", "10k", net, GND, f"A{bit} pull-down")
            b.two("SolderJumper", "A" + str(bit), net, V3V3, "close for address bit " + str(bit))
            if high:
                raise ValueError("circuit: address straps are open by default (A0..A2 = 0)")
        else:
            straps["24" if bit == 5 else str(bit + 1)] = GND
    leds = [6, 7, 8, 9, 10, 11, 12, 13, 15, 16, 17, 18, 19, 20, 21, 22]
    nets = {**straps, "23": "PCA_OE", "25": GND, "26": "SCL", "27": "SDA", "28": V3V3, "14": GND}
    nets.update({str(pad): f"PWM{ch}" for ch, pad in enumerate(leds)})
    b.add("PCA9685", "PCA9685PW", nets, "I2C 0x40 + A2..A0", ref="U3")
    b.two("C", "100nF", V3V3, GND)
    b.two("C", "10uF", V3V3, GND, "", "hat:C_0805_2012Metric")
    b.two("R", "10k", "PCA_OE", GND, "OE pull-down: outputs enabled")
    b.add("TestPoint", "OE", {"1": "PCA_OE"}, "drive high to float all PWM outputs")
    for block in range(SERVO_CHANNELS // 4):
        nets = {}
        for column in range(4):
            ch = 4 * block + column
            _, sig = servo_pin(ch, 0)
            _, vplus = servo_pin(ch, 1)
            _, gnd = servo_pin(ch, 2)
            nets.update({sig: f"SERVO{ch}", vplus: VSERVO, gnd: GND})
        b.add("Servo_3x4", f"servos {4 * block}-{4 * block + 3}", nets, "", ref=f"J{10 + block}")
    for ch in range(SERVO_CHANNELS):
        b.two("R", "220", f"PWM{ch}", f"SERVO{ch}", f"servo {ch} series resistor (remove for GPIO)")
    for ch, gpio in enumerate(pm.servo_gpios):
        b.two(
            "SolderJumper",
            f"GPIO{gpio}",
            gpio_net(gpio),
            f"SERVO{ch}",
            f"close (and remove the 220R) to drive servo {ch} from GPIO {gpio} with pigpio",
        )


def _sensors(b: _Builder, pm: PinMap) -> None:
    b.section = "sensors"
    ad0 = V3V3 if pm.mpu6050_address == 0x69 else GND
    b.add(
        "MPU-6050",
        "MPU-6050",
        {
            "13": V3V3,
            "8": V3V3,
            "18": GND,
            "10": "MPU_REGOUT",
            "20": "MPU_CPOUT",
            "9": ad0,
            "1": GND,
            "11": GND,
            "23": "SCL",
            "24": "SDA",
        },
        f"I2C 0x{pm.mpu6050_address:02x}",
        ref="U4",
    )
    b.two("C", "100nF", V3V3, GND, "MPU VDD")
    b.two("C", "10nF", V3V3, GND, "MPU VLOGIC")
    b.two("C", "100nF", "MPU_REGOUT", GND, "MPU REGOUT")
    b.two("C", "2.2nF", "MPU_CPOUT", GND, "MPU CPOUT (50 V)")
    channels = {"1": GND, "2": GND, "3": GND, "4": GND}
    channels[str(pm.pcf8591_channel + 1)] = "LIGHT"
    channels[str(PCF8591_BATTERY_CHANNEL + 1)] = "VBAT_SENSE"
    address = {str(5 + bit): V3V3 if pm.pcf8591_address >> bit & 1 else GND for bit in range(3)}
    b.add(
        "PCF8591",
        "PCF8591T",
        {
            **channels,
            **address,
            "8": GND,
            "16": V3V3,
            "14": V3V3,
            "13": GND,
            "12": GND,
            "10": "SCL",
            "9": "SDA",
        },
        f"I2C 0x{pm.pcf8591_address:02x}",
        ref="U5",
    )
    b.two("C", "100nF", V3V3, GND, "PCF8591 VDD")
    b.two("R", "10k", V3V3, "LIGHT", "photocell pull-up: light = 1 - adc/255")
    b.add(
        "Conn_01x02",
        "PHOTOCELL",
        {"1": "LIGHT", "2": GND},
        "photocell (LDR) to GND",
        "hat:JST_PH_B2B-PH-K_1x02_P2.00mm_Vertical",
        "J4",
    )
    b.add(
        "Conn_01x04",
        "LIGHT I2C",
        {"1": GND, "2": V3V3, "3": "SDA", "4": "SCL"},
        f"BH1750 module (0x{pm.bh1750_address:02x}, ADDR low) or other I2C sensor",
        "hat:JST_PH_B4B-PH-K_1x04_P2.00mm_Vertical",
        "J5",
    )


def _status_led(b: _Builder, pm: PinMap) -> None:
    b.section = "led"
    if not pm.status_led.active_low:
        raise ValueError("circuit: the hat's RGB LED is common-anode (active low)")
    led = pm.status_led
    b.add(
        "Conn_01x04",
        "RGB LED (CA)",
        {"1": V3V3, "2": "LED_R", "3": "LED_G", "4": "LED_B"},
        "common-anode RGB LED: 1 anode, 2 red, 3 green, 4 blue cathodes",
        ref="J6",
    )
    b.two("R", "220", "LED_R", gpio_net(led.red), "red")
    b.two("R", "100", "LED_G", gpio_net(led.green), "green")
    b.two("R", "100", "LED_B", gpio_net(led.blue), "blue")


def _eeprom(b: _Builder) -> None:
    b.section = "eeprom"
    b.add(
        "24C32",
        "CAT24C32",
        {
            "1": GND,
            "2": GND,
            "3": GND,
            "4": GND,
            "5": "ID_SD",
            "6": "ID_SC",
            "7": "EEPROM_WP",
            "8": V3V3,
        },
        "HAT ID EEPROM at 0x50 (optional)",
        ref="U6",
    )
    b.two("C", "100nF", V3V3, GND, "EEPROM VCC")
    b.two("R", "3.9k", V3V3, "ID_SD", "ID_SD pull-up")
    b.two("R", "3.9k", V3V3, "ID_SC", "ID_SC pull-up")
    b.two("R", "10k", V3V3, "EEPROM_WP", "write-protected unless WP is bridged")
    b.two("SolderJumper", "WP", "EEPROM_WP", GND, "close to write the EEPROM")
