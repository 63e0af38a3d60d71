"""Explanations of failed motion queries: the topological refinements of the paper, section 3.

For a query of movable r from q_S that failed, with obstacles O:

- σ, the unreachable configurations: every candidate q (given by the caller) whose occupancy
  occ(r, q) is not inside H(q_S), the convex hull, in (x, y) for 2D and (x, y, z) for 3D, of
  the region r's body covered at the states the planner grew from q_S. Shapes are taken by
  their extreme points: the footprint's corners (2D) or the vertices of the mesh's convex hull
  (3D), placed at each sampled pose for H and at q for the test; a convex hull contains a
  shape iff it contains those points. The failed target is always in σ (the paper assumes a
  failed target unreachable; without it the task planner could propose the same step again).
- ω, the blocking obstacles: the movables of O that the validity checker found in collision
  during the search, at states that were otherwise free (see `planning._RecordingValidity`).

Why the hull of the covered region and not of the sampled positions alone: a footprint
reaches a metre or more beyond the robot's reference point, so against a hull of positions
almost every configuration near a wall, and even the start itself, would count as
unreachable (the tests show it). Both sides of the test are now occupancies.

Degenerate hulls: points that span fewer than d dimensions (fewer than d+1 of them, or all
on a line, or on a plane in 3D) have a lower-dimensional hull: a point, a segment, a polygon.
The same rule applies: a configuration is inside only if all its extreme points lie within
that lower-dimensional hull (up to `TOLERANCE`). That happens only for a shape without area
(or volume), so with a real footprint σ is then in practice every candidate. When the planner
reported no states at all (it never ran because the target itself is in collision, the
budget was gone, or the planner gives no search graph), nothing is known about the region,
and σ is the target alone.

Refinement modes (section 7): `all` as above; `reachable` keeps σ but sets ω = O; `obstacles`
keeps ω but sets σ = {target}; `none` sets σ = {target} and ω = O.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path
from typing import Mapping, Sequence

import numpy as np

from tampddl.manifest.meshes import load_mesh
from tampddl.manifest.model import Geometry
from tampddl.motion.types import MotionQuery, MotionResult, Pose

REFINEMENT_MODES = ("all", "reachable", "obstacles", "none")
TOLERANCE = 1e-6  # metres: how far outside a hull a point may be and still count as inside
HULL_CHUNK = 200_000  # points per Qhull call when thinning the covered region


@dataclass(frozen=True)
class Explanation:
    """From `start`, `movable` reaches none of `sigma` while all of `omega` stand where the
    query put them (⟨r, q_S, σ, ω⟩ of the paper; configurations and obstacles by name)."""

    movable: str
    start: Pose
    sigma: frozenset[str]
    omega: frozenset[str]
    # Proven (a disconnection proof): the candidates from which the same holds, the failed
    # segment's start among them; None for a sampled failure, which holds only from `start`.
    starts: frozenset[str] | None = None


def explain(
    result: MotionResult,
    query: MotionQuery,
    candidates: Mapping[str, Pose],
    mode: str = "all",
) -> Explanation:
    """The explanation of the failed `result` of `query`, under refinement `mode`.

    `candidates` are the configurations of interest for this movable, by name; they should
    include the query's target, which is found among them by its pose.
    """
    if mode not in REFINEMENT_MODES:
        raise ValueError(f"unknown refinement mode {mode!r}; one of {', '.join(REFINEMENT_MODES)}")
    if result.solved:
        raise ValueError("only a failed query has an explanation")
    segment = result.failed_segment or 0
    start = query.start if segment == 0 else query.waypoints[segment - 1]
    target = query.waypoints[segment]
    targets = frozenset(n for n, pose in candidates.items() if same_pose(pose, target))
    avoided = frozenset(o.name for o in query.obstacles if o.name != query.movable)
    if result.proven:
        return explain_proof(result.proof, query.movable, start, targets, candidates,
                             avoided, mode)
    sigma = targets
    if mode in ("all", "reachable") and result.samples:
        sigma = targets | unreachable(candidates, query.geometry, result.samples)
    omega = avoided if mode in ("reachable", "none") else result.collided & avoided
    return Explanation(query.movable, start, sigma, omega)


def explain_proof(proof, movable: str, start: Pose, targets: frozenset[str],
                  candidates: Mapping[str, Pose], avoided: frozenset[str],
                  mode: str) -> Explanation:
    """The exact explanation of a disconnection proof (`proofs.Separation`): ω its minimal
    separating obstacles; σ every candidate outside the start's component, and the
    candidates inside it as the starts the same holds from. Modes that keep only the
    target in σ keep only the start among the starts."""
    inside, outside = proof.split(candidates)
    here = frozenset(n for n, pose in candidates.items() if same_pose(pose, start))
    if mode in ("all", "reachable"):
        sigma, starts = targets | outside, (inside | here) - targets
    else:
        sigma, starts = targets, here
    omega = frozenset(o.name for o in proof.omega) & avoided
    if mode in ("reachable", "none"):
        omega = avoided
    return Explanation(movable, start, sigma, omega, starts)


def unreachable(
    candidates: Mapping[str, Pose], geometry: Geometry, samples: Sequence[Pose]
) -> frozenset[str]:
    """Names of the candidates whose occupancy is not inside the hull of the samples'
    occupancies."""
    shape = body_points(geometry)
    hull = Hull(covered_points(shape, samples))
    return frozenset(
        name for name, pose in candidates.items() if not hull.contains(placed(shape, pose))
    )


def covered_points(shape: np.ndarray, samples: Sequence[Pose]) -> np.ndarray:
    """Extreme points of the region the body covered at the sampled states: the shape's
    extreme points placed at every sample, thinned to the vertices of their hull chunk by
    chunk (a mesh with many vertices times many samples is a lot of points)."""
    kept = np.empty((0, shape.shape[1]))
    poses = np.asarray(samples, dtype=float)
    per_chunk = max(1, HULL_CHUNK // len(shape))
    for first in range(0, len(poses), per_chunk):
        chunk = placed_many(shape, poses[first : first + per_chunk])
        kept = _hull_vertices(np.vstack([kept, chunk]))
    return kept


# -- hulls of any dimension ----------------------------------------------------------------


class Hull:
    """The convex hull of points in R^d, also when they span only a lower-dimensional affine
    subspace (a point, a segment, a polygon in 3D): points are tested against that subspace
    and against the hull of the projections onto it."""

    def __init__(self, points: np.ndarray) -> None:
        self.empty = len(points) == 0
        if self.empty:
            return
        self.centre = points.mean(axis=0)
        centred = points - self.centre
        _, singular, axes = np.linalg.svd(centred, full_matrices=False)
        scale = max(1.0, float(np.abs(centred).max()))
        rank = int((singular > 1e-9 * scale).sum())
        self.basis, self.equations, self.interval = self._fit(centred, axes, rank)

    def _fit(
        self, centred: np.ndarray, axes: np.ndarray, rank: int
    ) -> tuple[np.ndarray, np.ndarray | None, tuple[float, float] | None]:
        """(basis of the subspace, facet equations when rank >= 2, interval when rank 1).
        Qhull rejects nearly flat sets; such a set is treated as one dimension lower."""
        from scipy.spatial import ConvexHull, QhullError

        while rank >= 2:
            basis = axes[:rank]
            try:
                return basis, ConvexHull(centred @ basis.T).equations, None
            except QhullError:
                rank -= 1
        basis = axes[:rank]
        if rank == 1:
            coordinates = centred @ basis.T
            return basis, None, (float(coordinates.min()), float(coordinates.max()))
        return basis, None, None

    def contains(self, points: np.ndarray, tolerance: float = TOLERANCE) -> bool:
        """True iff every row of `points` lies in the hull (within `tolerance`)."""
        if self.empty:
            return False
        centred = points - self.centre
        local = centred @ self.basis.T
        off_subspace = np.linalg.norm(centred - local @ self.basis, axis=1)
        if (off_subspace > tolerance).any():
            return False
        if self.equations is not None:
            normals, offsets = self.equations[:, :-1], self.equations[:, -1]
            return bool((local @ normals.T + offsets <= tolerance).all())
        if self.interval is not None:
            low, high = self.interval
            return bool(((local[:, 0] >= low - tolerance) & (local[:, 0] <= high + tolerance)).all())
        return True  # a single point, and every tested point is on it


# -- shapes at poses -----------------------------------------------------------------------


def body_points(geometry: Geometry) -> np.ndarray:
    """Extreme points of the movable's shape in its own frame: the footprint's corners (n×2)
    or the vertices of the mesh's convex hull (n×3); its origin alone when it has no shape."""
    if geometry.footprint is not None:
        return np.array(geometry.footprint, dtype=float)
    if geometry.mesh is not None:
        return _mesh_hull_vertices(Path(geometry.mesh))
    dimension = geometry.motion.dimension if geometry.motion is not None else 2
    return np.zeros((1, dimension))


def body_radius(geometry: Geometry) -> float:
    """How far the shape reaches from the movable's origin (how fast its points move when it
    turns)."""
    return float(np.linalg.norm(body_points(geometry), axis=1).max())


def placed(shape: np.ndarray, pose: Pose) -> np.ndarray:
    """Points of `shape` (body frame) in world coordinates at `pose`: (x, y, yaw) for a 2D
    shape, (x, y, z, qx, qy, qz, qw) for a 3D one."""
    if shape.shape[1] == 2:
        c, s = math.cos(pose[2]), math.sin(pose[2])
        return shape @ np.array([[c, s], [-s, c]]) + np.array(pose[:2])
    from scipy.spatial.transform import Rotation  # 3D only: scipy.spatial takes 0.1 s to import

    return Rotation.from_quat(pose[3:7]).apply(shape) + np.array(pose[:3])


def placed_many(shape: np.ndarray, poses: np.ndarray) -> np.ndarray:
    """`placed` for an (N, 3) or (N, 7) array of poses at once: all N x k points."""
    if shape.shape[1] == 2:
        c, s = np.cos(poses[:, 2]), np.sin(poses[:, 2])
        x = c[:, None] * shape[:, 0] - s[:, None] * shape[:, 1] + poses[:, 0:1]
        y = s[:, None] * shape[:, 0] + c[:, None] * shape[:, 1] + poses[:, 1:2]
        return np.stack([x, y], axis=-1).reshape(-1, 2)
    from scipy.spatial.transform import Rotation

    turned = Rotation.from_quat(poses[:, 3:7]).as_matrix() @ shape.T  # (N, 3, k)
    return (turned + poses[:, :3, None]).transpose(0, 2, 1).reshape(-1, 3)


def same_pose(a: Pose, b: Pose, tolerance: float = 1e-9) -> bool:
    """Equal configurations: yaw modulo 2π, and q and -q the same rotation."""
    if len(a) != len(b):
        return False
    if len(a) == 3:
        turn = (a[2] - b[2] + math.pi) % (2 * math.pi) - math.pi
        return math.dist(a[:2], b[:2]) <= tolerance and abs(turn) <= tolerance
    qa, qb = np.array(a[3:]), np.array(b[3:])
    qa, qb = qa / np.linalg.norm(qa), qb / np.linalg.norm(qb)
    return math.dist(a[:3], b[:3]) <= tolerance and abs(abs(float(qa @ qb)) - 1) <= tolerance


@lru_cache(maxsize=64)
def _mesh_hull_vertices(path: Path) -> np.ndarray:
    return _hull_vertices(np.asarray(load_mesh(path).vertices, dtype=float))


def _hull_vertices(points: np.ndarray) -> np.ndarray:
    """The points that are vertices of their convex hull; all of them when Qhull cannot
    build a full-dimensional hull (too few or flat points: then every point may matter)."""
    if len(points) <= points.shape[1] + 1:
        return points
    from scipy.spatial import ConvexHull, QhullError

    try:
        return points[ConvexHull(points).vertices]
    except QhullError:
        return points


