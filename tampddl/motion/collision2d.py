"""2D collision checking of a footprint on an occupancy grid, with movable obstacles.

The map is the truth at its own resolution: the fixed obstacles are the cells that are not
known free (occupied or unknown) and everything outside the map. A footprint at a pose
*collides* when its interior overlaps the interior of such a cell (touching along an edge or
at a corner is free), exactly what ``OccupancyGrid.is_free_polygon`` decides.

``GridChecker`` is the fast checker. The footprint is rasterized once per heading bin and
sub-cell phase into *runs* (row offset, first column, end column) relative to the cell that
holds the pose; each run is conservative (see ``FootprintTables``). The map is stored as
row-wise prefix counts of its blocked cells, so the number of blocked cells under a run is
one subtraction; a check is then one numpy gather of 2 x (number of rows) values, whatever
the footprint's area. Each movable obstacle is rasterized at its pose into its own small
prefix-count layer, so a check says *which* obstacles are hit. Most poses need no gather: a
distance field classes each cell as surely free or surely blocked at any heading
(``cell_classes``), a footprint vertex inside a blocked cell proves a collision (``_probe``),
and each obstacle is surely missed or surely hit from most blocks of pose cells.

``ShapelyChecker`` is the exact, slow reference: polygons traced from the same cells and one
shapely ``intersects`` per polygon, as the paper's code checks. Benchmarks and tests compare
the two.

Everything outside this module is in metres and radians; cell indices never leave it.
"""

from __future__ import annotations

import math
from array import array
from dataclasses import dataclass, field
from typing import Any, Iterable, Sequence
from weakref import WeakKeyDictionary

import numpy as np
import shapely

from tampddl.manifest.model import Footprint
from tampddl.manifest.rosmap import OccupancyGrid
from tampddl.motion.types import FIXED, FREE, BatchReport, CollisionReport, Obstacle, Pose, as_poses
from tampddl.motion.raster import (  # noqa: F401  (some re-exported for the tests)
    EPS, FootprintTables, Runs, convex_pieces, convex_runs, default_precision,
    footprint_of, footprint_polygon, footprint_radius, footprint_tables, polygon_runs,
    rotation, runs_mask,
)


# -- layers of blocked cells ------------------------------------------------------------


@dataclass(eq=False)
class Layer:
    """Blocked cells as row-wise prefix counts: ``prefix[r, c]`` = blocked cells in row r
    left of column c, so a run's count is ``prefix[r, end] - prefix[r, first]``.

    ``row0, col0`` are the map cell of ``prefix[0, 0]``; methods take *local* cells
    (i, j) = (row - row0, col - col0). The layer is padded by 2 x extent + 1 cells around
    what it holds, so a pose cell in ``window`` (local, half-open) indexes it without bounds
    checks, and a pose cell outside it is more than ``extent`` cells away from all it holds.
    """

    prefix: np.ndarray
    row0: int
    col0: int
    extent: int
    _flat: np.ndarray = field(init=False, repr=False)

    def __post_init__(self) -> None:
        self._flat = self.prefix.ravel()
        rows, cols = self.prefix.shape[0], self.prefix.shape[1] - 1
        e = self.extent
        self.window = (e, rows - e, e, cols - e)

    @classmethod
    def from_mask(
        cls, mask: np.ndarray, row0: int, col0: int, extent: int, fill: bool, stride: int = 1
    ) -> "Layer":
        """A layer over ``mask`` (its cell [0, 0] is map cell (row0, col0)), padded with
        ``fill`` (True for the map: outside it everything is blocked), and on the right up to
        a row length that is a multiple of ``stride`` (tables' offsets are cached per row
        length, so obstacles of similar sizes share them)."""
        pad = 2 * extent + 1
        extra = -(mask.shape[1] + 2 * pad + 1) % stride
        padded = np.pad(mask, ((pad, pad), (pad, pad + extra)), constant_values=fill)
        prefix = np.zeros((padded.shape[0], padded.shape[1] + 1), dtype=np.int32)
        np.cumsum(padded, axis=1, dtype=np.int32, out=prefix[:, 1:])
        return cls(prefix, row0 - pad, col0 - pad, extent)

    @property
    def blocked(self) -> np.ndarray:
        """The padded mask of blocked cells (local coordinates)."""
        return np.diff(self.prefix, axis=1) > 0

    def hit(self, tables: FootprintTables, table: int, i: int, j: int) -> bool:
        """Whether a table placed at local pose cell (i, j), inside ``window``, covers a
        blocked cell: one gather and one signed sum."""
        stride, e = self.prefix.shape[1], self.extent
        offsets, signs = tables.offsets(table, stride)
        return bool(self._flat[(i - e) * stride + (j - e) :].take(offsets).dot(signs))

    def count_runs(self, runs: Runs) -> int:
        """Blocked cells under runs given in map cells (all within the padded layer)."""
        rows, first, end = runs
        r = rows - self.row0
        return int((self.prefix[r, end - self.col0] - self.prefix[r, first - self.col0]).sum())

    def count_many(
        self, tables: FootprintTables, table: np.ndarray, i: np.ndarray, j: np.ndarray
    ) -> np.ndarray:
        """Blocked cells under each table at each local pose cell (inside ``window``),
        vectorised over the poses in chunks of bounded memory."""
        rows, first, end = tables.padded()
        stride = self.prefix.shape[1]
        out = np.empty(len(table), dtype=np.int64)
        chunk = max(1, 1_000_000 // max(1, rows.shape[1]))
        for s in range(0, len(table), chunk):
            t = table[s : s + chunk]
            base = (i[s : s + chunk] * stride + j[s : s + chunk])[:, None] + rows[t] * stride
            ends = self._flat[base + end[t]].sum(axis=1, dtype=np.int64)
            out[s : s + chunk] = ends - self._flat[base + first[t]].sum(axis=1, dtype=np.int64)
        return out


# -- the map, cached per grid: its layer and its cell classes --------------------------

FREE_CELL, BLOCKED_CELL, AMBIGUOUS_CELL = 0, 1, 2
NEAR_MOVABLE = 4  # added to a class in a checker's cell codes

_GRID_CACHE: "WeakKeyDictionary[OccupancyGrid, dict[tuple, Any]]" = WeakKeyDictionary()


def grid_cached(grid: OccupancyGrid, key: tuple, build: Any) -> Any:
    """`build()`, once per grid and key: tables derived from a map, kept while the grid lives."""
    cache = _GRID_CACHE.setdefault(grid, {})
    if key not in cache:
        cache[key] = build()
    return cache[key]


def fixed_layer(grid: OccupancyGrid, extent: int) -> Layer:
    """The map's blocked cells as a layer, cached per grid and extent (maps are large)."""
    return grid_cached(
        grid, ("layer", extent), lambda: Layer.from_mask(grid.occupied, 0, 0, extent, fill=True)
    )


def cell_classes(grid: OccupancyGrid, extent: int, rho: float, inner: float) -> np.ndarray:
    """For each local cell of ``fixed_layer(grid, extent)``: FREE_CELL when a footprint
    posed anywhere in the cell, at any heading, is free of the map; BLOCKED_CELL when it
    surely overlaps a blocked cell; else AMBIGUOUS_CELL (the tables decide).

    From the distance field D (cell centre to the nearest blocked cell centre, in cells) and
    a pose p within sqrt(2)/2 of its cell's centre: the footprint lies within ``rho`` of p,
    and a blocked cell's interior comes within D - sqrt(2) of p, so D >= rho + sqrt(2) is
    free; the footprint holds the open disc of radius ``inner`` about p, and the nearest
    blocked centre is within D + sqrt(2)/2 of p, so D + sqrt(2)/2 < inner is blocked.
    """

    def build() -> np.ndarray:
        distance = grid_cached(grid, ("distance", extent), lambda: _distance_field(grid, extent))
        classes = np.full(distance.shape, AMBIGUOUS_CELL, dtype=np.int8)
        # A margin of 1e-3 cells covers the float32 rounding of the distances.
        classes[distance >= rho + math.sqrt(2) + 1e-3] = FREE_CELL
        classes[distance + math.sqrt(0.5) < inner - 1e-3] = BLOCKED_CELL
        return classes

    return grid_cached(grid, ("classes", extent, rho, inner), build)


def _distance_field(grid: OccupancyGrid, extent: int) -> np.ndarray:
    from scipy import ndimage  # only here: the rest of the module needs no scipy

    blocked = fixed_layer(grid, extent).blocked
    return ndimage.distance_transform_edt(~blocked).astype(np.float32)


# -- the fast checker -------------------------------------------------------------------

BLOCK_SHIFT = 2  # movables are looked up per block of 4 x 4 cells
STRIDE_STEP = 64  # movables' layers have row lengths in steps of this many cells
BLOCK_HALF_DIAGONAL = math.sqrt(2) * (1 << BLOCK_SHIFT) / 2  # cells, centre to corner


@dataclass(frozen=True)
class _Movable:
    name: str
    polygon: shapely.Geometry  # world coordinates
    pieces: list[np.ndarray] = field(repr=False)  # convex pieces in map cells
    layer: Layer  # its cells; local cells are the map layer's minus (di, dj)
    di: int
    dj: int
    mask: bytes = field(repr=False)  # the layer's cells, row-major, for probes
    width: int  # columns of mask
    # Layer.hit's data at hand, as for the map
    flat: np.ndarray = field(repr=False)
    stride: int
    offsets: list[tuple[np.ndarray, np.ndarray] | None] = field(repr=False)

    def window(self) -> tuple[int, int, int, int]:
        """Pose cells (local to the map's layer) for which its layer can be indexed."""
        r0, r1, c0, c1 = self.layer.window
        return r0 + self.di, r1 + self.di, c0 + self.dj, c1 + self.dj


@dataclass(frozen=True)
class _Group:
    """The movables a block of pose cells may hit: surely, or to be checked with the tables;
    ``reports`` are the answers when only sure ones are near, by the cell's class."""

    sure: frozenset[str] = frozenset()
    unsure: tuple[_Movable, ...] = ()
    reports: tuple[CollisionReport, CollisionReport] = (FREE, FIXED)

    @classmethod
    def of(cls, sure: Iterable[str], unsure: Iterable[_Movable]) -> "_Group":
        names = frozenset(sure)
        reports = (CollisionReport(False, names), CollisionReport(True, names))
        return cls(names, tuple(unsure), reports)


class GridChecker:
    """Collision checker of one footprint on an occupancy grid (see the module docstring).

    ``tolerance`` (cells) bounds the margin of a heading bin and ``phases`` sets the sub-cell
    positions per axis (default: ``default_precision``): the footprint's cells are
    over-approximated by at most ``tolerance + 1/phases`` cells (``slack``, in metres).
    ``check`` is conservative: it never says free where the footprint overlaps a blocked cell
    or an obstacle's cell. ``check_exact`` removes the slack for the poses ``check`` finds in
    collision. Not thread-safe (tables are built on first use).

    Most poses are settled without the tables: ``cell_classes`` says when a pose's cell is
    surely free or surely blocked for any heading, and each movable's distance to the blocks
    of pose cells says when it is surely missed or surely hit.
    """

    dimension = 2

    def __init__(
        self,
        grid: OccupancyGrid,
        footprint: Footprint,
        obstacles: Sequence[Obstacle] = (),
        tolerance: float | None = None,
        phases: int | None = None,
    ) -> None:
        self.grid = grid
        self.footprint = footprint = tuple((float(x), float(y)) for x, y in footprint)
        self.resolution = res = float(grid.resolution)
        finest = default_precision(footprint_radius(footprint) / res)
        tolerance = finest[0] if tolerance is None else tolerance
        phases = finest[1] if phases is None else phases
        if phases < 1 or tolerance < 0:
            raise ValueError("phases must be at least 1 and tolerance not negative")
        self.tables = tables = footprint_tables(footprint, res, float(tolerance), phases)
        self.pieces = convex_pieces(footprint)  # metres, for check_exact
        self.inner = inner_radius(footprint) / res  # cells
        self.fixed = fixed = fixed_layer(grid, tables.extent)
        self._blocked = grid_cached(grid, ("mask", tables.extent), lambda: fixed.blocked.tobytes())
        self._vertices = [(x / res, y / res) for x, y in footprint]  # probes, in cells
        self.classes = cell_classes(grid, tables.extent, tables.rho, self.inner)
        # bytes index faster than numpy, one value at a time
        self._classes = grid_cached(
            grid, ("class bytes", tables.extent, tables.rho, self.inner), self.classes.tobytes
        )
        self._width = self.classes.shape[1]
        self._scale = 1.0 / res
        # World position of the map layer's local cell (0, 0), and the window of pose cells.
        self._x0 = float(grid.origin[0]) + fixed.col0 * res
        self._y0 = float(grid.origin[1]) + fixed.row0 * res
        r0, r1, c0, c1 = fixed.window
        self._window = (float(r0), float(r1), float(c0), float(c1))
        self._kb = tables.bins / (2 * math.pi)
        self._stride = fixed.prefix.shape[1]
        self._flat = fixed.prefix.ravel()
        self._offsets = tables.offset_cache(self._stride)
        self.movables = [self._movable(o) for o in obstacles]
        self.names = tuple(o.name for o in obstacles)
        self._reports: dict[tuple[bool, frozenset[str]], CollisionReport] = {}
        self._block_cols = -(-self._width // (1 << BLOCK_SHIFT))
        self._block_codes = self._code_blocks()
        self._blocks, self._groups = self._group_blocks()
        self._codes = self._cell_codes()
        self._phases, self._bins, self._extent = tables.phases, tables.bins, tables.extent

    # -- protocol ------------------------------------------------------------------------

    @property
    def bounds(self) -> tuple[tuple[float, ...], tuple[float, ...]]:
        return self.grid.bounds

    @property
    def slack(self) -> float:
        """Metres by which a check may over-approximate the footprint (beyond cell rounding)."""
        return (self.tables.margin + 1.0 / self.tables.phases) * self.resolution

    def check(self, pose: Pose) -> CollisionReport:
        # The hot path of every planner: plain floats, bytes and lists until a gather.
        u = (pose[0] - self._x0) * self._scale
        v = (pose[1] - self._y0) * self._scale
        r0, r1, c0, c1 = self._window
        if not (r0 <= v < r1 and c0 <= u < c1):  # also rejects NaN
            return FIXED  # wholly outside the map
        i, j = int(v), int(u)
        code = self._codes[i * self._width + j]
        if code < AMBIGUOUS_CELL:
            return FIXED if code else FREE  # settled by the cell's class, no movable near
        yaw = pose[2]
        turn = (math.cos(yaw), math.sin(yaw))
        if code == AMBIGUOUS_CELL:  # no movable near: probes, then one gather
            if _probe(self._blocked, self._width, self._vertices, u, v, turn):
                return FIXED
            p = self._phases  # _table, inlined
            k = math.floor(yaw * self._kb + 0.5) % self._bins
            table = (k * p + min(int((v - i) * p), p - 1)) * p + min(int((u - j) * p), p - 1)
            e = self._extent
            offsets, signs = self._offsets[table] or self.tables.offsets(table, self._stride)
            hit = self._flat[(i - e) * self._stride + (j - e) :].take(offsets).dot(signs)
            return FIXED if hit else FREE
        kind = code & 3
        block = (i >> BLOCK_SHIFT) * self._block_cols + (j >> BLOCK_SHIFT)
        group = self._groups[self._blocks[block]]
        if kind != AMBIGUOUS_CELL and not group.unsure:
            return group.reports[kind]
        table = -1  # computed when first needed: probes settle most collisions without it
        if kind == AMBIGUOUS_CELL:
            fixed = _probe(self._blocked, self._width, self._vertices, u, v, turn)
            if not fixed:
                table = self._table(yaw, u - j, v - i)
                fixed = self._fixed_hit(table, i, j)
        else:
            fixed = kind == BLOCKED_CELL
        hits = self._hits(group, table, u, v, turn, yaw) if group.unsure else group.sure
        if not hits:
            return FIXED if fixed else FREE
        return self._report(fixed, hits)

    def is_free(self, pose: Pose) -> bool:
        u = (pose[0] - self._x0) * self._scale
        v = (pose[1] - self._y0) * self._scale
        r0, r1, c0, c1 = self._window
        if not (r0 <= v < r1 and c0 <= u < c1):
            return False
        i, j = int(v), int(u)
        code = self._codes[i * self._width + j]
        if code < AMBIGUOUS_CELL:
            return not code
        kind = code & 3
        if kind == BLOCKED_CELL:
            return False
        block = (i >> BLOCK_SHIFT) * self._block_cols + (j >> BLOCK_SHIFT)
        group = self._groups[self._blocks[block]]
        if group.sure:
            return False
        if kind == FREE_CELL and not group.unsure:
            return True
        yaw = pose[2]
        turn = (math.cos(yaw), math.sin(yaw))
        table = -1
        if kind == AMBIGUOUS_CELL:
            if _probe(self._blocked, self._width, self._vertices, u, v, turn):
                return False
            table = self._table(yaw, u - j, v - i)
            if self._fixed_hit(table, i, j):
                return False
        return not self._hits(group, table, u, v, turn, yaw)

    # -- more ----------------------------------------------------------------------------

    def check_batch(self, poses: Iterable[Pose] | np.ndarray) -> BatchReport:
        """``check`` for an (N, 3) array of poses at once, vectorised; the same answers."""
        q = as_poses(poses, 3)
        u = (q[:, 0] - self._x0) * self._scale
        v = (q[:, 1] - self._y0) * self._scale
        r0, r1, c0, c1 = self._window
        inside = (v >= r0) & (v < r1) & (u >= c0) & (u < c1)  # NaN is outside
        fixed = ~inside
        hits = np.zeros((len(q), len(self.movables)), dtype=bool)
        idx = np.flatnonzero(inside)
        if not idx.size:
            return BatchReport(fixed, hits, self.names)
        i, j = v[idx].astype(np.int64), u[idx].astype(np.int64)  # positive: truncation floors
        table = self._tables_of(q[idx, 2], u[idx] - j, v[idx] - i)
        kind = self.classes[i, j]
        fixed[idx] = kind == BLOCKED_CELL
        unsure = np.flatnonzero(kind == AMBIGUOUS_CELL)
        if unsure.size:
            counts = self.fixed.count_many(self.tables, table[unsure], i[unsure], j[unsure])
            fixed[idx[unsure]] = counts > 0
        if self.movables:
            self._batch_hits(hits, idx, table, i, j)
        return BatchReport(fixed, hits, self.names)

    def check_exact(self, pose: Pose) -> CollisionReport:
        """``check`` without its slack: exact at the map's resolution for the map, exact
        polygon overlap for obstacles. Costs a rasterization when ``check`` collides."""
        fast = self.check(pose)
        cell = self._cell(pose)
        if fast.free or cell is None:
            return fast  # check is conservative, so free is final; wholly outside is exact
        fixed = fast.fixed
        if fixed and self.classes[cell] == AMBIGUOUS_CELL:
            runs = polygon_runs(self._in_cells(self.pieces, pose), grow=-EPS)
            fixed = self.fixed.count_runs(runs) > 0
        hits: frozenset[str] = frozenset()
        if fast.obstacles:
            robot = self.polygon_at(pose)
            near = [m for m in self.movables if m.name in fast.obstacles]
            hits = frozenset(m.name for m in near if overlaps(robot, m.polygon))
        return CollisionReport(bool(fixed), hits)

    def prepare(self) -> None:
        """Build every table now rather than on first use (for steady timings)."""
        layers = [self.fixed] + [m.layer for m in self.movables]
        for stride in {layer.prefix.shape[1] for layer in layers}:
            for table in range(self.tables.count):
                self.tables.offsets(table, stride)
        self.tables.padded()

    def polygon_at(self, pose: Pose) -> shapely.Geometry:
        """The footprint at a pose, in world coordinates."""
        return placed_polygon(self.footprint, pose)

    # -- internals -----------------------------------------------------------------------

    def _cell(self, pose: Pose) -> tuple[int, int] | None:
        u = (pose[0] - self._x0) * self._scale
        v = (pose[1] - self._y0) * self._scale
        r0, r1, c0, c1 = self._window
        return (int(v), int(u)) if r0 <= v < r1 and c0 <= u < c1 else None

    def _fixed_hit(self, table: int, i: int, j: int) -> bool:
        # Layer.hit, inlined with the map's offsets at hand: the costly case.
        found = self._offsets[table] or self.tables.offsets(table, self._stride)
        e = self.tables.extent
        return bool(self._flat[(i - e) * self._stride + (j - e) :].take(found[0]).dot(found[1]))

    def _table(self, yaw: float, fx: float, fy: float) -> int:
        p = self.tables.phases
        k = math.floor(yaw * self._kb + 0.5) % self.tables.bins
        return (k * p + min(int(fy * p), p - 1)) * p + min(int(fx * p), p - 1)

    def _tables_of(self, yaw: np.ndarray, fx: np.ndarray, fy: np.ndarray) -> np.ndarray:
        p, bins = self.tables.phases, self.tables.bins
        k = np.floor(yaw * self._kb + 0.5).astype(np.int64) % bins
        px = np.minimum((fx * p).astype(np.int64), p - 1)
        py = np.minimum((fy * p).astype(np.int64), p - 1)
        return (k * p + py) * p + px

    def _hits(
        self,
        group: _Group,
        table: int,
        u: float,
        v: float,
        turn: tuple[float, float],
        yaw: float,
    ) -> frozenset[str]:
        """Sure hits plus the unsure movables that probes or tables find, for a pose at
        local cell coordinates (u, v); ``table`` is -1 until needed."""
        found = []
        i, j = int(v), int(u)
        for m in group.unsure:
            a, b = i - m.di, j - m.dj
            w0, w1, w2, w3 = m.layer.window
            if not (w0 <= a < w1 and w2 <= b < w3):
                continue
            if _probe(m.mask, m.width, self._vertices, u - m.dj, v - m.di, turn):
                found.append(m.name)
                continue
            if table < 0:
                table = self._table(yaw, u - j, v - i)
            offsets, signs = m.offsets[table] or self.tables.offsets(table, m.stride)
            e = self.tables.extent
            if m.flat[(a - e) * m.stride + (b - e) :].take(offsets).dot(signs):
                found.append(m.name)
        return group.sure.union(found) if found else group.sure

    def _report(self, fixed: bool, hits: frozenset[str]) -> CollisionReport:
        """Reports are immutable: reuse one per answer rather than build one per check."""
        key = (fixed, hits)
        report = self._reports.get(key)
        if report is None:
            report = self._reports[key] = CollisionReport(fixed, hits)
        return report

    def _batch_hits(
        self, hits: np.ndarray, idx: np.ndarray, table: np.ndarray, i: np.ndarray, j: np.ndarray
    ) -> None:
        """Obstacle hits of the poses ``idx`` (at local cells i, j), one movable at a time."""
        blocks = (i >> BLOCK_SHIFT) * self._block_cols + (j >> BLOCK_SHIFT)
        for n, m in enumerate(self.movables):
            shift = np.uint64(2 * (n % 32))
            kinds = (self._block_codes[blocks, n // 32] >> shift) & np.uint64(3)
            hits[idx[kinds == 1], n] = True
            w0, w1, w2, w3 = m.window()
            unsure = np.flatnonzero((kinds == 2) & (i >= w0) & (i < w1) & (j >= w2) & (j < w3))
            if unsure.size:
                counts = m.layer.count_many(
                    self.tables, table[unsure], i[unsure] - m.di, j[unsure] - m.dj
                )
                hits[idx[unsure], n] = counts > 0

    def _in_cells(self, pieces: Sequence[np.ndarray], pose: Pose) -> list[np.ndarray]:
        """Pieces placed at a pose, in map cells (cell [r, c] = [c, c+1] x [r, r+1])."""
        turn = rotation(float(pose[2]))
        offset = np.array([pose[0] - self.grid.origin[0], pose[1] - self.grid.origin[1]])
        return [(p @ turn.T + offset) * self._scale for p in pieces]

    def _movable(self, obstacle: Obstacle) -> _Movable:
        footprint = footprint_of(obstacle.geometry)
        polygon = placed_polygon(footprint, obstacle.pose)
        pieces = self._in_cells(convex_pieces(footprint), obstacle.pose)
        runs = polygon_runs(pieces)
        mask, r0, c0 = runs_mask(runs)  # all its cells, in the map or not
        layer = Layer.from_mask(mask, r0, c0, self.tables.extent, fill=False, stride=STRIDE_STEP)
        di, dj = layer.row0 - self.fixed.row0, layer.col0 - self.fixed.col0
        blocked, stride = layer.blocked, layer.prefix.shape[1]
        return _Movable(
            obstacle.name,
            polygon,
            pieces,
            layer,
            di,
            dj,
            blocked.tobytes(),
            blocked.shape[1],
            layer.prefix.ravel(),
            stride,
            self.tables.offset_cache(stride),
        )

    def _code_blocks(self) -> np.ndarray:
        """For each block of 4 x 4 pose cells (flat, row-major), 2 bits per movable: 1 when it
        is surely hit from the block, 2 when it may be, 0 when it is surely missed.

        A movable is surely missed from a block whose centre is at least
        rho + sqrt(2) + (block half-diagonal) from its polygon (a cell both overlap lies within
        rho of the pose and meets the polygon, so within rho + sqrt(2) of it), and surely hit
        when the centre is within inner - (block half-diagonal): the footprint's inner disc
        then overlaps the polygon. 32 movables share a 64-bit column.
        """
        rows = -(-self.classes.shape[0] // (1 << BLOCK_SHIFT))
        codes = np.zeros((rows * self._block_cols, max(1, -(-len(self.movables) // 32))), np.uint64)
        for n, m in enumerate(self.movables):
            blocks, kinds = self._blocks_of(m, rows)
            codes[blocks, n // 32] |= kinds.astype(np.uint64) << np.uint64(2 * (n % 32))
        return codes

    def _group_blocks(self) -> tuple[array, list[_Group]]:
        """For each block, the index of its group: the distinct combinations of codes."""
        codes = self._block_codes
        used = np.flatnonzero(codes.any(axis=1))
        if codes.shape[1] == 1:  # the usual case, and much faster than unique over rows
            unique, inverse = np.unique(codes[used, 0], return_inverse=True)
            unique = unique[:, None]
        else:
            unique, inverse = np.unique(codes[used], axis=0, return_inverse=True)
        index = np.zeros(len(codes), dtype=np.int64)
        index[used] = inverse.ravel() + 1
        groups = [_Group()] + [self._decode(row) for row in unique]
        return array("i", index.astype(np.int32).tobytes()), groups

    def _blocks_of(self, m: _Movable, rows: int) -> tuple[np.ndarray, np.ndarray]:
        """Flat blocks near a movable and their kind (1 sure, 2 unsure), in map layer blocks."""
        w0, w1, w2, w3 = m.window()
        size = 1 << BLOCK_SHIFT
        bi = np.arange(max(0, w0) // size, min(rows, -(-w1 // size)))
        bj = np.arange(max(0, w2) // size, min(self._block_cols, -(-w3 // size)))
        bi, bj = np.meshgrid(bi, bj, indexing="ij")
        # Block centres, in map cells like the movable's pieces.
        xs = (bj.ravel() + 0.5) * size + self.fixed.col0
        ys = (bi.ravel() + 0.5) * size + self.fixed.row0
        distance = pieces_distance(m.pieces, xs, ys)  # cells
        kinds = np.zeros(distance.shape, dtype=np.int64)
        kinds[distance < self.tables.rho + math.sqrt(2) + BLOCK_HALF_DIAGONAL + 1e-6] = 2
        kinds[distance + BLOCK_HALF_DIAGONAL < self.inner - 1e-6] = 1
        keep = kinds > 0
        return (bi.ravel() * self._block_cols + bj.ravel())[keep], kinds[keep]

    def _cell_codes(self) -> bytes:
        """Each local cell's class, plus NEAR_MOVABLE where a movable may be hit: one byte
        settles most checks. Only the blocks near movables are touched (checkers are made per
        query, so this is kept cheap)."""
        if not self.movables:
            return self._classes
        size = 1 << BLOCK_SHIFT
        codes = bytearray(self._classes)
        cells = np.frombuffer(codes, dtype=np.uint8).reshape(self.classes.shape)
        near = (np.asarray(self._blocks) > 0).reshape(-1, self._block_cols)
        rows, cols = np.nonzero(near.any(axis=1))[0], np.nonzero(near.any(axis=0))[0]
        r0, r1, c0, c1 = rows.min(), rows.max() + 1, cols.min(), cols.max() + 1
        patch = np.repeat(np.repeat(near[r0:r1, c0:c1], size, axis=0), size, axis=1)
        window = cells[r0 * size : r1 * size, c0 * size : c1 * size]
        window |= patch[: window.shape[0], : window.shape[1]].astype(np.uint8) * NEAR_MOVABLE
        return bytes(codes)

    def _decode(self, row: np.ndarray) -> _Group:
        sure, unsure = [], []
        for n, m in enumerate(self.movables):
            kind = (int(row[n // 32]) >> (2 * (n % 32))) & 3
            if kind == 1:
                sure.append(m.name)
            elif kind == 2:
                unsure.append(m)
        return _Group.of(sure, unsure)


def pieces_distance(pieces: Sequence[np.ndarray], xs: np.ndarray, ys: np.ndarray) -> np.ndarray:
    """Euclidean distance from points to the union of convex polygons (0 inside), vectorised:
    the cheap way to place many points against an obstacle without shapely objects."""
    best = np.full(xs.shape, np.inf)
    for piece in pieces:
        a = piece
        b = np.roll(piece, -1, axis=0)
        ex, ey = b[:, 0] - a[:, 0], b[:, 1] - a[:, 1]
        px, py = xs[:, None] - a[:, 0], ys[:, None] - a[:, 1]
        length = np.maximum(ex * ex + ey * ey, 1e-300)
        t = np.clip((px * ex + py * ey) / length, 0.0, 1.0)
        edge = np.hypot(px - t * ex, py - t * ey).min(axis=1)
        cross = ex * py - ey * px  # one sign on every edge: inside (either orientation)
        inside = (cross >= 0).all(axis=1) | (cross <= 0).all(axis=1)
        best = np.minimum(best, np.where(inside, 0.0, edge))
    return best


def _probe(
    mask: bytes,
    width: int,
    vertices: list[tuple[float, float]],
    u: float,
    v: float,
    turn: tuple[float, float],
) -> bool:
    """Whether a footprint vertex, placed at (u, v) in the mask's cells and turned by
    (cos, sin), lies strictly inside a cell set in ``mask`` (row-major, ``width`` columns).

    Such a vertex proves a collision: the footprint's interior comes arbitrarily close to
    it, so it overlaps the open cell. Most colliding poses have one (a corner in a wall),
    and this costs far less than a gather. A vertex on a cell's edge proves nothing.
    """
    c, s = turn
    for x, y in vertices:
        px, py = u + x * c - y * s, v + x * s + y * c
        b, a = int(px), int(py)
        if mask[a * width + b] and px != b and py != a:
            return True
    return False


def inner_radius(footprint: Footprint) -> float:
    """Radius of the largest disc about the origin inside the footprint (0 if outside it)."""
    polygon = footprint_polygon(footprint)
    origin = shapely.Point(0.0, 0.0)
    if not polygon.contains(origin):
        return 0.0
    return float(polygon.boundary.distance(origin))


# -- shapely: placement, overlap, and the reference checker ----------------------------


def placed_polygon(footprint: Footprint, pose: Pose) -> shapely.Geometry:
    """A footprint at pose (x, y, yaw), in world coordinates."""
    points = np.asarray(footprint, dtype=float) @ rotation(float(pose[2])).T
    return shapely.make_valid(shapely.Polygon(points + (float(pose[0]), float(pose[1]))))


def overlaps(a: Any, b: Any) -> np.ndarray | bool:
    """Interiors overlap: shapely's ``intersects`` minus ``touches`` (works element-wise)."""
    return shapely.intersects(a, b) & ~shapely.touches(a, b)


def traced_obstacles(grid: OccupancyGrid) -> np.ndarray:
    """The map's blocked cells as polygons (the union of their boxes, split into parts),
    standing for the contours the paper's code traced from the image."""
    boxes = [shapely.box(*b) for b in grid.occupied_world_boxes()]
    if not boxes:
        return np.array([], dtype=object)
    return shapely.get_parts(shapely.union_all(boxes))


class ShapelyChecker:
    """The exact, slow reference: the footprint as a shapely polygon against the traced
    obstacle polygons and the obstacles' polygons, one ``intersects`` per polygon.

    Same semantics as ``GridChecker.check_exact``: interiors must overlap (touching is free),
    and the footprint must lie inside the map. ``prepared`` prepares the polygons (a faster
    baseline than the paper's code, shown in the benchmark for comparison).
    """

    dimension = 2

    def __init__(
        self,
        grid: OccupancyGrid,
        footprint: Footprint,
        obstacles: Sequence[Obstacle] = (),
        prepared: bool = False,
        walls: np.ndarray | None = None,
    ) -> None:
        self.grid = grid
        self.footprint = footprint
        self.resolution = float(grid.resolution)
        self.walls = traced_obstacles(grid) if walls is None else walls
        (x0, y0), (x1, y1) = grid.bounds
        self.map_box = shapely.box(x0, y0, x1, y1)
        self.names = tuple(o.name for o in obstacles)
        self.obstacles = np.array(
            [placed_polygon(footprint_of(o.geometry), o.pose) for o in obstacles], dtype=object
        )
        self.prepared = prepared
        if prepared:
            shapely.prepare(self.walls)
            shapely.prepare(self.obstacles)
            shapely.prepare(self.map_box)

    @property
    def bounds(self) -> tuple[tuple[float, ...], tuple[float, ...]]:
        return self.grid.bounds

    def check(self, pose: Pose) -> CollisionReport:
        robot = placed_polygon(self.footprint, pose)
        fixed = not self.map_box.covers(robot) or self._overlaps_any(self.walls, robot)
        names = frozenset(
            name for name, polygon in zip(self.names, self.obstacles) if _overlap(polygon, robot)
        )
        return CollisionReport(fixed, names)

    def is_free(self, pose: Pose) -> bool:
        return self.check(pose).free

    @staticmethod
    def _overlaps_any(polygons: np.ndarray, robot: Any) -> bool:
        # The obstacles come first so that prepared geometry is used; touches only on hits.
        hits = shapely.intersects(polygons, robot)
        return any(not robot.touches(p) for p in polygons[hits])


def _overlap(polygon: Any, robot: Any) -> bool:
    return bool(shapely.intersects(polygon, robot)) and not robot.touches(polygon)
