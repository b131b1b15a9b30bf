"""A small deterministic two-layer grid router: A* per connection, clearance maps per track width.

Copper is kept legal by construction: every track width has its own map of cells that other
nets' copper makes unusable (distance < clearance + half widths); a via needs its own, larger
keep-out on both layers. Nets are routed in order; then, while a pad is unreached, a search
that may cross routed copper at a cost names the nets in the way, they are ripped up, the
failing net is routed first and they after it (bounded rounds, the best state is kept).
"""

from __future__ import annotations

import heapq
import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

TOP, BOTTOM = 0, 1
FOREIGN = -2
FREE = -1
MARGIN = 0.012
SOFT_COST = 40.0


@dataclass(frozen=True)
class PadShape:
    """Copper of one pad in board coordinates: centre, size, shape, layers, net ('' = none)."""

    net: str
    x: float
    y: float
    w: float
    h: float
    shape: str
    layers: tuple[int, ...]
    hole: float = 0.0


@dataclass(frozen=True)
class Keepout:
    """A circle no copper may enter (screw heads, unplated holes)."""

    x: float
    y: float
    r: float


@dataclass(frozen=True)
class Track:
    """A straight track segment."""

    net: str
    layer: int
    x1: float
    y1: float
    x2: float
    y2: float
    width: float


@dataclass(frozen=True)
class Via:
    """A through via."""

    net: str
    x: float
    y: float
    size: float
    drill: float


@dataclass(frozen=True)
class NetRoute:
    """What to route for one net: its name, track width and which pads (indices) it joins."""

    net: str
    width: float
    pads: tuple[int, ...]
    taps: tuple[int, ...] = ()
    tap_width: float = 0.3
    pour: bool = False


@dataclass(frozen=True)
class Rules:
    """Grid pitch and copper rules (mm)."""

    grid: float = 0.25
    clearance: float = 0.2
    edge_clearance: float = 0.5
    via_size: float = 0.6
    via_drill: float = 0.3
    via_cost: float = 10.0
    bottom_cost: float = 1.3


@dataclass(frozen=True)
class Result:
    """Tracks and vias laid, and the nets that could not be completed."""

    tracks: tuple[Track, ...]
    vias: tuple[Via, ...]
    failed: tuple[str, ...]
    missed: tuple[tuple[str, float, float], ...] = ()


def _shape_distance(
    pad: PadShape, xs: NDArray[np.float64], ys: NDArray[np.float64]
) -> NDArray[np.float64]:
    dx, dy = np.abs(xs - pad.x), np.abs(ys - pad.y)
    if pad.shape == "circle":
        return np.maximum(np.hypot(dx, dy) - pad.w / 2, 0.0)
    if pad.shape == "oval":
        r = min(pad.w, pad.h) / 2
        ax, ay = max(pad.w / 2 - r, 0.0), max(pad.h / 2 - r, 0.0)
        return np.maximum(np.hypot(np.maximum(dx - ax, 0), np.maximum(dy - ay, 0)) - r, 0.0)
    return np.hypot(np.maximum(dx - pad.w / 2, 0), np.maximum(dy - pad.h / 2, 0))


def _segment_distance(
    x1: float, y1: float, x2: float, y2: float, xs: NDArray[np.float64], ys: NDArray[np.float64]
) -> NDArray[np.float64]:
    vx, vy = x2 - x1, y2 - y1
    length2 = vx * vx + vy * vy
    if length2 == 0:
        return np.hypot(xs - x1, ys - y1)
    t = np.clip(((xs - x1) * vx + (ys - y1) * vy) / length2, 0.0, 1.0)
    return np.hypot(xs - (x1 + t * vx), ys - (y1 + t * vy))


class Router:
    """Routes nets between pads on a rectangular two-layer board."""

    def __init__(
        self,
        width: float,
        height: float,
        pads: list[PadShape],
        keepouts: list[Keepout],
        widths: list[float],
        rules: Rules | None = None,
        corner_r: float = 0.0,
        fixed_copper: tuple[Track, ...] = (),
    ) -> None:
        self.rules = Rules() if rules is None else rules
        self.corner_r = corner_r
        self.fixed_copper = fixed_copper
        g = self.rules.grid
        self.nx, self.ny = round(width / g) + 1, round(height / g) + 1
        self.width, self.height = width, height
        self.pads = pads
        self.keepouts = keepouts
        self.classes = sorted(set(widths) | {self.rules.via_size})
        self.net_ids: dict[str, int] = {}
        for pad in pads:
            if pad.net:
                self.net_ids.setdefault(pad.net, len(self.net_ids))

    # ---- clearance maps -------------------------------------------------------------------
    def _radius(self, width: float) -> float:
        """Keep-out radius around foreign copper for a track of this width (or a via)."""
        return self.rules.clearance + width / 2 + MARGIN

    def _fresh_maps(self) -> dict[float, NDArray[np.int32]]:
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
            self._mark_track(maps, t)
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
        dist = _shape_distance(pad, xs, ys)
        for w, grid in maps.items():
            hit = dist < self._radius(w)
            for layer in pad.layers:
                if net == FOREIGN:
                    grid[layer, sj, si][hit] = FOREIGN
                else:
                    self._claim(grid, layer, sj, si, hit, net)

    def _mark_track(self, maps: dict[float, NDArray[np.int32]], t: Track) -> None:
        net = self.net_ids[t.net]
        reach = max(self.classes) / 2 + self.rules.clearance + t.width / 2 + 0.5
        sj, si, xs, ys = self._window(
            min(t.x1, t.x2) - reach,
            min(t.y1, t.y2) - reach,
            max(t.x1, t.x2) + reach,
            max(t.y1, t.y2) + reach,
        )
        dist = _segment_distance(t.x1, t.y1, t.x2, t.y2, xs, ys) - t.width / 2
        for w, grid in maps.items():
            self._claim(grid, t.layer, sj, si, dist < self._radius(w), net)

    def _mark_via(self, maps: dict[float, NDArray[np.int32]], v: Via) -> None:
        net = self.net_ids[v.net]
        reach = max(self.classes) / 2 + self.rules.clearance + v.size / 2 + 0.5
        sj, si, xs, ys = self._window(v.x - reach, v.y - reach, v.x + reach, v.y + reach)
        dist = np.hypot(xs - v.x, ys - v.y) - v.size / 2
        for w, grid in maps.items():
            for layer in (TOP, BOTTOM):
                self._claim(grid, layer, sj, si, dist < self._radius(w), net)

    # ---- search ---------------------------------------------------------------------------
    def _access(self, pad: PadShape) -> list[int]:
        """Cells (flat indices) inside the pad's copper where a route may end."""
        g = self.rules.grid
        sj, si, xs, ys = self._window(
            pad.x - pad.w / 2, pad.y - pad.h / 2, pad.x + pad.w / 2, pad.y + pad.h / 2
        )
        shrunk = PadShape(pad.net, pad.x, pad.y, pad.w - 0.1, pad.h - 0.1, pad.shape, pad.layers)
        inside = _shape_distance(shrunk, xs, ys) <= 0.0
        if pad.shape == "circle":
            inside = np.hypot(xs - pad.x, ys - pad.y) <= pad.w / 2 - 0.05
        cells = []
        js, is_ = np.nonzero(inside)
        for j, i in zip(js + (sj.start or 0), is_ + (si.start or 0), strict=True):
            for layer in pad.layers:
                cells.append((layer * self.ny + int(j)) * self.nx + int(i))
        if not cells:
            i = round(pad.x / g)
            j = round(pad.y / g)
            cells = [(layer * self.ny + j) * self.nx + i for layer in pad.layers]
        return cells

    def _search(
        self,
        sources: set[int],
        targets: set[int],
        goal: tuple[float, float],
        free: bytearray,
        via_free: bytearray,
        penalty: bytearray | None = None,
    ) -> list[int] | None:
        nx, ny = self.nx, self.ny
        plane = nx * ny
        g = self.rules.grid
        gx, gy = goal[0] / g, goal[1] / g
        bottom = self.rules.bottom_cost
        via_cost = self.rules.via_cost
        sq2 = math.sqrt(2.0)

        def h(idx: int) -> float:
            rem = idx % plane
            dx, dy = abs(rem % nx - gx), abs(rem // nx - gy)
            return max(dx, dy) + (sq2 - 1) * min(dx, dy)

        best: dict[int, float] = {}
        came: dict[int, int] = {}
        heap: list[tuple[float, float, int]] = []
        for s in sorted(sources):
            if free[s]:
                best[s] = 0.0
                came[s] = -1
                heapq.heappush(heap, (h(s), 0.0, s))
        moves = (
            (1, 0, 1.0),
            (-1, 0, 1.0),
            (0, 1, 1.0),
            (0, -1, 1.0),
            (1, 1, sq2),
            (1, -1, sq2),
            (-1, 1, sq2),
            (-1, -1, sq2),
        )
        while heap:
            _, cost, idx = heapq.heappop(heap)
            if cost > best.get(idx, math.inf):
                continue
            if idx in targets:
                path = [idx]
                while came[path[-1]] != -1:
                    path.append(came[path[-1]])
                return path[::-1]
            layer, rem = divmod(idx, plane)
            j, i = divmod(rem, nx)
            factor = bottom if layer == BOTTOM else 1.0
            for di, dj, step in moves:
                ni, nj = i + di, j + dj
                if not (0 <= ni < nx and 0 <= nj < ny):
                    continue
                nidx = idx + dj * nx + di
                if not free[nidx]:
                    continue
                if di and dj and not (free[idx + di] and free[idx + dj * nx]):
                    continue
                ncost = cost + step * factor
                if penalty is not None and penalty[nidx]:
                    ncost += SOFT_COST
                if ncost < best.get(nidx, math.inf):
                    best[nidx] = ncost
                    came[nidx] = idx
                    heapq.heappush(heap, (ncost + h(nidx), ncost, nidx))
            other = (1 - layer) * plane + rem
            if via_free[rem] and free[other]:
                ncost = cost + via_cost
                if ncost < best.get(other, math.inf):
                    best[other] = ncost
                    came[other] = idx
                    heapq.heappush(heap, (ncost + h(other), ncost, other))
        return None

    def _geometry(self, net: str, path: list[int], width: float) -> tuple[list[Track], list[Via]]:
        g = self.rules.grid
        plane = self.nx * self.ny
        pts = [(idx // plane, (idx % plane) % self.nx, (idx % plane) // self.nx) for idx in path]
        tracks: list[Track] = []
        vias: list[Via] = []
        start = 0
        for k in range(1, len(pts) + 1):
            end_run = k == len(pts) or pts[k][0] != pts[start][0]
            if not end_run and k - start >= 2:
                a, b, c = pts[k - 2], pts[k - 1], pts[k]
                if (b[1] - a[1], b[2] - a[2]) != (c[1] - b[1], c[2] - b[2]):
                    tracks.append(self._track(net, pts[start], pts[k - 1], width))
                    start = k - 1
            if end_run:
                if k - 1 > start:
                    tracks.append(self._track(net, pts[start], pts[k - 1], width))
                if k < len(pts):
                    _, i, j = pts[k]
                    vias.append(Via(net, i * g, j * g, self.rules.via_size, self.rules.via_drill))
                start = k
        return tracks, vias

    def _track(self, net: str, a: tuple[int, int, int], b: tuple[int, int, int], w: float) -> Track:
        g = self.rules.grid
        return Track(net, a[0], a[1] * g, a[2] * g, b[1] * g, b[2] * g, w)

    def _route_net(
        self, maps: dict[float, NDArray[np.int32]], spec: NetRoute
    ) -> tuple[list[Track], list[Via], list[tuple[str, float, float]]]:
        net = self.net_ids[spec.net]
        via_map = maps[self.rules.via_size]
        via_free = bytearray(
            (
                ((via_map[TOP] == FREE) | (via_map[TOP] == net))
                & ((via_map[BOTTOM] == FREE) | (via_map[BOTTOM] == net))
            )
            .ravel()
            .astype(np.uint8)
        )
        tracks: list[Track] = []
        vias: list[Via] = []
        missed: list[tuple[str, float, float]] = []
        tree: set[int] = set()
        for group, width in ((spec.pads, spec.width), (spec.taps, spec.tap_width)):
            if not group:
                continue
            grid = maps[width]
            free = bytearray(((grid == FREE) | (grid == net)).ravel().astype(np.uint8))
            todo = list(group)
            if not tree:
                tree.update(self._access(self.pads[todo.pop(0)]))
            while todo:
                tree_xy = self._cells_xy(tree)
                nearest = min(
                    todo,
                    key=lambda p: (
                        float(
                            np.min(
                                np.hypot(
                                    tree_xy[:, 0] - self.pads[p].x, tree_xy[:, 1] - self.pads[p].y
                                )
                            )
                        ),
                        p,
                    ),
                )
                todo.remove(nearest)
                pad = self.pads[nearest]
                targets = set(self._access(pad))
                if tree & targets:
                    continue
                path = self._search(tree, targets, (pad.x, pad.y), free, via_free)
                if path is None and spec.pour:
                    drop = self._drop_to_pour(maps, pad, free)
                    if drop is not None:
                        t, v = self._geometry(spec.net, drop, width)
                        g = self.rules.grid
                        end = drop[-1] % (self.nx * self.ny)
                        x, y = end % self.nx * g, end // self.nx * g
                        tracks += t
                        vias += [*v, Via(spec.net, x, y, self.rules.via_size, self.rules.via_drill)]
                        continue
                if path is None:
                    missed.append((spec.net, pad.x, pad.y))
                    continue
                t, v = self._geometry(spec.net, path, width)
                tracks += t
                vias += v
                tree.update(path)
                tree.update(targets)
        return tracks, vias, missed

    def _drop_to_pour(
        self, maps: dict[float, NDArray[np.int32]], pad: PadShape, free: bytearray
    ) -> list[int] | None:
        """A short top-layer path from a pad to a spot clear of all other copper, for a via
        into the pour (the pours of the net fill around it on both layers)."""
        wide = maps[max(self.classes)]
        open_both = (wide[TOP] == FREE) & (wide[BOTTOM] == FREE)
        g = self.rules.grid
        sj, si, _, _ = self._window(pad.x - 4, pad.y - 4, pad.x + 4, pad.y + 4)
        js, is_ = np.nonzero(open_both[sj, si])
        targets = {
            (int(j) + (sj.start or 0)) * self.nx + int(i) + (si.start or 0)
            for j, i in zip(js, is_, strict=True)
        }
        if not targets:
            return None
        sources = {c for c in self._access(pad) if c < self.nx * self.ny}
        no_vias = bytearray(self.nx * self.ny)
        return self._search(sources, targets, (pad.x + g, pad.y + g), free, no_vias)

    def _cells_xy(self, cells: set[int]) -> NDArray[np.float64]:
        plane = self.nx * self.ny
        rem = np.array(sorted(cells)) % plane
        return np.stack([(rem % self.nx) * self.rules.grid, (rem // self.nx) * self.rules.grid], 1)

    def stitch(self, result: Result, net: str, pitch: float) -> Result:
        """Add vias of `net` on a grid wherever both layers are clear of other nets' copper.

        The widest track class's keep-out from all copper (this net's too) is used, so both
        pours surround each via and no via lands on a pad or another via.
        """
        maps = self._fresh_maps()
        for t in result.tracks:
            self._mark_track(maps, t)
        for v in result.vias:
            self._mark_via(maps, v)
        wide = maps[max(self.classes)]
        step = max(1, round(pitch / self.rules.grid))
        added: list[Via] = []
        for j in range(step // 2, self.ny, step):
            for i in range(step // 2, self.nx, step):
                if all(wide[layer, j, i] == FREE for layer in (TOP, BOTTOM)):
                    g = self.rules.grid
                    via = Via(net, i * g, j * g, self.rules.via_size, self.rules.via_drill)
                    self._mark_via(maps, via)
                    added.append(via)
        return Result(result.tracks, result.vias + tuple(added), result.failed, result.missed)

    def _net_copper(
        self, maps: dict[float, NDArray[np.int32]], tracks: list[Track], vias: list[Via]
    ) -> None:
        for t in tracks:
            self._mark_track(maps, t)
        for v in vias:
            self._mark_via(maps, v)

    def _blockers(
        self,
        static: dict[float, NDArray[np.int32]],
        maps: dict[float, NDArray[np.int32]],
        spec: NetRoute,
        missed: list[tuple[str, float, float]],
        state: dict[str, tuple[list[Track], list[Via]]],
    ) -> set[str]:
        """Nets whose routed copper lies on the cheapest path to a missed pad, ignoring them."""
        net = self.net_ids[spec.net]
        found: set[str] = set()
        for _, px, py in missed:
            pad = next(p for p in self.pads if p.net == spec.net and (p.x, p.y) == (px, py))
            width = spec.tap_width if min(pad.w, pad.h) < spec.width - 1e-9 else spec.width
            hard = static[width]
            free = bytearray(((hard == FREE) | (hard == net)).ravel().astype(np.uint8))
            now = maps[width]
            penalty = bytearray((~((now == FREE) | (now == net))).ravel().astype(np.uint8))
            vmap = static[self.rules.via_size]
            via_free = bytearray(
                (
                    ((vmap[TOP] == FREE) | (vmap[TOP] == net))
                    & ((vmap[BOTTOM] == FREE) | (vmap[BOTTOM] == net))
                )
                .ravel()
                .astype(np.uint8)
            )
            own = [p for p in self.pads if p.net == spec.net and (p.x, p.y) != (px, py)]
            sources = {c for p in own for c in self._access(p)}
            sources |= {c for t in state.get(spec.net, ([], []))[0] for c in self._track_cells(t)}
            path = self._search(sources, set(self._access(pad)), (px, py), free, via_free, penalty)
            if path is None:
                continue
            plane = self.nx * self.ny
            g = self.rules.grid
            hits = [
                (i % plane % self.nx * g, i % plane // self.nx * g, i // plane)
                for i in path
                if penalty[i]
            ]
            if not hits:
                continue
            pts = np.array(hits, dtype=np.float64)
            reach = self._radius(width)
            for other, (tracks, vias) in state.items():
                if other == spec.net:
                    continue
                for t in tracks:
                    on = pts[:, 2] == t.layer
                    if on.any() and np.any(
                        _segment_distance(t.x1, t.y1, t.x2, t.y2, pts[on, 0], pts[on, 1])
                        < reach + t.width / 2
                    ):
                        found.add(other)
                        break
                else:
                    for v in vias:
                        if np.any(np.hypot(pts[:, 0] - v.x, pts[:, 1] - v.y) < reach + v.size / 2):
                            found.add(other)
                            break
        return found

    def _track_cells(self, t: Track) -> list[int]:
        g = self.rules.grid
        i1, j1, i2, j2 = (round(v / g) for v in (t.x1, t.y1, t.x2, t.y2))
        n = max(abs(i2 - i1), abs(j2 - j1), 1)
        base = t.layer * self.ny * self.nx
        return [
            base + (j1 + (j2 - j1) * k // n) * self.nx + i1 + (i2 - i1) * k // n
            for k in range(n + 1)
        ]

    def route(
        self, order: list[NetRoute], attempts: int = 4, fixed: int = 0, seed: int = 0
    ) -> Result:
        """Route the nets in order, then rip up and reroute: for a net with a missed pad, the
        nets in the way (found by a search that may cross routed copper at a cost) are
        removed, the net is routed first and they after it. `attempts` bounds the rounds per
        failing net; `seed` shuffles the order of the ripped nets."""
        rng = np.random.default_rng(seed)
        static = self._fresh_maps()
        protected = {s.net for s in order[:fixed]}
        specs = {s.net: s for s in order}
        rank = {s.net: k for k, s in enumerate(order)}
        state: dict[str, tuple[list[Track], list[Via]]] = {}
        misses: dict[str, list[tuple[str, float, float]]] = {}
        maps = {w: m.copy() for w, m in static.items()}
        for spec in order:
            t, v, miss = self._route_net(maps, spec)
            self._net_copper(maps, t, v)
            state[spec.net] = (t, v)
            if miss:
                misses[spec.net] = miss
        best = self._result(order, state, misses)
        tries: dict[str, int] = {}
        rounds = 0
        while misses and rounds < attempts * 12:
            rounds += 1
            net = min(misses, key=lambda n: (tries.get(n, 0), rank[n]))
            tries[net] = tries.get(net, 0) + 1
            if tries[net] > attempts:
                break
            blockers = self._blockers(static, maps, specs[net], misses[net], state)
            blockers -= protected
            ripped = sorted(blockers, key=lambda n: rank[n])
            ripped = [ripped[k] for k in rng.permutation(len(ripped))]
            for n in [net, *ripped]:
                state.pop(n, None)
                misses.pop(n, None)
            maps = {w: m.copy() for w, m in static.items()}
            for t, v in state.values():
                self._net_copper(maps, t, v)
            for n in [net, *ripped]:
                t, v, miss = self._route_net(maps, specs[n])
                self._net_copper(maps, t, v)
                state[n] = (t, v)
                if miss:
                    misses[n] = miss
            result = self._result(order, state, misses)
            if len(result.missed) < len(best.missed):
                best = result
        return best

    def _result(
        self,
        order: list[NetRoute],
        state: dict[str, tuple[list[Track], list[Via]]],
        misses: dict[str, list[tuple[str, float, float]]],
    ) -> Result:
        tracks: list[Track] = []
        vias: list[Via] = []
        missed: list[tuple[str, float, float]] = []
        for spec in order:
            t, v = state.get(spec.net, ([], []))
            tracks += t
            vias += v
            missed += misses.get(spec.net, [])
        failed = tuple(s.net for s in order if s.net in misses)
        return Result(tuple(self.fixed_copper) + tuple(tracks), tuple(vias), failed, tuple(missed))
