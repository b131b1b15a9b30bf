"""Clearance maps of the router: per track width, the cells other nets' copper makes unusable."""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from hardware.hat.copper import (
    BOTTOM,
    FOREIGN,
    FREE,
    MARGIN,
    TOP,
    Keepout,
    PadShape,
    Rules,
    Track,
    Via,
    segment_distance,
    shape_distance,
)


class ClearanceMaps:
    """The map-keeping half of the router (its board, pads, nets and rules are the router's)."""

    rules: Rules
    nx: int
    ny: int
    width: float
    height: float
    corner_r: float
    pads: list[PadShape]
    keepouts: list[Keepout]
    classes: list[float]
    net_ids: dict[str, int]
    fixed_copper: tuple[Track, ...]

    def _radius(self, width: float) -> float:
        """Keep-out radius around foreign copper for a track of this width (or a via)."""
        return self.rules.clearance + width / 2 + MARGIN

    def fresh_maps(self) -> dict[float, NDArray[np.int32]]:
        maps = {w: np.full((2, self.ny, self.nx), FREE, dtype=np.int32) for w in self.classes}
        g = self.rules.grid
        xs = np.arange(self.nx) * g
        ys = np.arange(self.ny) * g
        gx, gy = np.meshgrid(xs, ys)
        edge = np.minimum(np.minimum(gx, self.width - gx), np.minimum(gy, self.height - gy))
        r = self.corner_r
        for cx, cy in (
            (r, r),
            (self.width - r, r),
            (r, self.height - r),
            (self.width - r, self.height - r),
        ):
            corner = (np.abs(gx - cx) > 0) & ((gx - cx) * (cx - self.width / 2) > 0)
            corner &= (gy - cy) * (cy - self.height / 2) > 0
            edge = np.where(corner, np.minimum(edge, r - np.hypot(gx - cx, gy - cy)), edge)
        for w, grid in maps.items():
            bad = edge < self.rules.edge_clearance + w / 2 + MARGIN
            for k in self.keepouts:
                bad |= np.hypot(gx - k.x, gy - k.y) < k.r + self._radius(w)
            grid[:, bad] = FOREIGN
        for pad in self.pads:
            self._mark_pad(maps, pad)
        for t in self.fixed_copper:
            self.mark_track(maps, t)
        return maps

    def _window(
        self, x0: float, y0: float, x1: float, y1: float
    ) -> tuple[slice, slice, NDArray[np.float64], NDArray[np.float64]]:
        g = self.rules.grid
        i0, i1 = max(math.floor(x0 / g), 0), min(math.ceil(x1 / g) + 1, self.nx)
        j0, j1 = max(math.floor(y0 / g), 0), min(math.ceil(y1 / g) + 1, self.ny)
        xs, ys = np.meshgrid(np.arange(i0, i1) * g, np.arange(j0, j1) * g)
        return slice(j0, j1), slice(i0, i1), xs, ys

    def _claim(
        self,
        grid: NDArray[np.int32],
        layer: int,
        sj: slice,
        si: slice,
        hit: NDArray[np.bool_],
        net: int,
    ) -> None:
        view = grid[layer, sj, si]
        own = (view == FREE) & hit
        other = hit & (view >= 0) & (view != net)
        view[own] = net
        view[other] = FOREIGN

    def _mark_pad(self, maps: dict[float, NDArray[np.int32]], pad: PadShape) -> None:
        net = self.net_ids.get(pad.net, FOREIGN) if pad.net else FOREIGN
        reach = max(self.classes) / 2 + self.rules.clearance + 1.0
        sj, si, xs, ys = self._window(
            pad.x - pad.w / 2 - reach,
            pad.y - pad.h / 2 - reach,
            pad.x + pad.w / 2 + reach,
            pad.y + pad.h / 2 + reach,
        )
        dist = shape_distance(pad, xs, ys)
        for w, grid in maps.items():
            hit = dist < self._radius(w)
            for layer in pad.layers:
                if net == FOREIGN:
                    grid[layer, sj, si][hit] = FOREIGN
                else:
                    self._claim(grid, layer, sj, si, hit, net)

    def mark_track(self, maps: dict[float, NDArray[np.int32]], t: Track) -> None:
        net = self.net_ids[t.net]
        reach = max(self.classes) / 2 + self.rules.clearance + t.width / 2 + 0.5
        sj, si, xs, ys = self._window(
            min(t.x1, t.x2) - reach,
            min(t.y1, t.y2) - reach,
            max(t.x1, t.x2) + reach,
            max(t.y1, t.y2) + reach,
        )
        dist = segment_distance(t.x1, t.y1, t.x2, t.y2, xs, ys) - t.width / 2
        for w, grid in maps.items():
            self._claim(grid, t.layer, sj, si, dist < self._radius(w), net)

    def mark_via(self, maps: dict[float, NDArray[np.int32]], v: Via) -> None:
        net = self.net_ids[v.net]
        reach = max(self.classes) / 2 + self.rules.clearance + v.size / 2 + 0.5
        sj, si, xs, ys = self._window(v.x - reach, v.y - reach, v.x + reach, v.y + reach)
        dist = np.hypot(xs - v.x, ys - v.y) - v.size / 2
        for w, grid in maps.items():
            for layer in (TOP, BOTTOM):
                self._claim(grid, layer, sj, si, dist < self._radius(w), net)

    # ---- search ---------------------------------------------------------------------------
