"""The PyBullet twin: any genome as a simulated robot, running the unchanged firmware.

Floors: `sim.body` (layout, PyBullet builder, URDF), `sim.world` (physics, the scene: plane
or arena, light, servo models, the robot body), `sim.twin` (the firmware on twin buses, the
controllers, plausibility), `sim.media` (renders, videos), `sim.life` (the life cycle),
`sim.study` (the thesis studies); `sim.scenarios` (run and learn), `python -m sim`.
"""

from sim.world.quiet_pybullet import import_pybullet_quietly

import_pybullet_quietly()
