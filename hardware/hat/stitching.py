"""Ground stitching: vias of a net wherever both layers are clear of other nets' copper."""

from __future__ import annotations

from hardware.hat.copper import BOTTOM, FREE, TOP, Result, Via
from hardware.hat.router import Router


def stitch(router: Router, result: Result, net: str, pitch: float) -> Result:
    """Add vias of `net` on a grid wherever both layers are clear of other nets' copper.

    The widest track class's keep-out from all copper (this net's too) is used, so both
    pours surround each via and no via lands on a pad or another via.
    """
    maps = router.fresh_maps()
    for t in result.tracks:
        router.mark_track(maps, t)
    for v in result.vias:
        router.mark_via(maps, v)
    wide = maps[max(router.classes)]
    step = max(1, round(pitch / router.rules.grid))
    added: list[Via] = []
    for j in range(step // 2, router.ny, step):
        for i in range(step // 2, router.nx, step):
            if all(wide[layer, j, i] == FREE for layer in (TOP, BOTTOM)):
                g = router.rules.grid
                via = Via(net, i * g, j * g, router.rules.via_size, router.rules.via_drill)
                router.mark_via(maps, via)
                added.append(via)
    return Result(result.tracks, result.vias + tuple(added), result.failed, result.missed)
