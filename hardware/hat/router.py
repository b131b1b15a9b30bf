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

import numpy as np
from numpy.typing import NDArray

from hardware.hat.copper import (
    BOTTOM,
    FREE,
    SOFT_COST,
    TOP,
    Keepout,
    NetRoute,
    PadShape,
    Result,
    Rules,
    Track,
    Via,
    segment_distance,
    shape_distance,
)
from hardware.hat.copper_maps import ClearanceMaps


class Router(ClearanceMaps):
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

    def _access(self, pad: PadShape) -> list[int]:
        """Cells (flat indices) inside the pad's copper where a route may end."""
        g = self.rules.grid
        sj, si, xs, ys = self._window(
            pad.x - pad.w / 2, pad.y - pad.h / 2, pad.x + pad.w / 2, pad.y + pad.h / 2
        )
        shrunk = PadShape(pad.net, pad.x, pad.y, pad.w - 0.1, pad.h - 0.1, pad.shape, pad.layers)
        inside = shape_distance(shrunk, xs, ys) <= 0.0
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

    def _net_copper(
        self, maps: dict[float, NDArray[np.int32]], tracks: list[Track], vias: list[Via]
    ) -> None:
        for t in tracks:
            self.mark_track(maps, t)
        for v in vias:
            self.mark_via(maps, v)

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
                        segment_distance(t.x1, t.y1, t.x2, t.y2, pts[on, 0], pts[on, 1])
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
        static = self.fresh_maps()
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
