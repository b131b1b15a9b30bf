"""The PyBullet twin: any genome as a simulated robot, running the unchanged firmware.

Entry points: `sim.world.World` (plane or arena, robots, fixed-step time), `sim.twin`
(firmware on twin buses), `sim.controllers` (direct brain or firmware plus the arena's
trail), `sim.scenarios` (run and learn), `sim.urdf`, `sim.render`, `python -m sim`.
"""

from sim.quiet_pybullet import import_pybullet_quietly

import_pybullet_quietly()
