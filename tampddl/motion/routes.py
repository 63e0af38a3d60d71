"""Routes on a 2D map: a guide that turns a long motion into short, easy ones.

A sampling planner finds a path through a large map slowly: on the paper's Maze map
(236 x 160 m, a 10 x 10 m Reeds-Shepp robot, 20 m corridors) RRTConnect needs 1-4 s for a
motion across the maze, so at a 1 s motion limit most such motions fail although they are
possible, and each failure teaches the task planner something false. Here the map is
coarsened, the cells where the body's disc fits are found from a distance transform, and
Dijkstra's algorithm gives the shortest chain of such cells from the start to the target;
line-of-sight shortcuts make it a polyline of a few corners. `routed_waypoints` turns the
corners into poses (heading along the next leg), and the motion planner plans the legs
in turn: most are free direct motions (no search), the rest short searches.

A route is only a guide: every leg is planned and checked by the planner with the real
footprint, so a route never makes a motion look possible that is not. When it fails the
caller runs its ordinary search.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable, Sequence

import numpy as np
from scipy import ndimage
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import dijkstra

from tampddl.manifest.model import Footprint
from tampddl.manifest.rosmap import OccupancyGrid
from tampddl.motion.collision2d import (convex_pieces, footprint_of, grid_cached, inner_radius,
                                        pieces_distance, rotation)
from tampddl.motion.raster import footprint_radius
from tampddl.motion.types import Obstacle, Pose

CELL_FRACTION = 0.2  # a route cell's side is about this fraction of the inscribed radius
MAX_CELLS = 250_000  # coarser cells past this (Dijkstra's time grows with the cells)
PLACEMENTS_KEPT = 8  # obstacle placements whose route grids are kept per finder (memory:
# up to four radii of graphs, tens of MB each on a door-sized body's fine cells)
CROWDING = 3.0  # extra cost per cell of clearance missing (keeps routes mid-corridor)
TREES_KEPT = 4  # shortest-path trees kept per placement and radius (one per start cell)
STEPS = ((0, 1), (1, 0), (1, 1), (1, -1))  # half the 8-neighbourhood (edges are undirected)


class RouteFinder:
    """Routes for one footprint on one grid; the fixed map's coarse cells are cached per
    grid, the obstacles' per placement."""

    def __init__(self, grid: OccupancyGrid, footprint: Footprint) -> None:
        self.grid = grid
        res = float(grid.resolution)
        self.inner = inner_radius(footprint)
        self.outer = footprint_radius(footprint)
        rows, cols = grid.occupied.shape
        k = max(1, round(CELL_FRACTION * max(self.inner, res) / res))
        while (rows / k) * (cols / k) > MAX_CELLS:
            k += 1
        self.k, self.size = k, k * res
        self.x0, self.y0 = float(grid.origin[0]), float(grid.origin[1])
        self.blocked = grid_cached(grid, ("route cells", k), self._coarse_blocked)
        self._grids: dict[tuple, _RouteGrid] = {}

    def route(self, start: Pose, goal: Pose,
              obstacles: Sequence[Obstacle] = ()) -> list[tuple[float, float]] | None:
        """Corners of a route from the start's position to the goal's, both included, for
        the widest disc that has one (the body turning freely first, its inscribed disc
        last); None when even the inscribed disc has none on the coarse cells."""
        grid = self._route_grid(obstacles)
        for radius in self.radii():
            found = grid.path(self.cell_of(start), self.cell_of(goal), radius,
                              reach=self.outer + self.size)
            if found is not None:
                cells, free = found
                corners = _spaced(_shortcut(cells, free, grid.clearance), self.outer / self.size,
                                  free, grid.clearance)
                points = [self.centre_of(cell) for cell in corners]
                return [tuple(start[:2]), *points[1:-1], tuple(goal[:2])]
        return None

    def radii(self) -> list[float]:
        """Clearances tried, widest first: room to turn, the body at any heading, half-way
        to the inscribed disc, the inscribed disc."""
        slack = self.size * math.sqrt(0.5)
        widest = [self.outer + 2 * slack, self.outer + slack,
                  (self.outer + self.inner) / 2 + slack, self.inner + slack]
        return sorted(set(widest), reverse=True)

    def cell_of(self, pose: Pose) -> tuple[int, int]:
        return (math.floor((pose[1] - self.y0) / self.size),
                math.floor((pose[0] - self.x0) / self.size))

    def centre_of(self, cell: tuple[int, int]) -> tuple[float, float]:
        return (self.x0 + (cell[1] + 0.5) * self.size, self.y0 + (cell[0] + 0.5) * self.size)

    def _route_grid(self, obstacles: Sequence[Obstacle]) -> "_RouteGrid":
        key = tuple((footprint_of(o.geometry), o.pose) for o in obstacles)
        found = self._grids.get(key)
        if found is None:
            if len(self._grids) >= PLACEMENTS_KEPT:
                self._grids.pop(next(iter(self._grids)))
            blocked = self.blocked.copy()
            for obstacle in obstacles:
                self._mark(blocked, obstacle)
            found = self._grids[key] = _RouteGrid(blocked, self.size)
        return found

    def _mark(self, blocked: np.ndarray, obstacle: Obstacle) -> None:
        """Block the coarse cells an obstacle's footprint reaches into."""
        pieces = [p @ rotation(float(obstacle.pose[2])).T + np.array(obstacle.pose[:2])
                  for p in convex_pieces(footprint_of(obstacle.geometry))]
        points = np.vstack(pieces)
        low = self.cell_of((points[:, 0].min(), points[:, 1].min(), 0.0))
        high = self.cell_of((points[:, 0].max(), points[:, 1].max(), 0.0))
        r0, c0 = max(0, low[0]), max(0, low[1])
        r1, c1 = min(blocked.shape[0], high[0] + 1), min(blocked.shape[1], high[1] + 1)
        if r1 <= r0 or c1 <= c0:
            return
        xs = self.x0 + (np.arange(c0, c1) + 0.5) * self.size
        ys = self.y0 + (np.arange(r0, r1) + 0.5) * self.size
        gx, gy = np.meshgrid(xs, ys)
        near = pieces_distance(pieces, gx.ravel(), gy.ravel()).reshape(gx.shape)
        blocked[r0:r1, c0:c1] |= near <= self.size * math.sqrt(0.5)

    def _coarse_blocked(self) -> np.ndarray:
        """A coarse cell is blocked when any map cell in it is (the map's edge is blocked:
        the last partial cells are padded with blocked cells)."""
        k = self.k
        occupied = self.grid.occupied
        rows, cols = -(-occupied.shape[0] // k) * k, -(-occupied.shape[1] // k) * k
        padded = np.ones((rows, cols), dtype=bool)
        padded[: occupied.shape[0], : occupied.shape[1]] = occupied
        return padded.reshape(rows // k, k, cols // k, k).any(axis=(1, 3))


class _RouteGrid:
    """One placement's coarse cells: clearances, and Dijkstra's algorithm over the cells
    with enough of it."""

    def __init__(self, blocked: np.ndarray, size: float) -> None:
        self.blocked, self.size = blocked, size
        # metres from a cell's centre to the nearest blocked cell's centre, less half that
        # cell's diagonal: about the distance to the blocked space
        distance = ndimage.distance_transform_edt(~blocked) * size
        self.clearance = distance - size * math.sqrt(0.5)
        self._layers: dict[float, _Layer | None] = {}

    def cost(self, radius: float) -> np.ndarray:
        """Cost of a step per cell: 1 where the body turns freely, more the less room
        there is, so that routes keep to the middle of corridors."""
        want = radius + 2 * self.size
        return 1.0 + CROWDING * np.maximum(0.0, want - self.clearance) / self.size

    def path(self, start: tuple[int, int], goal: tuple[int, int], radius: float,
             reach: float) -> tuple[list[tuple[int, int]], np.ndarray] | None:
        """Cells from the start's to the goal's through cells with at least `radius` of
        clearance, and the cells allowed. The start and the goal are joined to the
        nearest such cell within `reach` metres by a straight line (they are the caller's
        poses, which the planner checks). None when they see each other (the direct
        motion is the planner's first try anyway) or there is no such chain."""
        shape = self.blocked.shape
        if not all(0 <= c[0] < shape[0] and 0 <= c[1] < shape[1] for c in (start, goal)):
            return None
        layer = self._layer(radius)
        if layer is None:
            return None
        ends = [layer.attach(end, reach / self.size) for end in (start, goal)]
        if ends[0] is None or ends[1] is None:
            return None
        free = layer.free.copy()
        for end, (cell, line) in zip((start, goal), ends):
            free[line] = True
        if free[_line(start, goal)].all():
            return None
        chain = layer.chain(ends[0][0], ends[1][0])
        if chain is None:
            return None
        return [start, *chain, goal], free

    def _layer(self, radius: float) -> "_Layer | None":
        if radius not in self._layers:
            free = self.clearance >= radius
            self._layers[radius] = _Layer(free, self.cost(radius)) if free.any() else None
        return self._layers[radius]


class _Layer:
    """The cells with enough clearance for one radius, their graph, and the shortest-path
    trees grown so far (one per source cell)."""

    def __init__(self, free: np.ndarray, cost: np.ndarray) -> None:
        self.free = free
        self.nearest = ndimage.distance_transform_edt(
            ~free, return_distances=False, return_indices=True).astype(np.int32)
        self.index = np.full(free.shape, -1, dtype=np.int64)
        self.index[free] = np.arange(int(free.sum()))
        self.cells = np.argwhere(free)
        self.graph = _graph(free, self.index, cost)
        self._trees: dict[int, np.ndarray] = {}

    def attach(self, end: tuple[int, int],
               reach: float) -> tuple[tuple[int, int], tuple[np.ndarray, np.ndarray]] | None:
        """The free cell nearest to `end` and the line of cells to it; None beyond
        `reach` cells."""
        target = (int(self.nearest[0][end]), int(self.nearest[1][end]))
        if math.hypot(target[0] - end[0], target[1] - end[1]) > reach:
            return None
        return target, _line(end, target)

    def chain(self, a: tuple[int, int], b: tuple[int, int]) -> list[tuple[int, int]] | None:
        """The cheapest chain of free cells from a to b, both included."""
        source, node = int(self.index[a]), int(self.index[b])
        if source not in self._trees:
            if len(self._trees) >= TREES_KEPT:
                self._trees.pop(next(iter(self._trees)))
            self._trees[source] = dijkstra(self.graph, directed=False, indices=source,
                                           return_predecessors=True)[1]
        predecessors = self._trees[source]
        if node != source and predecessors[node] < 0:
            return None
        chain = [node]
        while chain[-1] != source:
            chain.append(int(predecessors[chain[-1]]))
        return [tuple(int(v) for v in self.cells[n]) for n in reversed(chain)]


def _line(a: tuple[int, int], b: tuple[int, int]) -> tuple[np.ndarray, np.ndarray]:
    """The cells on the segment between the centres of a and b (sampled at a quarter cell)."""
    steps = max(1, math.ceil(4 * math.hypot(b[0] - a[0], b[1] - a[1])))
    t = np.linspace(0.0, 1.0, steps + 1)
    return (np.rint(a[0] + t * (b[0] - a[0])).astype(int),
            np.rint(a[1] + t * (b[1] - a[1])).astype(int))


def _shortcut(cells: list[tuple[int, int]], free: np.ndarray,
              clearance: np.ndarray) -> list[tuple[int, int]]:
    """The corners of `cells` after greedy line-of-sight shortcuts through `free` cells
    that keep at least the clearance of the stretch of `cells` they replace (a shortcut
    does not cut a corner closer to the walls than the route went)."""
    along = np.array([clearance[c] for c in cells])
    corners = [cells[0]]
    i = 0
    while i < len(cells) - 1:
        j = i + 1
        while j + 1 < len(cells) and _sees(cells[i], cells[j + 1], free, clearance,
                                             along[i : j + 2].min()):
            j += 1
        corners.append(cells[j])
        i = j
    return corners


def _sees(a: tuple[int, int], b: tuple[int, int], free: np.ndarray, clearance: np.ndarray,
          least: float) -> bool:
    """The segment from a to b runs through `free` cells with at least `least` clearance."""
    line = _line(a, b)
    return bool((free[line] & (clearance[line] >= least - 1e-9)).all())


def _graph(free: np.ndarray, index: np.ndarray, cost: np.ndarray) -> coo_matrix:
    """The 8-neighbour graph of the free cells, edges weighted by their length in cells
    times the mean cost of their two cells."""
    sources, targets, weights = [], [], []
    rows, cols = free.shape
    for dr, dc in STEPS:
        a = free[: rows - dr, max(0, -dc) : cols - max(0, dc)]
        b = free[dr:, max(0, dc) : cols - max(0, -dc) or None][:, : a.shape[1]]
        both = a & b
        ia = index[: rows - dr, max(0, -dc) : cols - max(0, dc)][both]
        ib = index[dr:, max(0, dc) : cols - max(0, -dc) or None][:, : a.shape[1]][both]
        ca = cost[: rows - dr, max(0, -dc) : cols - max(0, dc)][both]
        cb = cost[dr:, max(0, dc) : cols - max(0, -dc) or None][:, : a.shape[1]][both]
        sources.append(ia)
        targets.append(ib)
        weights.append(math.hypot(dr, dc) * (ca + cb) / 2)
    n = int(free.sum())
    return coo_matrix((np.concatenate(weights), (np.concatenate(sources),
                                                 np.concatenate(targets))), shape=(n, n)).tocsr()


def _spaced(corners: list[tuple[int, int]], gap: float, free: np.ndarray,
            clearance: np.ndarray) -> list[tuple[int, int]]:
    """`corners` without those closer than `gap` cells to the last one kept or to the end
    (the ends are kept): the grid's staircases become legs the body can drive. A corner is
    dropped only where the segment that replaces its two legs keeps their clearance:
    dropping one at a corridor's mouth used to cut the corner through the wall or a door."""
    kept = [corners[0]]
    for here, after in zip(corners[1:-1], corners[2:]):
        close = min(math.dist(here, kept[-1]), math.dist(here, corners[-1])) < gap
        legs = np.concatenate([np.stack(_line(kept[-1], here)), np.stack(_line(here, after))],
                              axis=1)
        if not (close and _sees(kept[-1], after, free, clearance,
                                clearance[tuple(legs)].min())):
            kept.append(here)
    kept.append(corners[-1])
    return kept


def routed_waypoints(corners: Sequence[tuple[float, float]], start: Pose, goal: Pose,
                     reverses: bool) -> list[Pose]:
    """The poses to pass through: each inner corner with the heading from the corner
    before it to the one after it (or the opposite heading, whichever is nearer the previous pose's, when the body
    may drive backwards), then the goal."""
    poses: list[Pose] = []
    heading = float(start[2])
    for before, here, there in zip(corners, corners[1:-1], corners[2:]):
        forward = math.atan2(there[1] - before[1], there[0] - before[0])
        if reverses and abs(_angle(forward + math.pi - heading)) < abs(_angle(forward - heading)):
            forward = _angle(forward + math.pi)
        heading = heading + _angle(forward - heading)  # continuous with the previous pose
        poses.append((float(here[0]), float(here[1]), heading))
    poses.append(tuple(goal))
    return poses


def _angle(a: float) -> float:
    """`a` wrapped into [-π, π)."""
    return (a + math.pi) % (2 * math.pi) - math.pi


# -- turning on the spot -------------------------------------------------------------------
#
# A square 10 m robot in a 15 m pocket cannot swing its heading round by driving (a
# Reeds-Shepp curve between two poses sweeps the walls), and a sampling planner almost
# never finds the many short back-and-forth moves that turn it where it stands: the
# motion exists and the search fails. A body that may reverse turns on the spot through
# poses a small heading step apart (OMPL's shortest Reeds-Shepp path between two of them
# strays about ρ·step/4 from the spot), wherever the disc it sweeps is free.

TURN_REACH = 4.0  # a place to turn is looked for up to this many body radii from a pose


def turn_step(turning_radius: float | None, resolution: float) -> float:
    """Heading step between the poses of a turn on the spot: a Reeds-Shepp car strays at
    most a map cell from the spot (an SE(2) body turns in place anyway)."""
    if not turning_radius:
        return 0.25
    return min(0.2, 4.0 * resolution / turning_radius)


@dataclass(frozen=True)
class Turning:
    """Where a body turns on the spot: `is_free` checks one pose (the real footprint and the
    query's obstacles), at headings `arc` radians apart; places to turn are looked for
    every `spacing` metres up to `reach` metres along a line; a turn's poses are `step`
    radians apart."""

    is_free: Callable[[Pose], bool]
    step: float
    reach: float
    spacing: float
    arc: float

    def turns(self, position: tuple[float, float], start: float, end: float) -> bool:
        """The body turns at `position` from heading `start` to `end` (sampled: a filter,
        the planner checks the motions)."""
        count = max(1, math.ceil(abs(end - start) / self.arc))
        return all(self.is_free((position[0], position[1], start + (end - start) * k / count))
                   for k in range(count + 1))

    def point(self, pose: Pose, reverses: bool) -> tuple[float, float] | None:
        """The point nearest to `pose` on its heading line where the body turns through
        every heading, reached by a straight motion; None within the reach."""
        found = self._slide(pose[:2], float(pose[2]), reverses,
                            lambda here: (here, float(pose[2]) + 2 * math.pi))
        return None if found is None else found[0]

    def toward(self, here: tuple[float, float], heading: float, there: tuple[float, float],
               reverses: bool) -> tuple[tuple[float, float], float] | None:
        """The point nearest to `here` on the line it was reached along (`heading`) where
        the body turns to head for `there`, and that heading; None within the reach."""
        return self._slide(here, heading, reverses,
                           lambda p: (p, _along(p, there, heading, reverses)))

    def _slide(self, origin: Sequence[float], heading: float, reverses: bool,
               turn: Callable[[tuple[float, float]], tuple[tuple[float, float], float]]
               ) -> tuple[tuple[float, float], float] | None:
        """The first point from `origin` along `heading` (ahead, then behind when the body
        reverses, growing apart) where `turn` gives a heading the body turns to; a direction
        ends where the straight motion along it is blocked (sampled every `spacing`)."""
        directions = [1.0, -1.0] if reverses else [1.0]
        for k in range(math.floor(self.reach / self.spacing) + 1):
            for sign in list(directions)[: 1 if k == 0 else 2]:
                d = sign * k * self.spacing
                here = (origin[0] + d * math.cos(heading), origin[1] + d * math.sin(heading))
                if not self.is_free((*here, heading)):
                    directions.remove(sign)
                    continue
                target = turn(here)
                if self.turns(here, heading, target[1]):
                    return target
        return None


def pivoted_waypoints(corners: Sequence[tuple[float, float]], start: Pose, goal: Pose,
                      reverses: bool, turning: Turning) -> list[Pose]:
    """The poses to pass through along `corners` (the first may be a turning point on the
    start's heading line, the last one on the goal's): straight legs, the body heading
    along each (backwards when it reverses and that turns it less), turning on the spot at
    each corner, or at the nearest point on the line it came along where it can; where it
    cannot, the corner's pose heads half-way between its legs. Ends with the goal."""
    poses: list[Pose] = []
    heading, last = float(start[2]), len(corners) - 1
    for i, here in enumerate(corners):
        if i < last:
            after = _along(here, corners[i + 1], heading, reverses)
        else:
            after = heading + _angle(float(goal[2]) - heading)
        if abs(after - heading) > 1e-9 and not turning.turns(here, heading, after):
            moved = turning.toward(here, heading, corners[i + 1], reverses) \
                if 0 < i < last else None
            if moved is None:
                if 0 < i < last:
                    poses.append((here[0], here[1], heading + _angle(after - heading) / 2))
                heading = after
                continue
            here, after = moved
        at_goal = i == last and math.dist(here, goal[:2]) < 1e-9
        if not at_goal and (i > 0 or math.dist(here, start[:2]) > 1e-9):
            poses.append((here[0], here[1], heading))
        poses += _turn(here, heading, after, turning.step)[: -1 if at_goal else None]
        heading = after
    return [*poses, tuple(goal)]


def _along(here: tuple[float, float], there: tuple[float, float], heading: float,
           reverses: bool) -> float:
    """The heading from `here` to `there` (or the opposite one, when the body reverses and
    it is nearer `heading`), continuous with `heading`."""
    forward = math.atan2(there[1] - here[1], there[0] - here[0])
    if reverses and abs(_angle(forward + math.pi - heading)) < abs(_angle(forward - heading)):
        forward += math.pi
    return heading + _angle(forward - heading)


def _turn(position: tuple[float, float], start: float, end: float, step: float) -> list[Pose]:
    """The poses after `start` of a turn on the spot to `end`, `step` radians apart."""
    count = math.ceil(abs(end - start) / step - 1e-9)
    return [(position[0], position[1], start + (end - start) * k / count)
            for k in range(1, count + 1)]
