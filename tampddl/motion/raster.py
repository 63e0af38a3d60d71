"""Footprints rasterized on a grid: convex pieces, conservative runs of cells per heading
bin and sub-cell phase (`FootprintTables`), shared by every checker of the same footprint.
See docs/motion.md ("How the fast check works", "Exactness argument").

Everything here is in cells except `footprint_of` and `footprint_polygon` (metres).
"""

from __future__ import annotations

import math
from functools import lru_cache
from typing import Sequence

import numpy as np
import shapely

from tampddl.manifest.meshes import load_mesh
from tampddl.manifest.model import Footprint, Geometry

EPS = 1e-9  # cells: widen every rasterized extent by this much against rounding
QUAD_SEGS = 8  # segments per quarter circle of the buffer that covers a heading bin
# (tolerance, phases), finest first: the largest extra margin of a heading bin in cells, and
# the sub-cell positions per axis (translation margin 1/phases cell). By default a checker
# takes the finest whose tables number at most TABLE_BUDGET (small footprints get the finest).
PRECISIONS = ((0.25, 4), (0.5, 2), (1.0, 1))
TABLE_BUDGET = 4096
MAX_BINS = 4096

Runs = tuple[np.ndarray, np.ndarray, np.ndarray]  # rows, first columns, end columns (int64)


# -- footprints --------------------------------------------------------------------------


def footprint_of(geometry: Geometry) -> Footprint:
    """The 2D shape of a geometry: its footprint, else the outline of its mesh seen from above
    (the convex hull of its vertices' (x, y): conservative for a mesh that is not convex)."""
    if geometry.footprint is not None:
        return geometry.footprint
    if geometry.mesh is not None:
        points = np.asarray(load_mesh(geometry.mesh).vertices)[:, :2]
        hull = shapely.MultiPoint(points).convex_hull
        if isinstance(hull, shapely.Polygon):
            return tuple((float(x), float(y)) for x, y in hull.exterior.coords[:-1])
    raise ValueError("a 2D collision check needs a footprint (or a mesh) for every object")


def footprint_polygon(footprint: Footprint) -> shapely.Geometry:
    """The footprint as a valid shapely polygon (self-intersections repaired)."""
    polygon = shapely.make_valid(shapely.Polygon(footprint))
    if polygon.is_empty or polygon.area <= 0:
        raise ValueError(f"footprint {footprint} has no area")
    return polygon


def convex_pieces(footprint: Footprint) -> list[np.ndarray]:
    """Convex polygons (vertex arrays) whose union is the footprint.

    A convex footprint (the usual robot or door) is one piece; any other is triangulated so
    that every rasterization below deals with convex sets only.
    """
    polygon = footprint_polygon(footprint)
    hull = polygon.convex_hull
    if hull.area - polygon.area <= 1e-12 * hull.area:
        return [np.asarray(hull.exterior.coords[:-1], dtype=float)]
    triangles = shapely.get_parts(shapely.constrained_delaunay_triangles(polygon))
    return [np.asarray(t.exterior.coords[:-1], dtype=float) for t in triangles if t.area > 0]


def rotation(yaw: float) -> np.ndarray:
    c, s = math.cos(yaw), math.sin(yaw)
    return np.array([[c, -s], [s, c]])


# -- rasterization of convex polygons into runs -----------------------------------------


def convex_runs(vertices: np.ndarray, h: float = 0.0, grow: float = EPS) -> Runs:
    """Cells [row, col] (unit cells, cell [r, c] = [c, c+1] x [r, r+1]) whose interior meets
    the interior of ``conv(vertices) + [0, h]^2``.

    For h > 0 it covers every translate of the polygon by t in [0, h]^2: cell (a, b) meets
    some translate iff the polygon's interior meets the open box (a - h, a + 1) x (b - h, b + 1),
    so each row band is widened by h downwards and each run by h to the right. Extents are
    widened by ``grow``: EPS so that rounding can only add cells (conservative), or -EPS for
    an exact rasterization that counts an overlap thinner than EPS as touching.
    """
    x, y = vertices[:, 0], vertices[:, 1]
    ymin, ymax = float(y.min()), float(y.max())
    rows = np.arange(math.floor(ymin - EPS), math.ceil(ymax + h + EPS))
    low, high = rows - h - grow, rows + 1 + grow
    # A convex polygon with area meets an open band in an open convex set iff its y range does.
    keep = (ymin < high) & (ymax > low)
    rows, low, high = rows[keep], low[keep], high[keep]
    x0, x1 = _slab_extent(x, y, low, high)
    first = np.floor(x0 - grow).astype(np.int64)
    end = np.ceil(x1 + h + grow).astype(np.int64)  # exclusive: last column is ceil(x1 + h) - 1
    keep = end > first
    rows, first, end = rows[keep], first[keep], end[keep]
    return rows.astype(np.int64), first, end


def _slab_extent(
    x: np.ndarray, y: np.ndarray, low: np.ndarray, high: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """x range of a convex polygon cut by each slab low <= y <= high: its vertices inside the
    slab and its edges' crossings of the slab's two lines."""
    inside = (y >= low[:, None]) & (y <= high[:, None])
    x0 = np.where(inside, x, np.inf).min(axis=1)
    x1 = np.where(inside, x, -np.inf).max(axis=1)
    xa, ya, xb, yb = x, y, np.roll(x, -1), np.roll(y, -1)
    dy = yb - ya
    with np.errstate(divide="ignore", invalid="ignore"):
        for line in (low, high):
            t = (line[:, None] - ya) / dy  # horizontal edges give inf/nan and are skipped
            crossing = (t >= 0) & (t <= 1)
            xc = xa + t * (xb - xa)
            x0 = np.minimum(x0, np.where(crossing, xc, np.inf).min(axis=1))
            x1 = np.maximum(x1, np.where(crossing, xc, -np.inf).max(axis=1))
    return x0, x1


def merge_runs(parts: Sequence[Runs]) -> Runs:
    """The union of runs from several pieces, as disjoint runs sorted by row then column."""
    if len(parts) == 1:
        return parts[0]
    rows = np.concatenate([p[0] for p in parts])
    first = np.concatenate([p[1] for p in parts])
    end = np.concatenate([p[2] for p in parts])
    order = np.lexsort((first, rows))
    merged: list[list[int]] = []
    for r, a, b in zip(rows[order].tolist(), first[order].tolist(), end[order].tolist()):
        if merged and merged[-1][0] == r and a <= merged[-1][2]:
            merged[-1][2] = max(merged[-1][2], b)
        else:
            merged.append([r, a, b])
    out = np.array(merged, dtype=np.int64).reshape(-1, 3)
    return out[:, 0].copy(), out[:, 1].copy(), out[:, 2].copy()


def polygon_runs(pieces: Sequence[np.ndarray], h: float = 0.0, grow: float = EPS) -> Runs:
    return merge_runs([convex_runs(p, h, grow) for p in pieces])


def runs_mask(runs: Runs) -> tuple[np.ndarray, int, int]:
    """The runs as a boolean mask, with the (row, col) of its lower-left cell."""
    rows, first, end = runs
    r0, c0 = int(rows.min()), int(first.min())
    mask = np.zeros((int(rows.max()) - r0 + 1, int(end.max()) - c0), dtype=bool)
    for r, a, b in zip(rows.tolist(), first.tolist(), end.tolist()):
        mask[r - r0, a - c0 : b - c0] = True
    return mask, r0, c0


# -- the footprint, pre-rasterized ------------------------------------------------------


@lru_cache(maxsize=1024)
def _signs(n: int) -> np.ndarray:
    return np.tile(np.array([1, -1], dtype=np.int32), n)


class FootprintTables:
    """A footprint's runs for ``bins`` heading bins x ``phases``^2 sub-cell positions.

    Table (k, px, py) serves every pose whose heading lies within half a bin of
    theta_k = 2 pi k / bins and whose position, in cells, is a cell corner plus
    t in [px/phases, (px+1)/phases) x [py/phases, (py+1)/phases). Its runs hold every cell that
    the footprint overlaps at any such pose:

    - heading: a point at distance rho from the pose moves at most 2 rho sin(d/2) when the
      heading changes by d, so for |theta - theta_k| <= pi / bins the footprint lies inside
      its copy at theta_k grown by ``margin`` = 2 rho_max sin(pi / (2 bins)) (shapely's
      buffer, enlarged so its chords stay outside the true circle);
    - position: the grown copy is placed at the phase's corner and swept over the phase's
      square of side 1/phases (``convex_runs`` with h = 1/phases).

    So no collision is missed; the extra margin is at most ``margin + 1/phases`` cells.
    Tables are built on first use (each costs ~50 us); ``padded()`` builds them all.
    """

    def __init__(self, pieces: Sequence[np.ndarray], bins: int, phases: int) -> None:
        self.pieces = [np.asarray(p, dtype=float) for p in pieces]  # in cells
        self.bins = bins
        self.phases = phases
        self.rho = max(float(np.hypot(p[:, 0], p[:, 1]).max()) for p in self.pieces)
        self.margin = 2 * self.rho * math.sin(math.pi / (2 * bins))
        # Every run stays within `extent` cells of the pose's cell (asserted when built).
        self.extent = math.ceil(self.rho + self.margin + 2) + 1
        self._runs: list[Runs | None] = [None] * (bins * phases * phases)
        self._padded: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None
        self._offsets: dict[int, list[tuple[np.ndarray, np.ndarray] | None]] = {}

    @property
    def count(self) -> int:
        return len(self._runs)

    def index(self, yaw: float, fx: float, fy: float) -> int:
        """The table of a heading and a position within the cell (fx, fy in [0, 1))."""
        k = math.floor(yaw * self.bins / (2 * math.pi) + 0.5) % self.bins
        px = min(int(fx * self.phases), self.phases - 1)
        py = min(int(fy * self.phases), self.phases - 1)
        return (k * self.phases + py) * self.phases + px

    def runs(self, table: int) -> Runs:
        runs = self._runs[table]
        if runs is None:
            runs = self._runs[table] = self._build(table)
        return runs

    def offsets(self, table: int, stride: int) -> tuple[np.ndarray, np.ndarray]:
        """A table's runs as flat offsets into a layer of row length ``stride``, from the
        cell ``extent`` rows below and columns left of the pose's cell (so all are >= 0),
        interleaved [end0, first0, end1, first1, ...] with their signs (+1, -1, ...), so
        that the signed sum of a gather counts the blocked cells with small partial sums.
        Cached per stride: layers of equal width share them."""
        cache = self.offset_cache(stride)
        found = cache[table]
        if found is None:
            rows, first, end = self.runs(table)
            start = (rows + self.extent) * stride + self.extent
            offsets = np.empty(2 * len(rows), dtype=np.intp)
            offsets[0::2], offsets[1::2] = start + end, start + first
            found = cache[table] = offsets, _signs(len(rows))
        return found

    def offset_cache(self, stride: int) -> list[tuple[np.ndarray, np.ndarray] | None]:
        """The (shared, mutable) list behind ``offsets`` for one stride."""
        cache = self._offsets.get(stride)
        if cache is None:
            cache = self._offsets[stride] = [None] * self.count
        return cache

    def _build(self, table: int) -> Runs:
        k, rest = divmod(table, self.phases * self.phases)
        py, px = divmod(rest, self.phases)
        turn = rotation(2 * math.pi * k / self.bins)
        shift = np.array([px, py], dtype=float) / self.phases
        grow = self.margin / math.cos(math.pi / (4 * QUAD_SEGS)) + EPS
        parts = []
        for piece in self.pieces:
            turned = piece @ turn.T
            if self.margin > 0:
                grown = shapely.Polygon(turned).buffer(grow, quad_segs=QUAD_SEGS)
                turned = np.asarray(grown.exterior.coords[:-1])
            parts.append(convex_runs(turned + shift, 1.0 / self.phases))
        runs = merge_runs(parts)
        reach = max(int(np.abs(part).max()) for part in runs)
        assert reach <= self.extent, "a run left the footprint's extent"
        return runs

    def padded(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """All tables as (count, width) arrays; padding runs are empty (first == end == 0)."""
        if self._padded is None:
            every = [self.runs(t) for t in range(self.count)]
            width = max(len(r[0]) for r in every)
            rows, first, end = (np.zeros((self.count, width), dtype=np.int64) for _ in range(3))
            for t, (r, a, b) in enumerate(every):
                rows[t, : len(r)], first[t, : len(r)], end[t, : len(r)] = r, a, b
            self._padded = rows, first, end
        return self._padded


def heading_bins(rho_cells: float, tolerance: float) -> int:
    """The fewest bins (a multiple of 4, so axis-aligned headings are bin centres) whose
    heading margin 2 rho sin(pi / (2 bins)) is at most ``tolerance`` cells, but at most
    MAX_BINS (the margin is then larger, and still covered: see ``FootprintTables``)."""
    if rho_cells <= tolerance:
        return 4
    half_bin = 2 * math.asin(min(1.0, tolerance / (2 * rho_cells)))
    bins = math.ceil(math.pi / half_bin)
    return min(MAX_BINS, max(4, 4 * math.ceil(bins / 4)))


def default_precision(rho_cells: float) -> tuple[float, int]:
    """The finest (tolerance, phases) of PRECISIONS within TABLE_BUDGET tables."""
    for tolerance, phases in PRECISIONS:
        if heading_bins(rho_cells, tolerance) * phases * phases <= TABLE_BUDGET:
            return tolerance, phases
    return PRECISIONS[-1]


def footprint_radius(footprint: Footprint) -> float:
    """Distance from the origin to the footprint's farthest vertex."""
    return max(math.hypot(x, y) for x, y in footprint)


@lru_cache(maxsize=32)
def footprint_tables(
    footprint: Footprint, resolution: float, tolerance: float, phases: int
) -> FootprintTables:
    """Tables for a footprint at a resolution, shared by every checker in the process (a new
    checker per obstacle set costs no rasterization of the moving footprint)."""
    pieces = [p / resolution for p in convex_pieces(footprint)]
    rho = max(float(np.hypot(p[:, 0], p[:, 1]).max()) for p in pieces)
    return FootprintTables(pieces, heading_bins(rho, tolerance), phases)


