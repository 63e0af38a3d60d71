"""3D worlds decided on their 2D projection, where that is sound.

The benchmark's 3D worlds are 2D layouts extruded: every wall is a box standing on the
floor, every door a box, and the robot a cube that cannot pass over or under them. Then a
3D motion query's disconnection proof and its route are questions about the plane:

- The body contains the ball of radius ρ about its origin (ρ: the distance from the origin
  to the nearest face of a convex body mesh). The whole body stays inside the bounds, so
  the ball's centre z stays in [z0 + ρ, z1 - ρ].
- A convex vertical prism F × [a, b] (a convex, watertight mesh whose vertices all lie at
  height a or b over one polygon F) cuts that ball at height clamp(z, a, b), in a disc of
  radius sqrt(ρ² - d²) about the centre's (x, y), d being how far the centre's z range
  reaches beyond [a, b]. So along any collision-free motion the centre's (x, y) keeps a
  distance of at least r = min sqrt(ρ² - d²) from every prism used, whatever the
  orientation: exactly the 2D disc argument of `proofs.py`, with the prisms' polygons as
  the blocked set and r as the disc.
- Only prisms with sqrt(ρ² - d²) >= r are used (a wall the body can pass over is left out,
  as is a component of the mesh that is not such a prism, and so is an obstacle that is
  not): leaving out blocked space only widens the free space, so a proof stays sound. The
  projected grid blocks a cell only when the cell lies wholly inside a used polygon.

Proofs are about solid bodies: FCL tests surfaces, which agrees with solids along a
continuous motion from a free start (a body must cross a surface to get inside a solid).

Routes (`routes.py`) run on a grid of every prism, with the body's footprint seen from above
and every obstacle's (x, y) outline; they are only guides: every leg is planned and checked in
SE(3) with the real meshes, at the start's height and orientation.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Sequence

import numpy as np
import shapely

from tampddl.manifest.meshes import load_mesh, workspace_mesh
from tampddl.manifest.model import Bounds3, Geometry, MeshWorkspace
from tampddl.manifest.rosmap import OccupancyGrid
from tampddl.motion.collision3d import geometry_mesh
from tampddl.motion.proofs import DiscProver
from tampddl.motion.raster import footprint_of
from tampddl.motion.routes import RouteFinder
from tampddl.motion.types import Obstacle, Pose

LEVEL_TOLERANCE = 1e-6  # metres: vertices this close in z are at one level
MIN_DISC_FRACTION = 0.25  # prisms that leave the disc under this fraction of ρ are not used
MAX_CELL = 0.1  # metres: the projected grid's cell, at most ...
CELLS_PER_RADIUS = 4.0  # ... and at most this fraction of the disc's radius
BLOCKED = 100  # an occupied cell's value in an OccupancyGrid


@dataclass(frozen=True)
class Prism:
    """A solid F × [low, high], F a convex polygon (counter-clockwise, world x, y)."""

    polygon: np.ndarray
    low: float
    high: float


def prism_of(vertices: np.ndarray, convex: bool) -> Prism | None:
    """The prism a convex solid is, from its vertices; None unless every vertex lies at one
    of two heights over the same polygon (then the hull of the vertices is that prism)."""
    if not convex or len(vertices) < 6:
        return None
    z = vertices[:, 2]
    low, high = float(z.min()), float(z.max())
    at_low, at_high = np.abs(z - low) <= LEVEL_TOLERANCE, np.abs(z - high) <= LEVEL_TOLERANCE
    if high - low <= LEVEL_TOLERANCE or not (at_low | at_high).all():
        return None
    bottom = shapely.MultiPoint(vertices[at_low, :2]).convex_hull
    top = shapely.MultiPoint(vertices[at_high, :2]).convex_hull
    if not isinstance(bottom, shapely.Polygon) or bottom.area <= 0:
        return None
    if bottom.symmetric_difference(top).area > LEVEL_TOLERANCE * max(bottom.area, 1.0):
        return None
    ring = shapely.geometry.polygon.orient(bottom, 1.0).exterior.coords[:-1]
    return Prism(np.array(ring, dtype=float), low, high)


def mesh_prism(mesh: Any, pose: Pose | None = None) -> Prism | None:
    """The prism a watertight convex mesh is at `pose` (x, y, z, qx, qy, qz, qw), if any."""
    if not (mesh.is_watertight and mesh.is_convex):
        return None
    vertices = np.asarray(mesh.vertices, dtype=float) if pose is None \
        else placed_vertices(mesh, pose)
    return prism_of(vertices, True)


def inscribed_ball(mesh: Any) -> float:
    """Radius of the largest ball about the origin inside a convex watertight mesh (0 when
    the mesh is not one, or the origin is not inside)."""
    if not (mesh.is_watertight and mesh.is_convex):
        return 0.0
    normals = np.asarray(mesh.face_normals)
    offsets = np.einsum("ij,ij->i", normals, np.asarray(mesh.triangles_center))
    return max(0.0, float(offsets.min()))


def disc_radius(ball: float, centre_z: tuple[float, float], prism: Prism) -> float:
    """The radius of the ball's smallest cut at the prism's heights, over the centre's z
    range (0: the ball can pass over or under it)."""
    reach = max(0.0, centre_z[1] - prism.high, prism.low - centre_z[0])
    return math.sqrt(ball * ball - reach * reach) if reach < ball else 0.0


@dataclass
class Projection:
    """One body's view of one 3D world from above (see the module docstring)."""

    bounds: Bounds3
    ball: float  # ρ
    radius: float  # r, the disc the proofs use (0: no proofs)
    grid: OccupancyGrid
    footprint: tuple[tuple[float, float], ...]
    prover: DiscProver | None
    finder: RouteFinder
    _obstacles: dict[tuple, tuple[Obstacle | None, Obstacle]] = field(default_factory=dict)

    @property
    def centre_z(self) -> tuple[float, float]:
        return (self.bounds[0][2] + self.ball, self.bounds[1][2] - self.ball)

    def proof_obstacles(self, obstacles: Sequence[Obstacle]) -> tuple[Obstacle, ...]:
        """The obstacles that block the proofs' disc, as 2D obstacles (the others are left
        out, which only widens the free space)."""
        return tuple(p for p, _ in map(self._flat, obstacles) if p is not None)

    def route_obstacles(self, obstacles: Sequence[Obstacle]) -> tuple[Obstacle, ...]:
        """Every obstacle's outline from above, as 2D obstacles (routes are only guides)."""
        return tuple(r for _, r in map(self._flat, obstacles))

    def _flat(self, obstacle: Obstacle) -> tuple[Obstacle | None, Obstacle]:
        key = (obstacle.name, obstacle.geometry, obstacle.pose)
        if key not in self._obstacles:
            mesh = geometry_mesh(obstacle.geometry, self.bounds)
            prism = mesh_prism(mesh, obstacle.pose)
            proof = None
            if prism is not None and self.radius > 0 and \
                    disc_radius(self.ball, self.centre_z, prism) >= self.radius:
                proof = flat_obstacle(obstacle.name, prism.polygon)
            shape = prism.polygon if prism is not None else outline(mesh, obstacle.pose)
            self._obstacles[key] = (proof, flat_obstacle(obstacle.name, shape))
        return self._obstacles[key]

    def lift(self, corners: Sequence[tuple[float, float]], start: Pose, goal: Pose) -> list[Pose]:
        """A route's inner corners as 3D poses at the start's height and orientation (the
        body turning as it goes would only cost checks), then the goal."""
        rest = tuple(float(v) for v in start[2:])
        return [(float(x), float(y), *rest) for x, y in corners[1:-1]] + [tuple(goal)]


def placed_vertices(mesh: Any, pose: Pose) -> np.ndarray:
    """A mesh's vertices at a pose (x, y, z, qx, qy, qz, qw)."""
    from scipy.spatial.transform import Rotation

    vertices = np.asarray(mesh.vertices, dtype=float)
    return Rotation.from_quat(pose[3:7]).apply(vertices) + np.asarray(pose[:3])


def outline(mesh: Any, pose: Pose) -> np.ndarray:
    """The convex hull of a mesh at a pose seen from above (counter-clockwise)."""
    hull = shapely.MultiPoint(placed_vertices(mesh, pose)[:, :2]).convex_hull
    return np.asarray(shapely.geometry.polygon.orient(hull, 1.0).exterior.coords[:-1])


def flat_obstacle(name: str, polygon: np.ndarray) -> Obstacle:
    """A 2D obstacle at its polygon's centroid, the polygon in its own frame."""
    centre = polygon.mean(axis=0)
    footprint = tuple((float(x), float(y)) for x, y in polygon - centre)
    return Obstacle(name, Geometry(footprint=footprint), (float(centre[0]), float(centre[1]), 0.0))


def project(workspace: MeshWorkspace, moving: Geometry) -> Projection | None:
    """The projection of a world for one body; None when the body has no mesh or the world
    no prism at all to decide anything by."""
    if moving.mesh is None:
        return None
    body = load_mesh(moving.mesh)
    walls = workspace_mesh(workspace)
    ball = inscribed_ball(body)
    centre_z = (workspace.bounds[0][2] + ball, workspace.bounds[1][2] - ball)
    prisms = [p for p in (mesh_prism(part) for part in walls.split(only_watertight=False))
              if p is not None]
    cuts = [disc_radius(ball, centre_z, p) for p in prisms]
    used = [p for p, cut in zip(prisms, cuts) if ball > 0 and cut >= MIN_DISC_FRACTION * ball]
    radius = min((c for c in cuts if ball > 0 and c >= MIN_DISC_FRACTION * ball), default=0.0)
    radius *= 1 - 1e-9  # the cut at the band's edge is only approached from inside
    cell = min(MAX_CELL, radius / CELLS_PER_RADIUS) if radius > 0 else MAX_CELL
    grid = prism_grid(used, workspace.bounds, cell)
    # routes keep clear of every prism, also those the body could pass over
    routes = grid if len(used) == len(prisms) else prism_grid(prisms, workspace.bounds, cell)
    footprint = footprint_of(moving)
    prover = None
    if radius > 0:
        prover = DiscProver(grid, footprint, radius=radius)
        prover = prover if prover.usable else None
    return Projection(workspace.bounds, ball, radius if prover else 0.0, grid, footprint,
                      prover, RouteFinder(routes, footprint))


def prism_grid(prisms: Sequence[Prism], bounds: Bounds3, cell: float) -> OccupancyGrid:
    """An occupancy grid over the bounds' (x, y) that blocks the cells lying wholly inside
    some prism's polygon (an under-approximation of the blocked space)."""
    (x0, y0, _), (x1, y1, _) = bounds
    cols, rows = math.ceil((x1 - x0) / cell), math.ceil((y1 - y0) / cell)
    cells = np.zeros((rows, cols), dtype=np.int8)
    for prism in prisms:
        low = np.floor((prism.polygon.min(axis=0) - (x0, y0)) / cell).astype(int)
        high = np.ceil((prism.polygon.max(axis=0) - (x0, y0)) / cell).astype(int)
        c0, r0 = max(0, low[0]), max(0, low[1])
        c1, r1 = min(cols, high[0]), min(rows, high[1])
        if c1 <= c0 or r1 <= r0:
            continue
        xs = x0 + np.arange(c0, c1 + 1) * cell
        ys = y0 + np.arange(r0, r1 + 1) * cell
        inside = _inside_convex(prism.polygon, *np.meshgrid(xs, ys))
        whole = inside[:-1, :-1] & inside[1:, :-1] & inside[:-1, 1:] & inside[1:, 1:]
        cells[r0:r1, c0:c1][whole] = BLOCKED
    return OccupancyGrid(cell, (x0, y0, 0.0), cells)


def _inside_convex(polygon: np.ndarray, xs: np.ndarray, ys: np.ndarray) -> np.ndarray:
    """Points inside or on a counter-clockwise convex polygon (a convex cell is inside when
    its corners are)."""
    inside = np.ones(xs.shape, dtype=bool)
    for (ax, ay), (bx, by) in zip(polygon, np.roll(polygon, -1, axis=0)):
        inside &= (bx - ax) * (ys - ay) - (by - ay) * (xs - ax) >= -1e-12
    return inside
