"""Disconnection proofs: deciding from a 2D grid, before any search, that a motion is
impossible for certain.

The body always contains the open disc of radius r about its reference point (r is the
footprint's inscribed radius about its origin). Along any collision-free motion the
reference point p(t) therefore stays in

    P = {p : dist(p, C) >= r for every blocked cell C and every obstacle polygon C},

whatever the body's headings and kinematics. So if the start and the target lie in
different path-connected components of P, no motion exists. P is over-approximated by a
set S of square cells of side s: a cell is left out only when *no* point of it can be in
P, i.e. when U(c) + s·√2/2 < r, U(c) being an upper bound of the distance from the cell's
centre c to the blocked set (every point of the cell is within s·√2/2 of c). Closed cells
that share a point are 8-neighbours, so two points joined by a curve in P lie in cells of
the same 8-connected component of S: different components prove that no path exists.

- Blocked cells are the map's (occupied or unknown) and everything outside the map.
  U(c) is the distance from c to the box of the blocked cell whose centre is nearest
  (scipy's Euclidean distance transform with indices), an upper bound of the distance to
  the blocked set. The map is padded with blocked cells, so leaving the map is blocked.
- An obstacle's polygon is used exactly: a cell is cut when its centre is nearer to the
  polygon than r - s·√2/2.
- s is a whole number m of map cells (m odd, so that a cell's centre is a map cell's
  centre), as coarse as keeps the over-approximation s·√2/2 within MARGIN·r: the proof
  only ever widens P, so any s is sound; coarser cells are faster and miss narrower gaps.

The answer is sound: it says "impossible" only with such a separation, and otherwise
nothing ("don't know", and the search runs). A gap the disc fits through but the body does
not is "don't know". See docs/motion.md.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from typing import Mapping, Sequence

import numpy as np
from scipy import ndimage

from tampddl.manifest.model import Footprint
from tampddl.manifest.rosmap import OccupancyGrid
from tampddl.motion.collision2d import (convex_pieces, footprint_of, grid_cached, inner_radius,
                                        pieces_distance, rotation)
from tampddl.motion.types import Obstacle, Pose

MARGIN = 0.2  # the cells' over-approximation of P stays within this fraction of r
MIN_CELLS_FOR_PROOF = 1.0  # below this inscribed radius (map cells) nothing can be cut
EIGHT = np.ones((3, 3), dtype=bool)  # 8-connectivity: closed cells sharing a corner touch
SHARED_BIT = 62  # bits of an int64 mask available for obstacles (see Regions)
PLACEMENTS_KEPT = 64  # obstacle placements whose regions are kept per prover


@dataclass(frozen=True)
class Separation:
    """A proof that segment `segment` of a query is impossible: with the fixed map and
    just the obstacles `omega` at their poses, its start and target lie in different
    components of the disc's free space."""

    segment: int
    omega: tuple[Obstacle, ...]
    regions: "Regions"
    components: np.ndarray  # region → component with only `omega` present (0: not free)
    start_component: int

    def in_start_component(self, pose: Pose) -> bool:
        """Whether `pose`'s position lies in the start's component: every such pose
        reaches none of the poses outside it (with `omega` in place)."""
        return self.components[self.regions.region_at(pose)] == self.start_component

    def split(self, candidates: Mapping[str, Pose]) -> tuple[frozenset[str], frozenset[str]]:
        """(names inside the start's component, names outside it)."""
        inside = frozenset(n for n, pose in candidates.items() if self.in_start_component(pose))
        return inside, frozenset(candidates) - inside


class Regions:
    """The disc's free cells of the fixed map split into regions for one placement of the
    obstacles: the cells no obstacle cuts, by 8-connected component, and the cut cells by
    the set of obstacles cutting them (a bit mask) and component. Which obstacles are
    present then only decides which regions are free, and connectivity under any subset
    is a union-find over the regions' adjacency: one labelling per placement, not one per
    subset tried."""

    def __init__(self, prover: "DiscProver", obstacles: Sequence[Obstacle]) -> None:
        self.prover, self.obstacles = prover, tuple(obstacles)
        free = prover.free
        dtype = np.int32 if len(self.obstacles) <= 30 else np.int64  # halves the memory
        masks = np.zeros(free.shape, dtype=dtype)
        boxes = []
        # one bit per obstacle; past the 62nd, the rest share the last bit, which then
        # counts as present only when all of them are (that only widens the free space)
        self.bit = {id(o): min(k, SHARED_BIT) for k, o in enumerate(self.obstacles)}
        self.shared = [o for o in self.obstacles if self.bit[id(o)] == SHARED_BIT]
        for obstacle in self.obstacles:
            bit = self.bit[id(obstacle)]
            rows, cols, cut = prover._cut(obstacle)
            masks[rows, cols] |= np.where(cut & free[rows, cols], dtype(1) << bit, 0)
            boxes.append((rows, cols))
        self.ids = label(free & (masks == 0))  # regions 1..k: no obstacle cuts them
        count = int(self.ids.max())
        self.bits = [0] * (count + 1)  # region → the obstacles that cut it
        values: set[int] = set()
        for rows, cols in boxes:
            values.update(int(v) for v in np.unique(masks[rows, cols]) if v)
        for value in sorted(values):
            # a value's cells lie inside the box of each obstacle it names: label there
            low = (value & -value).bit_length() - 1
            rows, cols = boxes[low] if low < SHARED_BIT else (slice(None), slice(None))
            cells, found = ndimage.label(masks[rows, cols] == value, structure=EIGHT)
            ids = self.ids[rows, cols]
            ids[cells > 0] = cells[cells > 0] + count
            self.bits += [value] * found
            count += found
        self.count = count
        self.edges = self._adjacent(boxes)

    def _adjacent(self, boxes: list[tuple[slice, slice]]) -> np.ndarray:
        """Pairs of different regions with 8-adjacent cells. Two regions no obstacle cuts
        are never adjacent (they would be one component), so only the cut boxes, grown
        by a cell, are scanned."""
        pairs = [np.zeros((0, 2), dtype=np.int64)]
        rows_n, cols_n = self.ids.shape
        for rows, cols in boxes:
            if rows.stop <= rows.start or cols.stop <= cols.start:
                continue
            window = self.ids[max(0, rows.start - 1) : min(rows_n, rows.stop + 1),
                              max(0, cols.start - 1) : min(cols_n, cols.stop + 1)]
            for dr, dc in ((0, 1), (1, 0), (1, 1), (1, -1)):
                a = window[: window.shape[0] - dr, max(0, -dc) : window.shape[1] - max(0, dc)]
                b = window[dr:, max(0, dc) : window.shape[1] - max(0, -dc) or None]
                b = b[:, : a.shape[1]]
                both = (a != 0) & (b != 0) & (a != b)
                pairs.append(np.column_stack([a[both], b[both]]))
        edges = np.unique(np.sort(np.vstack(pairs), axis=1), axis=0)
        return edges

    @functools.cached_property
    def sizes(self) -> np.ndarray:
        """Cells per region (only needed to compare separations)."""
        return np.bincount(self.ids.ravel(), minlength=self.count + 1)

    def region_at(self, pose: Pose) -> int:
        return self.prover.label_at(self.ids, pose)

    def components(self, present: Sequence[Obstacle]) -> np.ndarray:
        """Region → component id with just `present` in place (0 for cut regions)."""
        mask = 0
        for obstacle in present:
            if self.bit[id(obstacle)] < SHARED_BIT:
                mask |= 1 << self.bit[id(obstacle)]
        if self.shared and {id(o) for o in self.shared} <= {id(o) for o in present}:
            mask |= 1 << SHARED_BIT
        open_ = np.array([(b & mask) == 0 for b in self.bits])
        open_[0] = False
        parent = np.arange(len(self.bits))
        for a, b in self.edges:
            if open_[a] and open_[b]:
                ra, rb = _root(parent, a), _root(parent, b)
                if ra != rb:
                    parent[max(ra, rb)] = min(ra, rb)
        roots = np.array([_root(parent, i) for i in range(len(parent))])
        return np.where(open_, roots, 0)


def _root(parent: np.ndarray, i: int) -> int:
    while parent[i] != i:
        parent[i] = parent[parent[i]]
        i = parent[i]
    return int(i)


class DiscProver:
    """Disconnection proofs for one footprint on one grid (cheap to make: the map's tables
    are cached per grid and cell size)."""

    def __init__(self, grid: OccupancyGrid, footprint: Footprint,
                 radius: float | None = None) -> None:
        self.grid = grid
        # metres; a caller may know a smaller disc the body always holds (projection.py)
        self.radius = inner_radius(footprint) if radius is None else radius
        res = float(grid.resolution)
        self.usable = self.radius / res > MIN_CELLS_FOR_PROOF
        self.m = _cell_multiple(self.radius / res) if self.usable else 1
        self.size = self.m * res  # metres, side of a proof cell
        self.slack = self.size * math.sqrt(0.5)  # farthest point of a cell from its centre
        # the padded grid starts one map cell before the map (that cell is blocked)
        self.x0 = float(grid.origin[0]) - res
        self.y0 = float(grid.origin[1]) - res
        self._obstacle_cuts: dict[tuple, tuple[slice, slice, np.ndarray]] = {}
        self._regions: dict[tuple, Regions] = {}
        if self.usable:
            self.free = grid_cached(grid, ("proof cells", self.m, self.radius), self._fixed_free)

    # -- the proof -----------------------------------------------------------------------

    def prove(self, start: Pose, waypoints: Sequence[Pose],
              obstacles: Sequence[Obstacle]) -> Separation | None:
        """A separation of the first impossible segment, with a minimal set of obstacles;
        None when nothing is proven."""
        if not self.usable:
            return None
        regions = self.regions(obstacles)
        everything = regions.components(regions.obstacles)
        points = (start, *waypoints)
        for segment, (a, b) in enumerate(zip(points, points[1:])):
            ca = everything[regions.region_at(a)]
            if ca == 0:
                return None  # the segment's start is in collision: the search says so itself
            if ca != everything[regions.region_at(b)]:
                return self.minimal(segment, a, b, regions)
        return None

    def regions(self, obstacles: Sequence[Obstacle]) -> Regions:
        """The regions of one placement (cached: many queries share a placement). The key
        holds the obstacles' names: a separation names its obstacles, and two movables of
        one shape at one pose must not answer for each other."""
        key = tuple((o.name, footprint_of(o.geometry), o.pose) for o in obstacles)
        found = self._regions.get(key)
        if found is None:
            if len(self._regions) >= PLACEMENTS_KEPT:
                self._regions.pop(next(iter(self._regions)))
            found = self._regions[key] = Regions(self, obstacles)
        return found

    def minimal(self, segment: int, a: Pose, b: Pose, regions: Regions) -> Separation:
        """A minimal set of obstacles that keeps `a` and `b` apart, preferring the one that
        leaves `a` the smallest component (the most configurations proven unreachable):
        none if the fixed map separates them; else the best single obstacle; else obstacles
        dropped greedily, the farthest from `a` first."""
        ra, rb = regions.region_at(a), regions.region_at(b)

        def apart(present) -> np.ndarray | None:
            components = regions.components(present)
            return components if components[ra] != 0 and components[ra] != components[rb] \
                else None

        found = apart(())
        if found is not None:
            return Separation(segment, (), regions, found, int(found[ra]))
        best = None
        for obstacle in regions.obstacles:
            components = apart((obstacle,))
            if components is not None:
                size = int(regions.sizes[components == components[ra]].sum())
                if best is None or size < best[0]:
                    best = (size, obstacle, components)
        if best is not None:
            return Separation(segment, (best[1],), regions, best[2], int(best[2][ra]))
        kept = sorted(regions.obstacles, key=lambda o: -math.dist(o.pose[:2], a[:2]))
        components = regions.components(kept)
        for obstacle in list(kept):
            trial = [o for o in kept if o is not obstacle]
            found = apart(trial)
            if found is not None:
                kept, components = trial, found
        omega = tuple(sorted(kept, key=lambda o: o.name))
        return Separation(segment, omega, regions, components, int(components[ra]))

    def label_at(self, labels: np.ndarray, pose: Pose) -> int:
        """The label of the cell holding the pose's position (0 outside the padded grid)."""
        col = math.floor((pose[0] - self.x0) / self.size)
        row = math.floor((pose[1] - self.y0) / self.size)
        if 0 <= row < labels.shape[0] and 0 <= col < labels.shape[1]:
            return int(labels[row, col])
        return 0

    def _cut(self, obstacle: Obstacle) -> tuple[slice, slice, np.ndarray]:
        """The cells an obstacle removes from the disc's free space: those whose centre is
        nearer to its polygon than r - slack (cached per obstacle pose)."""
        footprint = footprint_of(obstacle.geometry)
        key = (footprint, obstacle.pose)
        if key not in self._obstacle_cuts:
            pieces = [p @ rotation(float(obstacle.pose[2])).T + np.array(obstacle.pose[:2])
                      for p in convex_pieces(footprint)]
            self._obstacle_cuts[key] = self._cells_near(pieces)
        return self._obstacle_cuts[key]

    def _cells_near(self, pieces: list[np.ndarray]) -> tuple[slice, slice, np.ndarray]:
        points = np.vstack(pieces)
        reach = self.radius
        rows_n, cols_n = self.free.shape
        c0 = max(0, math.floor((points[:, 0].min() - reach - self.x0) / self.size))
        c1 = min(cols_n, math.floor((points[:, 0].max() + reach - self.x0) / self.size) + 1)
        r0 = max(0, math.floor((points[:, 1].min() - reach - self.y0) / self.size))
        r1 = min(rows_n, math.floor((points[:, 1].max() + reach - self.y0) / self.size) + 1)
        if c1 <= c0 or r1 <= r0:
            return slice(0, 0), slice(0, 0), np.zeros((0, 0), dtype=bool)
        xs = self.x0 + (np.arange(c0, c1) + 0.5) * self.size
        ys = self.y0 + (np.arange(r0, r1) + 0.5) * self.size
        gx, gy = np.meshgrid(xs, ys)
        distance = pieces_distance(pieces, gx.ravel(), gy.ravel()).reshape(gx.shape)
        return slice(r0, r1), slice(c0, c1), distance + self.slack < self.radius

    # -- the fixed map -------------------------------------------------------------------

    def _fixed_free(self) -> np.ndarray:
        """Proof cells of the fixed map that may hold a point of P."""
        m = self.m
        blocked = self.grid.occupied
        rows = -(-(blocked.shape[0] + 2) // m) * m
        cols = -(-(blocked.shape[1] + 2) // m) * m
        padded = np.ones((rows, cols), dtype=bool)  # outside the map is blocked
        padded[1 : blocked.shape[0] + 1, 1 : blocked.shape[1] + 1] = blocked
        centres = (slice(m // 2, None, m), slice(m // 2, None, m))
        nearest = ndimage.distance_transform_edt(~padded, return_distances=False,
                                                 return_indices=True)
        r_index, c_index = np.indices(padded.shape)
        dr = np.abs(r_index[centres] - nearest[0][centres])
        dc = np.abs(c_index[centres] - nearest[1][centres])
        # distance from a map cell's centre to the box of the nearest blocked centre's cell
        upper = np.hypot(np.maximum(dr - 0.5, 0), np.maximum(dc - 0.5, 0)) * self.grid.resolution
        return upper + self.slack >= self.radius


@dataclass(frozen=True)
class ComponentMap:
    """The components of the fixed map's free space for one body, as the proofs see them:
    `labels[row, col]` is the component of the proof cell whose lower-left corner is at
    (x0 + col·size, y0 + row·size), rows going up in y; 0 where the body's disc cannot be.
    Two positions with different non-zero labels are joined by no motion of the body,
    whatever the movable obstacles (the ids are those `MotionAnswerer.fixed_map_part` gives)."""

    labels: np.ndarray
    size: float  # metres, side of a cell
    x0: float
    y0: float

    def extent(self, component: int) -> tuple[float, float, float, float] | None:
        """(x0, y0, x1, y1): the box in metres of the cells of `component`."""
        rows, cols = np.nonzero(self.labels == component)
        if not len(rows):
            return None
        return (self.x0 + cols.min() * self.size, self.y0 + rows.min() * self.size,
                self.x0 + (cols.max() + 1) * self.size, self.y0 + (rows.max() + 1) * self.size)

    def at(self, x: float, y: float) -> int:
        col, row = math.floor((x - self.x0) / self.size), math.floor((y - self.y0) / self.size)
        if 0 <= row < self.labels.shape[0] and 0 <= col < self.labels.shape[1]:
            return int(self.labels[row, col])
        return 0


def fixed_map_components(grid: OccupancyGrid, footprint: Footprint) -> ComponentMap | None:
    """The fixed map's components for a body of `footprint`; None when the body is too small
    for the proofs to separate anything on this grid."""
    prover = DiscProver(grid, footprint)
    if not prover.usable:
        return None
    regions = prover.regions(())
    return ComponentMap(regions.components(())[regions.ids], prover.size, prover.x0, prover.y0)


def label(free: np.ndarray) -> np.ndarray:
    """8-connected components of `free` (1..n; 0 where not free)."""
    labels, _count = ndimage.label(free, structure=EIGHT)
    return labels


def _cell_multiple(radius_cells: float) -> int:
    """The largest odd m with m·√2/2 <= MARGIN·r (at least 1)."""
    m = max(1, math.floor(MARGIN * radius_cells / math.sqrt(0.5)))
    return m if m % 2 == 1 else m - 1
