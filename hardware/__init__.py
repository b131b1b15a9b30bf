"""The robot's hardware: printable parts (hardware.cad) and the hat PCB (hardware/hat-pcb)."""
