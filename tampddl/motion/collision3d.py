"""3D collision checking of a mesh with python-fcl, against a workspace mesh and movables.

The moving mesh, the workspace mesh and every movable obstacle's mesh become FCL BVH models
(triangle surfaces, loaded with trimesh). The workspace's ``bounds`` box is enforced by six
solid slabs around it, thick enough that a mesh crossing the boundary always meets one, and a
pose farther out than the mesh's radius is rejected before FCL. A pose is
(x, y, z, qx, qy, qz, qw) in metres; the quaternion is normalised (a zero one is an error).

Semantics, and how they differ from 2D:

- FCL reports meshes that *touch* as colliding; only the bounds are lenient: the slabs start
  ``BOUNDS_GAP`` x the box's size outside it, so a mesh resting on the floor of the bounds is
  inside.
- Meshes are surfaces: a moving mesh wholly inside a closed obstacle mesh (no triangles
  crossing) is not detected. Slabs are solid boxes, so leaving the bounds always is.
- An obstacle given only a 2D footprint is extruded into a prism over the bounds' height.
- ``resolution`` (planning moves no point of the body farther than this between two checked
  states) is 1% of the bounds' longest side, but at most a quarter of the moving body's
  thinnest extent, so that a thin body is checked often enough for its size.
- ``check`` and ``is_free``, which planning uses, test the moving body's convex hull grown by
  ``margin`` = resolution / 2 on every face against the workspace mesh and the obstacles: a
  collision between two checked states is then seen at one of them (every point of the body
  is within resolution / 2 of where it was at the nearer one), as the 2D check's slack does.
  The bounds are tested with the body itself, so a body may rest on the floor of the box.
  ``check_exact`` tests the body itself against everything; the validator uses it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Iterable, Sequence

import numpy as np

from tampddl.manifest.meshes import load_mesh
from tampddl.manifest.model import Bounds3, Geometry
from tampddl.motion.raster import convex_pieces
from tampddl.motion.types import FIXED, FREE, BatchReport, CollisionReport, Obstacle, Pose, as_poses

RESOLUTION_FRACTION = 0.01  # resolution = 1% of the bounds' longest side, as OMPL's default
BODY_FRACTION = 0.25  # ... and at most this fraction of the moving body's thinnest extent
BOUNDS_GAP = 1e-6  # slabs start this fraction of the box's size outside it


# -- meshes ------------------------------------------------------------------------------


def bvh_model(mesh: Any) -> Any:
    """An FCL BVH model of a trimesh mesh's triangles."""
    import fcl

    vertices = np.asarray(mesh.vertices, dtype=np.float64)
    faces = np.asarray(mesh.faces, dtype=np.int64)
    model = fcl.BVHModel()
    model.beginModel(len(vertices), len(faces))
    model.addSubModel(vertices, faces)
    model.endModel()
    return model


def prism(geometry: Geometry, bounds: Bounds3) -> Any:
    """A 2D footprint extruded over the bounds' height (for obstacles without a mesh): the
    convex hull of each convex piece's top and bottom (no triangulation engine needed)."""
    import trimesh

    if geometry.footprint is None:
        raise ValueError("a 3D collision check needs a mesh (or a footprint) for every obstacle")
    (_, _, z0), (_, _, z1) = bounds
    parts = []
    for piece in convex_pieces(geometry.footprint):
        n = len(piece)
        points = np.vstack([np.column_stack([piece, np.full(n, z)]) for z in (z0, z1)])
        parts.append(trimesh.Trimesh(vertices=points).convex_hull)
    return trimesh.util.concatenate(parts)


def geometry_mesh(geometry: Geometry, bounds: Bounds3) -> Any:
    return load_mesh(geometry.mesh) if geometry.mesh is not None else prism(geometry, bounds)


def inflated(mesh: Any, margin: float) -> Any:
    """The convex hull of ``mesh`` with every face moved out by ``margin``: it contains every
    point within ``margin`` of the mesh. A flat mesh gets its grown bounding box instead."""
    import trimesh
    from scipy.spatial import HalfspaceIntersection

    hull = mesh.convex_hull
    if not hull.is_volume or hull.volume <= 0:
        low, high = np.asarray(mesh.bounds) + [[-margin] * 3, [margin] * 3]
        box = trimesh.creation.box(extents=high - low)
        box.apply_translation((low + high) / 2)
        return box
    normals = np.asarray(hull.face_normals)
    offsets = np.einsum("ij,ij->i", normals, np.asarray(hull.triangles_center)) + margin
    halfspaces = np.column_stack([normals, -offsets])
    corners = HalfspaceIntersection(halfspaces, np.asarray(hull.centroid)).intersections
    return trimesh.Trimesh(vertices=corners).convex_hull


def transform(pose: Pose) -> Any:
    """The FCL transform of a pose (x, y, z, qx, qy, qz, qw); FCL wants (w, x, y, z)."""
    import fcl

    if len(pose) != 7:
        raise ValueError(f"a 3D pose has 7 values (x, y, z, qx, qy, qz, qw), got {len(pose)}")
    x, y, z, qx, qy, qz, qw = (float(v) for v in pose)
    norm = math.sqrt(qx * qx + qy * qy + qz * qz + qw * qw)
    if not norm > 0:  # also NaN
        raise ValueError(f"pose {tuple(pose)} has no rotation (quaternion of length {norm})")
    # tuples, not numpy arrays: half the time of this call, which every check makes
    return fcl.Transform((qw / norm, qx / norm, qy / norm, qz / norm), (x, y, z))


# -- the checker -------------------------------------------------------------------------


@dataclass(frozen=True)
class _Body:
    name: str
    obj: Any  # fcl.CollisionObject at its fixed pose


class MeshChecker:
    """Collision checker of one mesh in a 3D workspace (see the module docstring).

    ``workspace_mesh`` may be None (an empty box). ``resolution`` defaults as the module
    docstring says; ``margin`` (default resolution / 2) grows the moving body for ``check``
    and ``is_free`` (not ``check_exact``). Not thread-safe: the moving objects' transforms are
    set in place.
    """

    dimension = 3

    def __init__(
        self,
        workspace_mesh: Any,
        bounds: Bounds3,
        moving_mesh: Any,
        obstacles: Sequence[Obstacle] = (),
        resolution: float | None = None,
        margin: float | None = None,
    ) -> None:
        import fcl

        (x0, y0, z0), (x1, y1, z1) = bounds
        if not (x0 < x1 and y0 < y1 and z0 < z1):
            raise ValueError(f"bounds {bounds} must have each minimum below its maximum")
        self._bounds = bounds
        thinnest = float(np.min(np.asarray(moving_mesh.extents)))
        self.resolution = resolution or min(RESOLUTION_FRACTION * max(x1 - x0, y1 - y0, z1 - z0),
                                            BODY_FRACTION * thinnest if thinnest > 0 else math.inf)
        self.margin = self.resolution / 2 if margin is None else margin
        self.exact = fcl.CollisionObject(bvh_model(moving_mesh), fcl.Transform())
        grown = inflated(moving_mesh, self.margin) if self.margin > 0 else moving_mesh
        self.moving = fcl.CollisionObject(bvh_model(grown), fcl.Transform())
        self.radius = float(np.linalg.norm(np.asarray(grown.vertices), axis=1).max())
        self._reach = float(np.linalg.norm(np.asarray(moving_mesh.vertices), axis=1).max())
        self._walls = ([] if workspace_mesh is None
                       else [fcl.CollisionObject(bvh_model(workspace_mesh), fcl.Transform())])
        self._box = self._slabs()
        self._obstacles = [
            _Body(o.name, fcl.CollisionObject(bvh_model(geometry_mesh(o.geometry, bounds))))
            for o in obstacles
        ]
        for body, obstacle in zip(self._obstacles, obstacles):
            body.obj.setTransform(transform(obstacle.pose))
        self.names = tuple(o.name for o in obstacles)
        self._request = fcl.CollisionRequest()

    @property
    def bounds(self) -> tuple[tuple[float, ...], tuple[float, ...]]:
        return self._bounds

    def check(self, pose: Pose) -> CollisionReport:
        """What the body grown by ``margin`` at ``pose`` meets (planning's check); the bounds
        with the body itself."""
        return self._check(self.moving, pose)

    def check_exact(self, pose: Pose) -> CollisionReport:
        """What the body itself at ``pose`` meets (no margin)."""
        return self._check(self.exact, pose)

    def _check(self, body: Any, pose: Pose) -> CollisionReport:
        if self._outside(pose):
            return FIXED
        place = transform(pose)
        body.setTransform(place)
        self.exact.setTransform(place)
        fixed = (any(self._collides(o, self.exact) for o in self._near_slabs(pose))
                 or any(self._collides(o, body) for o in self._walls))
        hits = frozenset(b.name for b in self._obstacles if self._collides(b.obj, body))
        if not hits:
            return FIXED if fixed else FREE
        return CollisionReport(fixed, hits)

    def is_free(self, pose: Pose) -> bool:
        if self._outside(pose):
            return False
        place = transform(pose)
        self.moving.setTransform(place)
        self.exact.setTransform(place)
        collides = self._collides
        return (not any(collides(o, self.exact) for o in self._near_slabs(pose))
                and not any(collides(o) for o in self._walls)
                and not any(collides(b.obj) for b in self._obstacles))

    def check_batch(self, poses: Iterable[Pose] | np.ndarray) -> BatchReport:
        """``check`` for an (N, 7) array of poses (one FCL query each)."""
        q = as_poses(poses, 7)
        fixed = np.zeros(len(q), dtype=bool)
        hits = np.zeros((len(q), len(self.names)), dtype=bool)
        for n, pose in enumerate(q):
            report = self.check(tuple(pose))
            fixed[n] = report.fixed
            hits[n] = [name in report.obstacles for name in self.names]
        return BatchReport(fixed, hits, self.names)

    # -- internals -----------------------------------------------------------------------

    def _collides(self, other: Any, body: Any = None) -> bool:
        import fcl

        moving = self.moving if body is None else body
        return fcl.collide(moving, other, self._request, fcl.CollisionResult()) > 0

    def _near_slabs(self, pose: Pose) -> list[Any]:
        """The slabs of the faces the body reaches (the others cannot be hit): FCL calls are
        most of a check's time."""
        low, high = self._bounds
        r = self._reach
        return [self._box[2 * axis + side] for axis in range(3) for side in (0, 1)
                if (float(pose[axis]) - r < low[axis] if side == 0
                    else float(pose[axis]) + r > high[axis])]

    def _outside(self, pose: Pose) -> bool:
        """Wholly outside the bounds: farther out than the mesh reaches (NaN counts too)."""
        (x0, y0, z0), (x1, y1, z1) = self._bounds
        r = self.radius
        x, y, z = float(pose[0]), float(pose[1]), float(pose[2])
        return not (x0 - r <= x <= x1 + r and y0 - r <= y <= y1 + r and z0 - r <= z <= z1 + r)

    def _slabs(self) -> list[Any]:
        """Six solid boxes around the bounds, each 2 x radius + 1 thick: a mesh within its
        radius of the box that crosses the boundary meets one of them."""
        import fcl

        low, high = np.array(self._bounds[0], float), np.array(self._bounds[1], float)
        gap = BOUNDS_GAP * float((high - low).max())
        thick = 2 * self.radius + 1.0
        outer_low, outer_high = low - gap - thick, high + gap + thick
        slabs = []
        for axis in range(3):
            for side in (0, 1):
                lo, hi = outer_low.copy(), outer_high.copy()
                if side == 0:
                    hi[axis] = low[axis] - gap
                else:
                    lo[axis] = high[axis] + gap
                size, centre = hi - lo, (hi + lo) / 2
                box = fcl.Box(*size)
                slabs.append(fcl.CollisionObject(box, fcl.Transform(np.eye(3), centre)))
        return slabs
