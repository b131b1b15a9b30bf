"""The robot hat PCB as code: parts, circuit, schematic, placement, router and KiCad 9 writers."""
