"""The physical sense of a manifest's numbers, checked before anything is built from them.

The schema sees types and signs; the motion layer trusts what it is given: a NaN in a
footprint stops GEOS, a coordinate of 1e308 overflows a cell index, a turning radius of a
nanometre makes a car's path of billions of states. So every number the model holds is
checked here, once the workspace is known (its extent and its cell), and reported where it
is written:

- M002: a number that is not finite (footprint, grasp, speed limits);
- M017: a number outside its range: a configuration, region or footprint point farther
  from the map than the map's own size, a grasp as far, a turning radius below half a cell
  or above the map's size;
- M018: a degenerate shape: a footprint that is not a simple polygon or whose area is below
  a hundredth of a cell, a mesh whose volume is below a cubic millimetre.

The map's own values (resolution, origin, bounds, image size) are the map reader's
(`rosmap.py`, M009 and M004). docs/manifest.md states the ranges.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass
from typing import Any

import shapely

from tampddl.diagnostics import DiagnosticSink
from tampddl.manifest.meshes import read_mesh
from tampddl.manifest.model import Geometry, Manifest, MapWorkspace, MeshWorkspace
from tampddl.manifest.yaml_nodes import NodePath, format_path

MIN_RADIUS_CELLS = 0.5  # a turning radius of at least half a map cell
MIN_AREA_CELLS = 0.01  # a footprint of at least a hundredth of a cell
MESH_WORLD_CELL = 0.001  # m: the length a mesh world resolves, standing in for a cell
MIN_VOLUME = 1e-9  # m³: a cubic millimetre


@dataclass(frozen=True)
class Extent:
    """What the workspace allows: its box (min and max per axis), the margin around it
    that coordinates may reach (the workspace's larger side), and its cell in metres."""

    low: tuple[float, ...]
    high: tuple[float, ...]
    cell: float

    @property
    def size(self) -> float:
        return max(h - lo for lo, h in zip(self.low, self.high))

    def admits(self, point: Iterable[float]) -> bool:
        margin = self.size
        return all(lo - margin <= v <= h + margin
                   for v, lo, h in zip(point, self.low, self.high))

    def describe(self, axes: int) -> str:
        margin = self.size
        names = "xyz"[:axes]
        return ", ".join(f"{n} in [{self.low[i] - margin:g}, {self.high[i] + margin:g}]"
                         for i, n in enumerate(names))


def workspace_extent(manifest: Manifest) -> Extent | None:
    """The extent of a loaded workspace; None when it did not load (reported already)."""
    workspace = manifest.workspace
    if isinstance(workspace, MapWorkspace) and workspace.grid is not None:
        (x0, y0), (x1, y1) = workspace.grid.bounds
        return Extent((x0, y0), (x1, y1), workspace.grid.resolution)
    if isinstance(workspace, MeshWorkspace):
        low, high = workspace.bounds
        if all(map(math.isfinite, low + high)) and all(a < b for a, b in zip(low, high)):
            return Extent(low, high, MESH_WORLD_CELL)
    return None


class PhysicalChecker:
    """Reports each number of the manifest that is out of its range, at its YAML node."""

    def __init__(self, manifest: Manifest, sink: DiagnosticSink) -> None:
        self.manifest = manifest
        self.sink = sink
        self.extent = workspace_extent(manifest)

    def run(self) -> None:
        for section in ("types", "objects"):
            for name, geometry in getattr(self.manifest, section).items():
                self.geometry(geometry, (section, name))
        if self.extent is None:
            return  # nothing to measure against; the workspace's own error is reported
        for name, pose in self.manifest.configurations.items():
            self.pose(pose, ("configurations", name))
        for name, region in self.manifest.regions.items():
            self.region_area(region.area, ("regions", name))

    def report(self, path: NodePath, code: str, message: str) -> None:
        self.sink.add(str(self.manifest.file), self.manifest.span_of(*path), code, message)

    # -- movables -----------------------------------------------------------------------

    def geometry(self, geometry: Geometry, path: NodePath) -> None:
        if geometry.footprint is not None:
            self.footprint(geometry.footprint, path + ("footprint",))
        if geometry.mesh is not None:
            self.mesh_volume(geometry, path + ("mesh",))
        if geometry.grasp is not None:
            self.grasp(geometry.grasp, path + ("grasp",))
        if geometry.motion is not None:
            self.motion(geometry, path + ("motion",))

    def footprint(self, points: tuple[tuple[float, float], ...], path: NodePath) -> None:
        bad = next((i for i, p in enumerate(points) if not all(map(math.isfinite, p))), None)
        if bad is not None:
            self.finite(points[bad], path + (bad,))
            return
        if self.extent is not None:
            far = next((i for i, p in enumerate(points)
                        if max(map(abs, p)) > self.extent.size), None)
            if far is not None:
                self.report(path + (far,), "M017", f"{format_path(path)}[{far}] is "
                            f"{max(map(abs, points[far])):g} m from the movable's centre, "
                            f"more than the workspace's size ({self.extent.size:g} m): a "
                            "footprint is in the movable's own frame, in metres")
                return
        self.footprint_shape(points, path)

    def footprint_shape(self, points: tuple[tuple[float, float], ...], path: NodePath) -> None:
        cell = self.extent.cell if self.extent is not None else MESH_WORLD_CELL
        floor = MIN_AREA_CELLS * cell * cell
        polygon = shapely.Polygon(points)
        if polygon.area < floor:
            self.report(path, "M018", f"{format_path(path)} has an area of "
                        f"{polygon.area:.3g} m², below the {floor:.3g} m² (a hundredth of a "
                        f"{cell:g} m cell) a shape needs to be seen on the map")
        elif not polygon.is_valid:
            self.report(path, "M018", f"{format_path(path)} is not a simple polygon (its "
                        "edges cross or touch): list the corners in order around the shape")

    def mesh_volume(self, geometry: Geometry, path: NodePath) -> None:
        volume = _mesh_volume(geometry.mesh)
        if volume is not None and volume < MIN_VOLUME:
            self.report(path, "M018", f"mesh '{geometry.mesh}' encloses a volume of "
                        f"{volume:.3g} m³, below {MIN_VOLUME:g} m³ (a cubic millimetre): "
                        "a movable needs a solid shape, in metres")

    def grasp(self, grasp: tuple[float, ...], path: NodePath) -> None:
        if not self.finite(grasp, path) or self.extent is None:
            return
        if max(abs(grasp[0]), abs(grasp[1])) > self.extent.size:
            self.report(path, "M017", f"{format_path(path)} puts the carried movable "
                        f"farther from its carrier than the workspace's size "
                        f"({self.extent.size:g} m)")

    def motion(self, geometry: Geometry, path: NodePath) -> None:
        motion = geometry.motion
        for key in ("max_speed", "max_turn_rate"):
            value = getattr(motion, key)
            if value is not None:
                self.finite((value,), path + (key,))
        radius = motion.turning_radius
        if radius is None or not self.finite((radius,), path + ("turning_radius",)) \
                or self.extent is None:
            return
        low, high = MIN_RADIUS_CELLS * self.extent.cell, self.extent.size
        if not low <= radius <= high:
            self.report(path + ("turning_radius",), "M017",
                        f"turning_radius {radius:g} m is outside [{low:g}, {high:g}] m: at "
                        f"least half a {self.extent.cell:g} m cell, at most the workspace's "
                        "size")

    # -- poses and regions --------------------------------------------------------------

    def pose(self, pose: tuple[float, ...], path: NodePath) -> None:
        axes = 2 if len(pose) == 3 else 3
        if not self.extent.admits(pose[:axes]):
            self.report(path, "M017", f"{format_path(path)} lies far outside the workspace: "
                        f"coordinates must be within {self.extent.describe(axes)} (the "
                        "workspace and its own size around it), in metres")

    def region_area(self, area: tuple[tuple[float, float], ...], path: NodePath) -> None:
        if not all(self.extent.admits(p) for p in area):
            self.report(path, "M017", f"{format_path(path)} lies far outside the workspace: "
                        f"its corners must be within {self.extent.describe(2)}")

    def finite(self, values: Iterable[float], path: NodePath) -> bool:
        if all(math.isfinite(v) for v in values):
            return True
        self.report(path, "M002", f"expected finite numbers at {format_path(path)}: "
                    "`.nan` and `.inf` are not lengths, angles or speeds")
        return False


def _mesh_volume(path: Any) -> float | None:
    """The volume of a movable's mesh (read once, cached); for a mesh that is not closed,
    its convex hull's. None when trimesh is missing or the mesh did not load (M003, M010)."""
    try:
        mesh = read_mesh(path)
    except Exception:  # ImportError without trimesh; the loader reported any other
        return None
    if getattr(mesh, "is_empty", True):
        return None
    try:
        return float(abs(mesh.volume) if mesh.is_watertight else mesh.convex_hull.volume)
    except Exception:  # qhull refuses points that are all in one plane: no volume
        return 0.0


def check_physical(manifest: Manifest, sink: DiagnosticSink) -> None:
    """Report every number of `manifest` outside its physical range (M002, M017, M018)."""
    PhysicalChecker(manifest, sink).run()
