"""The map manifest as plain data: workspace, geometry of types and objects, configurations,
and the regions configurations are drawn from."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Iterable, Union

from tampddl.diagnostics import Span
from tampddl.manifest.rosmap import MapMetadata, OccupancyGrid
from tampddl.manifest.yaml_nodes import NodePath, nearest_span

MOTION_MODELS = ("reeds-shepp", "dubins", "se2", "se3")
CAR_MODELS = ("reeds-shepp", "dubins")  # the models that need a turning radius

Footprint = tuple[tuple[float, float], ...]
Bounds3 = tuple[tuple[float, float, float], tuple[float, float, float]]


@dataclass(frozen=True)
class MotionSpec:
    """How a movable moves: one of MOTION_MODELS; turning_radius for the car-like ones; the
    speed limits (m/s, rad/s) that give a durative action's motion its time."""

    model: str
    turning_radius: float | None = None
    max_speed: float | None = None
    max_turn_rate: float | None = None

    @property
    def dimension(self) -> int:
        """2 for SE(2) models, 3 for se3."""
        return 3 if self.model == "se3" else 2


@dataclass(frozen=True)
class Geometry:
    """Shape and motion of a movable, as written for one type or one object.

    ``footprint`` is a polygon in the object's own frame; ``mesh`` a path resolved against
    the manifest's folder. Any field may be None when this level leaves it open.
    """

    footprint: Footprint | None = None
    mesh: Path | None = None
    motion: MotionSpec | None = None
    # the pose in a carrier's frame while a path carries it: (dx, dy, dyaw) or 7 in 3D
    grasp: tuple[float, ...] | None = None

    @property
    def has_shape(self) -> bool:
        return self.footprint is not None or self.mesh is not None

    def overridden_by(self, other: "Geometry") -> "Geometry":
        """``other`` wins where it says something; footprint and mesh count as one field
        (the shape), so an object's mesh replaces its type's footprint instead of adding to it."""
        footprint, mesh = (
            (other.footprint, other.mesh) if other.has_shape else (self.footprint, self.mesh)
        )
        return Geometry(footprint, mesh, other.motion or self.motion, other.grasp or self.grasp)


@dataclass(frozen=True)
class MapWorkspace:
    """A 2D workspace from a ROS map_server map, in a map YAML file or inline in the manifest.

    ``metadata`` and ``grid`` are None when they could not be loaded (the sink says why).
    """

    map_file: Path | None  # None when the ROS keys are inline in the manifest
    metadata: MapMetadata | None
    grid: OccupancyGrid | None

    dimension = 2


@dataclass(frozen=True)
class MeshWorkspace:
    """A 3D workspace: a mesh of the fixed obstacles inside a box.

    ``loaded`` is the trimesh object when the ``trimesh`` module is installed and the file
    loads, else None (only the path was checked).
    """

    mesh: Path
    bounds: Bounds3
    loaded: Any = None

    dimension = 3


Workspace = Union[MapWorkspace, MeshWorkspace]

Range = tuple[float, float]  # [low, high]; a fixed value is (v, v)
Quaternion = tuple[float, float, float, float]


@dataclass(frozen=True)
class Region:
    """A named area configurations are drawn from (``regions:`` in the manifest).

    ``area`` is the polygon (a box is its four corners) in the map's frame; ``yaw`` the
    heading range (about z in 3D); ``z`` the height range, for 3D only; ``orientation`` a
    fixed quaternion replacing ``yaw`` in 3D. ``type`` is the configuration type of its
    draws, ``movable`` the object or type they must be collision-free for, ``predicate``
    an optional unary predicate made true of each draw in the initial state.
    """

    name: str
    type: str
    movable: str
    area: tuple[tuple[float, float], ...]
    count: int
    seed: int = 0
    yaw: Range = (0.0, 0.0)
    z: Range | None = None
    orientation: Quaternion | None = None
    predicate: str | None = None

    def draw_name(self, index: int) -> str:
        """The object the ``index``-th draw becomes (from 0)."""
        return f"{self.name}-{index}"


@dataclass
class Manifest:
    """A loaded map manifest.

    ``spans`` maps node paths (``("objects", "r1", "footprint", 2)``) to their source span in
    ``file``; ``key_spans`` maps the same paths to the span of the key that introduces them.
    ``workspace`` is None only when the manifest gives no usable one; ``ok`` is False when
    loading reported any error, so solving should stop while checking may go on.
    """

    file: Path
    version: int
    workspace: Workspace | None
    types: dict[str, Geometry]
    objects: dict[str, Geometry]
    configurations: dict[str, tuple[float, ...]]
    regions: dict[str, Region] = field(default_factory=dict)
    # drawn configuration → the region it was drawn from (its coordinates are in
    # `configurations` once the draws are made)
    drawn: dict[str, str] = field(default_factory=dict)
    spans: dict[NodePath, Span] = field(default_factory=dict, repr=False)
    key_spans: dict[NodePath, Span] = field(default_factory=dict, repr=False)
    ok: bool = True

    def geometry_for(
        self, object_name: str, type_names_from_most_specific: Iterable[str] = ()
    ) -> Geometry | None:
        """The object's geometry: its own entry over its types' entries, most specific type
        first (a subtype's entry beats its supertype's). None when no level has an entry."""
        levels = [self.types[t] for t in type_names_from_most_specific if t in self.types]
        levels.reverse()  # apply the most general first so more specific levels override it
        if object_name in self.objects:
            levels.append(self.objects[object_name])
        if not levels:
            return None
        merged = Geometry()
        for level in levels:
            merged = merged.overridden_by(level)
        return merged

    def span_of(self, *path: str | int) -> Span | None:
        """The span of the node at ``path``, else of its nearest ancestor that has one."""
        return nearest_span(self.spans, tuple(path))

    def key_span_of(self, *path: str | int) -> Span | None:
        """The span of the key introducing ``path`` (e.g. an object's name), else ``span_of``."""
        return self.key_spans.get(tuple(path)) or self.span_of(*path)
