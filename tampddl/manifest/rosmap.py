"""ROS map_server maps: the map YAML, the image, and an occupancy grid in world coordinates.

Semantics follow ROS 1 map_server (``image_loader.cpp``):

- ``image`` is relative to the folder of the YAML that names it;
- ``resolution`` is metres per pixel; ``origin`` = [x, y, yaw] is the pose of the
  *lower-left* pixel of the image (image rows run top-down, the map's y axis bottom-up);
- a pixel's shade ``v`` is the mean of its colour channels; with ``negate`` it becomes
  ``255 - v``; the occupancy probability is ``p = (255 - v) / 255``;
- ``trinary`` (default): ``p > occupied_thresh`` -> occupied (100), ``p < free_thresh`` ->
  free (0), otherwise unknown (-1); both comparisons strict;
- ``scale``: as trinary, but in between becomes ``int(99 * (p - free) / (occ - free))``, and a
  fully transparent pixel in between is unknown;
- ``raw``: the (negated) shade itself, truncated to an integer.

Two deliberate differences, both only for unusual images: the mean never includes the
alpha channel (ROS 1 averages alpha in trinary mode), and raw values above 100 become unknown
(-1) as in ROS 2 Nav2, instead of wrapping around in a signed byte.
"""

from __future__ import annotations

import io
import math
import os
import warnings
from contextlib import contextmanager
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path
from typing import Any, Iterable, Sequence

import numpy as np
import shapely
from PIL import Image

from tampddl.diagnostics import DiagnosticSink, Span
from tampddl.manifest.yaml_nodes import NodePath, YamlDocument, read_yaml_file
from tampddl.sources import MISSING, InputRefused, read_input_bytes, unreadable

MODES = ("trinary", "scale", "raw")
REQUIRED_KEYS = ("image", "resolution", "origin", "negate", "occupied_thresh", "free_thresh")
ROS_KEYS = REQUIRED_KEYS + ("mode",)

FREE, OCCUPIED, UNKNOWN = 0, 100, -1  # nav_msgs/OccupancyGrid cell values

# Larger maps are refused (M012) before their pixels are decoded: a small PNG can hold a huge
# uniform image, and the grid costs some 30 bytes per pixel while it is built. 25 million
# pixels is a 5000 x 5000 map, 250 m square at 5 cm a pixel. The variable raises or lowers it.
MAX_MAP_PIXELS = 25_000_000
MAX_MAP_PIXELS_VARIABLE = "TAMPDDL_MAX_MAP_PIXELS"
# The physical range of a map (M009): a pixel of at least a millimetre (finer maps make
# every footprint millions of cells wide) and at most a kilometre, and an origin within
# 10,000 km of the frame's zero (UTM northings reach 1e7 m; beyond that, sums overflow or
# lose every digit of a centimetre).
MIN_RESOLUTION, MAX_RESOLUTION = 0.001, 1000.0
MAX_COORDINATE = 1e7
# A map has cells to either side of every cell: the motion layer's coarse map and its
# components take minima over neighbourhoods, which a 1-pixel-wide image does not have.
MIN_MAP_SIDE = 2

Box = tuple[float, float, float, float]  # (xmin, ymin, xmax, ymax) in metres


@dataclass(frozen=True)
class MapMetadata:
    """The values of a ROS map YAML, checked; ``image`` is resolved against its folder."""

    image: Path
    resolution: float
    origin: tuple[float, float, float]
    negate: bool
    occupied_thresh: float
    free_thresh: float
    mode: str = "trinary"


@dataclass(frozen=True, eq=False)
class OccupancyGrid:
    """A 2D occupancy map queried in world coordinates (metres).

    ``cells`` holds nav_msgs/OccupancyGrid values (-1 unknown, 0 free, 1..100 occupied),
    indexed ``[row_from_bottom, col]``: ``cells[0, 0]`` is the lower-left pixel of the image,
    whose lower-left corner is at ``origin``; cell ``[r, c]`` covers
    ``x in [ox + c*res, ox + (c+1)*res)`` and ``y in [oy + r*res, oy + (r+1)*res)``.

    For planning, a cell is an obstacle unless it is known free: unknown cells (and the
    in-between values of ``scale``/``raw`` maps) are obstacles, so a plan never relies on
    space nobody has seen. Everything outside the map is an obstacle too. The origin's yaw
    is stored only; queries assume it is 0 (the loader rejects other values).
    """

    resolution: float
    origin: tuple[float, float, float]
    cells: np.ndarray = field(repr=False)
    image: Path | None = None

    @classmethod
    def from_text(
        cls,
        lines: Sequence[str],
        resolution: float = 1.0,
        origin: tuple[float, float, float] = (0.0, 0.0, 0.0),
    ) -> "OccupancyGrid":
        """A grid drawn as text, top line = top of the map: '#' occupied, '.' free, '?' unknown."""
        values = {"#": OCCUPIED, ".": FREE, "?": UNKNOWN}
        rows = [[values[ch] for ch in line] for line in lines]
        return cls(resolution, origin, np.flipud(np.array(rows, dtype=np.int8)).copy())

    # -- size -----------------------------------------------------------------------------

    @property
    def rows(self) -> int:
        return int(self.cells.shape[0])

    @property
    def cols(self) -> int:
        return int(self.cells.shape[1])

    @property
    def width_m(self) -> float:
        return self.cols * self.resolution

    @property
    def height_m(self) -> float:
        return self.rows * self.resolution

    @property
    def bounds(self) -> tuple[tuple[float, float], tuple[float, float]]:
        """((xmin, ymin), (xmax, ymax)) of the whole map, in metres."""
        x0, y0 = self.origin[0], self.origin[1]
        return (x0, y0), (x0 + self.width_m, y0 + self.height_m)

    # -- cell classes (boolean arrays, [row_from_bottom, col]) --------------------------------

    @cached_property
    def occupied(self) -> np.ndarray:
        """[row_from_bottom, col] -> True where a planner must not go: occupied *or unknown*
        (anything not known free)."""
        return self.cells != FREE

    @cached_property
    def free(self) -> np.ndarray:
        return self.cells == FREE

    @cached_property
    def unknown(self) -> np.ndarray:
        return self.cells == UNKNOWN

    # -- point and cell queries -------------------------------------------------------------

    def contains(self, x: float, y: float) -> bool:
        (x0, y0), (x1, y1) = self.bounds
        return x0 <= x < x1 and y0 <= y < y1

    def cell_of(self, x: float, y: float) -> tuple[int, int] | None:
        """(row_from_bottom, col) of the cell containing (x, y); None outside the map."""
        if not self.contains(x, y):
            return None
        col = math.floor((x - self.origin[0]) / self.resolution)
        row = math.floor((y - self.origin[1]) / self.resolution)
        # Guard against rounding at the upper edges, which contains() already accepted.
        return min(row, self.rows - 1), min(col, self.cols - 1)

    def cell_box(self, row: int, col: int) -> Box:
        """World box (xmin, ymin, xmax, ymax) covered by cell [row_from_bottom, col]."""
        x0 = self.origin[0] + col * self.resolution
        y0 = self.origin[1] + row * self.resolution
        return x0, y0, x0 + self.resolution, y0 + self.resolution

    def cell_centre(self, row: int, col: int) -> tuple[float, float]:
        x0, y0, x1, y1 = self.cell_box(row, col)
        return (x0 + x1) / 2, (y0 + y1) / 2

    def is_free_point(self, x: float, y: float) -> bool:
        """True iff (x, y) is inside the map in a known-free cell."""
        cell = self.cell_of(x, y)
        return cell is not None and not bool(self.occupied[cell])

    def is_free_box(self, xmin: float, ymin: float, xmax: float, ymax: float) -> bool:
        """True iff the axis-aligned box lies inside the map and meets only free cells.

        Cells the box merely touches along an edge do not count.
        """
        (x0, y0), (x1, y1) = self.bounds
        if xmin < x0 or ymin < y0 or xmax > x1 or ymax > y1:
            return False
        rows, cols = self._cell_range(xmin, ymin, xmax, ymax)
        return not bool(self.occupied[rows, cols].any())

    def is_free_polygon(self, points: Iterable[tuple[float, float]]) -> bool:
        """True iff the polygon (world coordinates) lies in the map and overlaps no obstacle cell.

        Touching an obstacle cell along an edge or at a corner is allowed.
        """
        polygon = shapely.make_valid(shapely.Polygon(list(points)))
        (x0, y0), (x1, y1) = self.bounds
        if not shapely.box(x0, y0, x1, y1).covers(polygon):
            return False
        return not self._blocked_cells_hit(polygon)

    def _blocked_cells_hit(self, polygon: Any) -> bool:
        xmin, ymin, xmax, ymax = polygon.bounds
        rows, cols = self._cell_range(xmin, ymin, xmax, ymax)
        r, c = np.nonzero(self.occupied[rows, cols])
        if r.size == 0:
            return False
        r, c = r + rows.start, c + cols.start
        ox, oy, res = self.origin[0], self.origin[1], self.resolution
        boxes = shapely.box(ox + c * res, oy + r * res, ox + (c + 1) * res, oy + (r + 1) * res)
        hits = shapely.intersects(polygon, boxes) & ~shapely.touches(polygon, boxes)
        return bool(hits.any())

    def _cell_range(
        self, xmin: float, ymin: float, xmax: float, ymax: float
    ) -> tuple[slice, slice]:
        """Index ranges of the cells whose interiors a box [xmin, xmax] x [ymin, ymax] meets."""
        ox, oy, res = self.origin[0], self.origin[1], self.resolution
        c0 = max(0, math.floor((xmin - ox) / res))
        r0 = max(0, math.floor((ymin - oy) / res))
        c1 = min(self.cols, max(c0 + 1, math.ceil((xmax - ox) / res)))
        r1 = min(self.rows, max(r0 + 1, math.ceil((ymax - oy) / res)))
        return slice(r0, r1), slice(c0, c1)

    # -- obstacles as boxes -----------------------------------------------------------------

    def occupied_world_boxes(self) -> list[Box]:
        """The obstacle cells (occupied or unknown) as few world boxes (xmin, ymin, xmax, ymax).

        Runs of obstacle cells in a row become one box, and equal runs in consecutive rows are
        merged; the boxes do not overlap and together cover exactly the obstacle cells.
        """
        return [self._run_box(*run) for run in self._merged_runs]

    @cached_property
    def _merged_runs(self) -> list[tuple[int, int, int, int]]:
        done: list[tuple[int, int, int, int]] = []
        open_runs: dict[tuple[int, int], int] = {}  # (c0, c1) -> first row
        for row in range(self.rows + 1):
            runs = set(_row_runs(self.occupied[row])) if row < self.rows else set()
            for run in [r for r in open_runs if r not in runs]:
                done.append((open_runs.pop(run), row, *run))
            for run in runs:
                open_runs.setdefault(run, row)
        return sorted(done)

    def _run_box(self, r0: int, r1: int, c0: int, c1: int) -> Box:
        ox, oy, res = self.origin[0], self.origin[1], self.resolution
        return ox + c0 * res, oy + r0 * res, ox + c1 * res, oy + r1 * res


def _row_runs(row: np.ndarray) -> list[tuple[int, int]]:
    """Half-open column ranges [c0, c1) of the True runs in a boolean row."""
    padded = np.concatenate(([False], row, [False])).astype(np.int8)
    edges = np.flatnonzero(np.diff(padded))
    return [(int(a), int(b)) for a, b in zip(edges[::2], edges[1::2])]


# -- pixels -> occupancy -------------------------------------------------------------------


def occupancy_cells(shade: np.ndarray, alpha: np.ndarray | None, meta: MapMetadata) -> np.ndarray:
    """map_server's per-pixel rule on image-ordered arrays; returns int8 values, rows top-down."""
    v = 255.0 - shade if meta.negate else shade
    if meta.mode == "raw":
        raw = v.astype(np.int16)  # ROS truncates the mean to an integer
        return np.where(raw <= OCCUPIED, raw, UNKNOWN).astype(np.int8)
    p = (255.0 - v) / 255.0
    cells = np.full(p.shape, UNKNOWN, dtype=np.int8)
    if meta.mode == "scale":
        with np.errstate(invalid="ignore", divide="ignore"):
            ratio = (p - meta.free_thresh) / (meta.occupied_thresh - meta.free_thresh)
        cells = np.clip(99 * np.nan_to_num(ratio), 0, 99).astype(np.int8)
        if alpha is not None:
            cells[alpha == 0] = UNKNOWN
    cells[p < meta.free_thresh] = FREE
    cells[p > meta.occupied_thresh] = OCCUPIED
    return cells


def max_map_pixels() -> int:
    """The limit: TAMPDDL_MAX_MAP_PIXELS when it is a positive integer, else the default."""
    value = os.environ.get(MAX_MAP_PIXELS_VARIABLE, "").strip()
    return int(value) if value.isdigit() and int(value) > 0 else MAX_MAP_PIXELS


@contextmanager
def quiet_pillow():
    """Our own size check replaces Pillow's decompression-bomb check, and no warning of
    Pillow's reaches the user raw: what matters becomes a diagnostic."""
    saved = Image.MAX_IMAGE_PIXELS
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        Image.MAX_IMAGE_PIXELS = None
        try:
            yield
        finally:
            Image.MAX_IMAGE_PIXELS = saved


def read_image(path: Path, max_pixels: int | None = None
               ) -> tuple[np.ndarray, np.ndarray | None]:
    """The mean of the colour channels (float, 0..255) and the alpha channel, rows top-down.

    Raises InputRefused for a path that is not a regular file of a readable size,
    ImageTooLarge before decoding an image of more than `max_pixels` pixels, ImageTooSmall
    for one narrower than MIN_MAP_SIDE, and whatever Pillow raises for a file it cannot
    decode.
    """
    data = io.BytesIO(read_input_bytes(path))
    with quiet_pillow(), Image.open(data) as image:
        width, height = image.size  # from the header: nothing is decoded yet
        if max_pixels is not None and width * height > max_pixels:
            raise ImageTooLarge(width, height, max_pixels)
        if min(width, height) < MIN_MAP_SIDE:
            raise ImageTooSmall(f"{width} x {height} pixels; a map needs at least "
                                f"{MIN_MAP_SIDE} x {MIN_MAP_SIDE}")
        image.load()
        return _shade_and_alpha(image)


class ImageTooLarge(Exception):
    def __init__(self, width: int, height: int, limit: int) -> None:
        super().__init__(f"{width} x {height} pixels, more than {limit}")
        self.width, self.height, self.limit = width, height, limit


class ImageTooSmall(ValueError):
    """An image with fewer pixels across than a map needs (MIN_MAP_SIDE)."""


def _shade_and_alpha(image: Image.Image) -> tuple[np.ndarray, np.ndarray | None]:
    mode = image.mode
    if mode.startswith("I") or mode == "F":
        # 16/32-bit greyscale (e.g. 16-bit PNG): scale 0..65535 down to 0..255.
        return np.clip(np.asarray(image, dtype=np.float64) / 257.0, 0, 255), None
    if mode not in ("L", "LA", "RGB", "RGBA"):
        # Palette images carry indices, not shades; convert to real colours first.
        has_alpha = "transparency" in image.info or mode.endswith("A")
        image = image.convert("RGBA" if has_alpha else ("L" if mode == "1" else "RGB"))
        mode = image.mode
    pixels = np.asarray(image, dtype=np.float64)
    if pixels.ndim == 2:
        return pixels, None
    if mode.endswith("A"):
        return pixels[..., :-1].mean(axis=2), pixels[..., -1]
    return pixels.mean(axis=2), None


def load_occupancy_grid(
    meta: MapMetadata, file: str, image_span: Span | None, sink: DiagnosticSink
) -> OccupancyGrid | None:
    """Read ``meta.image``: M003 if it is missing, X001/X003 if it is not a regular file
    or too large, M012 if it has too many pixels, M004 if it cannot be decoded or has fewer
    than MIN_MAP_SIDE pixels across."""
    try:
        shade, alpha = read_image(meta.image, max_map_pixels())
    except (*MISSING, InputRefused) as error:
        sink.add(file, image_span, *unreadable(error, "map image", meta.image))
        return None
    except ImageTooSmall as small:
        sink.add(file, image_span, "M004", f"map image '{meta.image}' is {small}: give an "
                 "image of the whole map, or a smaller resolution")
        return None
    except ImageTooLarge as big:
        sink.add(file, image_span, "M012", f"map image '{meta.image}' is {big.width} x "
                 f"{big.height} pixels, more than the limit of {big.limit:,}; set "
                 f"{MAX_MAP_PIXELS_VARIABLE} to allow larger maps")
        return None
    except Exception as error:  # Pillow raises many types (OSError, SyntaxError, ValueError...)
        sink.add(file, image_span, "M004", f"cannot read map image '{meta.image}': {error}")
        return None
    if shade.size == 0:
        sink.add(file, image_span, "M004", f"map image '{meta.image}' has no pixels")
        return None
    cells = np.flipud(occupancy_cells(shade, alpha, meta)).copy()  # row 0 = bottom of the map
    return OccupancyGrid(meta.resolution, meta.origin, cells, meta.image)


# -- map YAML ------------------------------------------------------------------------------


def load_map_yaml(
    path: Path, sink: DiagnosticSink, referenced_from: tuple[str, Span | None] | None = None
) -> tuple[MapMetadata | None, OccupancyGrid | None]:
    """A ROS map_server YAML file and its image. Every problem is an M-diagnostic."""
    document = read_yaml_file(path, sink, referenced_from, what="map YAML")
    if document is None:
        return None, None
    meta = parse_map_metadata(document, (), path.parent, sink, report_shape=True)
    if meta is None:
        return None, None
    return meta, load_occupancy_grid(meta, document.file, document.span_of(("image",)), sink)


def parse_map_metadata(
    document: YamlDocument,
    prefix: NodePath,
    base_dir: Path,
    sink: DiagnosticSink,
    report_shape: bool,
) -> MapMetadata | None:
    """Check the ROS keys found at ``prefix`` in ``document``; None if unusable.

    Values that are wrong for ROS are M009. Missing keys and wrong types are M009 too when
    ``report_shape`` (a map YAML file); inline in a manifest the schema already reported them
    as M002, so they are not reported twice.
    """
    return _MetadataReader(document, prefix, sink, report_shape).read(base_dir)


class _MetadataReader:
    def __init__(
        self, document: YamlDocument, prefix: NodePath, sink: DiagnosticSink, report_shape: bool
    ) -> None:
        self.document = document
        self.prefix = prefix
        self.sink = sink
        self.report_shape = report_shape
        value = document.value
        for key in prefix:
            value = value.get(key) if isinstance(value, dict) else None
        self.values: Any = value
        self.ok = True

    def read(self, base_dir: Path) -> MapMetadata | None:
        if not isinstance(self.values, dict):
            self._shape((), "a map YAML must be a mapping of ROS map_server keys")
            return None
        for key in REQUIRED_KEYS:
            if key not in self.values:
                self._shape((), f"the map lacks '{key}', which ROS map_server requires")
        if not self.ok:
            return None
        image = self._image(base_dir)
        resolution = self._resolution()
        origin = self._origin()
        negate = self._negate()
        occupied, free = self._thresholds()
        mode = self._mode()
        if not self.ok:
            return None
        return MapMetadata(image, resolution, origin, negate, occupied, free, mode)

    def _image(self, base_dir: Path) -> Path:
        image = self.values["image"]
        if not isinstance(image, str) or not image:
            self._shape(("image",), "image must be a file name")
            return Path()
        return base_dir / image

    def _resolution(self) -> float:
        resolution = self.values["resolution"]
        if not _is_number(resolution):
            self._shape(("resolution",), "resolution must be a number of metres per pixel")
        elif not (math.isfinite(resolution) and resolution > 0):
            self._bad(("resolution",), f"resolution must be positive, got {resolution}")
        elif not MIN_RESOLUTION <= resolution <= MAX_RESOLUTION:
            self._bad(("resolution",), f"resolution must be between {MIN_RESOLUTION} and "
                      f"{MAX_RESOLUTION:g} m per pixel, got {resolution}; scale the image "
                      "instead")
        return float(resolution) if _is_number(resolution) else 0.0

    def _origin(self) -> tuple[float, float, float]:
        origin = self.values["origin"]
        if not (isinstance(origin, list) and len(origin) == 3 and all(map(_is_number, origin))):
            self._shape(("origin",), "origin must be [x, y, yaw]")
            return (0.0, 0.0, 0.0)
        if not all(math.isfinite(v) for v in origin):
            self._bad(("origin",), "origin must be finite numbers")
        elif not all(abs(v) <= MAX_COORDINATE for v in origin[:2]):
            self._bad(("origin",), f"origin must lie within {MAX_COORDINATE:g} m of the "
                      f"frame's zero in x and y, got [{origin[0]}, {origin[1]}]")
        elif origin[2] != 0:
            self._bad(("origin", 2), f"rotated maps are not supported yet (origin yaw {origin[2]})")
        return float(origin[0]), float(origin[1]), float(origin[2])

    def _negate(self) -> bool:
        negate = self.values["negate"]
        if isinstance(negate, bool) or (isinstance(negate, int) and negate in (0, 1)):
            return bool(negate)
        if isinstance(negate, int):
            self._bad(("negate",), f"negate must be 0 or 1, got {negate}")
        else:
            self._shape(("negate",), "negate must be 0 or 1")
        return False

    def _thresholds(self) -> tuple[float, float]:
        occupied = self._fraction("occupied_thresh")
        free = self._fraction("free_thresh")
        if occupied is not None and free is not None and not free < occupied:
            self._bad(
                ("free_thresh",),
                f"free_thresh ({free}) must be less than occupied_thresh ({occupied})",
            )
        return occupied or 0.0, free or 0.0

    def _fraction(self, key: str) -> float | None:
        value = self.values[key]
        if not _is_number(value):
            self._shape((key,), f"{key} must be a number between 0 and 1")
            return None
        if not 0 <= value <= 1:
            self._bad((key,), f"{key} must be between 0 and 1, got {value}")
            return None
        return float(value)

    def _mode(self) -> str:
        mode = self.values.get("mode", "trinary")
        if mode not in MODES:
            self._bad(("mode",), f"unknown mode {mode!r} (expected one of: {', '.join(MODES)})")
            return "trinary"
        return str(mode)

    def _shape(self, path: NodePath, message: str) -> None:
        self.ok = False
        if self.report_shape:
            self._bad(path, message)

    def _bad(self, path: NodePath, message: str) -> None:
        self.ok = False
        span = self.document.span_of(self.prefix + path)
        self.sink.add(self.document.file, span, "M009", message)


def _is_number(value: object) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool)
