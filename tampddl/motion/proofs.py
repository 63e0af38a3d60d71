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

import math
from dataclasses import dataclass
from typing import Mapping, Sequence

import numpy as np
from scipy import ndimage

from tampddl.manifest.model import Footprint
from tampddl.manifest.rosmap import OccupancyGrid
from tampddl.motion.collision2d import _cached, _inner_radius, convex_pieces, pieces_distance
from tampddl.motion.collision2d import rotation
from tampddl.motion.types import Obstacle, Pose

MARGIN = 0.2  # the cells' over-approximation of P stays within this fraction of r
MIN_CELLS_FOR_PROOF = 1.0  # below this inscribed radius (map cells) nothing can be cut
EIGHT = np.ones((3, 3), dtype=bool)  # 8-connectivity: closed cells sharing a corner touch


@dataclass(frozen=True)
class Separation:
    """A proof that segment `segment` of a query is impossible: with the fixed map and
    just the obstacles `omega` at their poses, its start and target lie in different
    components of the disc's free space (`labels`, 0 = no point of the cell is free)."""

    segment: int
    omega: tuple[Obstacle, ...]
    labels: np.ndarray
    start_label: int
    prover: "DiscProver"

    def in_start_component(self, pose: Pose) -> bool:
        """Whether `pose`'s position lies in the start's component: every such pose
        reaches none of the poses outside it (with `omega` in place)."""
        return self.prover.label_at(self.labels, pose) == self.start_label

    def split(self, candidates: Mapping[str, Pose]) -> tuple[frozenset[str], frozenset[str]]:
        """(names inside the start's component, names outside it)."""
        inside = frozenset(n for n, pose in candidates.items() if self.in_start_component(pose))
        return inside, frozenset(candidates) - inside


class DiscProver:
    """Disconnection proofs for one footprint on one grid (cheap to make: the map's tables
    are cached per grid and cell size)."""

    def __init__(self, grid: OccupancyGrid, footprint: Footprint) -> None:
        self.grid = grid
        self.radius = _inner_radius(footprint)  # metres
        res = float(grid.resolution)
        self.usable = self.radius / res > MIN_CELLS_FOR_PROOF
        self.m = _cell_multiple(self.radius / res) if self.usable else 1
        self.size = self.m * res  # metres, side of a proof cell
        self.slack = self.size * math.sqrt(0.5)  # farthest point of a cell from its centre
        # the padded grid starts one map cell before the map (that cell is blocked)
        self.x0 = float(grid.origin[0]) - res
        self.y0 = float(grid.origin[1]) - res
        self._obstacle_cuts: dict[tuple, tuple[slice, slice, np.ndarray]] = {}
        if self.usable:
            self.free = _cached(grid, ("proof cells", self.m, self.radius), self._fixed_free)
            self.fixed_labels = _cached(grid, ("proof labels", self.m, self.radius),
                                        lambda: label(self.free))

    # -- the proof -----------------------------------------------------------------------

    def prove(self, start: Pose, waypoints: Sequence[Pose],
              obstacles: Sequence[Obstacle]) -> Separation | None:
        """A separation of the first impossible segment, with a minimal set of obstacles
        (greedily dropped while the separation holds); None when nothing is proven."""
        if not self.usable:
            return None
        points = (start, *waypoints)
        labels = self.labels_with(obstacles)
        for segment, (a, b) in enumerate(zip(points, points[1:])):
            la, lb = self.label_at(labels, a), self.label_at(labels, b)
            if la == 0:
                return None  # the segment's start is in collision: the search says so itself
            if la != lb:
                return self.minimal(segment, a, b, obstacles, labels)
        return None

    def minimal(self, segment: int, a: Pose, b: Pose, obstacles: Sequence[Obstacle],
                labels: np.ndarray) -> Separation:
        """A minimal set of obstacles that keeps `a` and `b` apart, preferring the one that
        leaves `a` the smallest component (the most configurations proven unreachable):
        none if the fixed map separates them; else the best single obstacle; else obstacles
        dropped greedily, the farthest from `a` first."""
        if self.separates(self.fixed_labels, a, b):
            return self._separation(segment, (), self.fixed_labels, a)
        relevant = [o for o in obstacles if self._cut(o)[2].any()]
        best: tuple[int, Obstacle, np.ndarray] | None = None
        for obstacle in relevant:
            alone = self.labels_with([obstacle])
            if self.separates(alone, a, b):
                size = int(np.count_nonzero(alone == self.label_at(alone, a)))
                if best is None or size < best[0]:
                    best = (size, obstacle, alone)
        if best is not None:
            return self._separation(segment, (best[1],), best[2], a)
        kept = sorted(relevant, key=lambda o: -math.dist(o.pose[:2], a[:2]))
        for obstacle in list(kept):
            trial = [o for o in kept if o is not obstacle]
            trial_labels = self.labels_with(trial)
            if self.separates(trial_labels, a, b):
                kept, labels = trial, trial_labels
        return self._separation(segment, tuple(sorted(kept, key=lambda o: o.name)), labels, a)

    def _separation(self, segment: int, omega: tuple[Obstacle, ...], labels: np.ndarray,
                    start: Pose) -> Separation:
        return Separation(segment, omega, labels, self.label_at(labels, start), self)

    def separates(self, labels: np.ndarray, a: Pose, b: Pose) -> bool:
        la = self.label_at(labels, a)
        return la != 0 and la != self.label_at(labels, b)

    # -- components ----------------------------------------------------------------------

    def labels_with(self, obstacles: Sequence[Obstacle]) -> np.ndarray:
        """Component labels of the disc's free cells with `obstacles` in place."""
        if not obstacles:
            return self.fixed_labels
        free = self.free.copy()
        for obstacle in obstacles:
            rows, cols, cut = self._cut(obstacle)
            free[rows, cols] &= ~cut
        return label(free)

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
        from tampddl.motion.collision2d import footprint_of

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


def label(free: np.ndarray) -> np.ndarray:
    """8-connected components of `free` (1..n; 0 where not free)."""
    labels, _count = ndimage.label(free, structure=EIGHT)
    return labels


def _cell_multiple(radius_cells: float) -> int:
    """The largest odd m with m·√2/2 <= MARGIN·r (at least 1)."""
    m = max(1, math.floor(MARGIN * radius_cells / math.sqrt(0.5)))
    return m if m % 2 == 1 else m - 1
