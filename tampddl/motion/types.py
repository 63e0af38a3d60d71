"""Data shared by the motion layer's modules: poses, obstacles, queries, results, and the
collision reports that the 2D and 3D checkers both return.

All coordinates are world coordinates in metres and radians: (x, y, yaw) in SE(2),
(x, y, z, qx, qy, qz, qw) in SE(3). Nothing here knows about pixels.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Iterable, Protocol

import numpy as np

from tampddl.manifest.model import Geometry

Pose = tuple[float, ...]


@dataclass(frozen=True)
class Obstacle:
    """A movable obstacle: its name, its geometry, and the pose it occupies."""

    name: str
    geometry: Geometry
    pose: Pose


@dataclass(frozen=True)
class CollisionReport:
    """What a pose collides with: the fixed workspace (or leaving it), and which obstacles."""

    fixed: bool
    obstacles: frozenset[str] = frozenset()

    @property
    def free(self) -> bool:
        return not self.fixed and not self.obstacles


FREE = CollisionReport(False)
FIXED = CollisionReport(True)


@dataclass(frozen=True)
class BatchReport:
    """Collision reports of many poses: ``fixed[i]``, and ``hits[i, j]`` for obstacle
    ``names[j]``."""

    fixed: np.ndarray
    hits: np.ndarray
    names: tuple[str, ...]

    @property
    def free(self) -> np.ndarray:
        return ~self.fixed & ~self.hits.any(axis=1)

    def report(self, i: int) -> CollisionReport:
        names = frozenset(n for n, hit in zip(self.names, self.hits[i]) if hit)
        return CollisionReport(bool(self.fixed[i]), names)

    def reports(self) -> list[CollisionReport]:
        return [self.report(i) for i in range(len(self.fixed))]


def as_poses(poses: Iterable[Pose] | np.ndarray, size: int) -> np.ndarray:
    array = np.asarray(poses, dtype=float)
    if array.ndim != 2 or array.shape[1] != size:
        raise ValueError(f"expected poses of {size} values, got an array of shape {array.shape}")
    return array


class CollisionChecker(Protocol):
    """Checks one moving geometry against a workspace and a fixed set of obstacles."""

    dimension: int  # 2 or 3
    resolution: float  # metres: the finest detail the workspace has

    def check(self, pose: Pose) -> CollisionReport: ...

    def is_free(self, pose: Pose) -> bool: ...

    @property
    def bounds(self) -> tuple[tuple[float, ...], tuple[float, ...]]: ...


@dataclass(frozen=True)
class MotionQuery:
    """Can `movable` go from `start` through `waypoints`, avoiding `obstacles`?"""

    movable: str
    geometry: Geometry
    start: Pose
    waypoints: tuple[Pose, ...]
    obstacles: tuple[Obstacle, ...] = ()

    def key(self) -> tuple:
        """Identity for the motion cache: same movable and body (what it carries changes its
        footprint), poses and obstacles at their poses."""
        obstacles = tuple(sorted((o.name, o.pose) for o in self.obstacles))
        return (self.movable, self.geometry.footprint, self.start, self.waypoints, obstacles)


@dataclass
class MotionResult:
    """A path when the query succeeded; otherwise what the search saw, for explanations."""

    path: list[Pose] | None
    planning_time: float
    samples: list[Pose] = field(default_factory=list)  # states the search reached from start
    collided: frozenset[str] = frozenset()  # obstacles the validity checker hit
    status: str = ""  # OMPL's planner status, for statistics
    # Which segment failed (0: start → waypoints[0], i: waypoints[i-1] → waypoints[i]);
    # `samples` are then the states grown from that segment's start. None when solved.
    failed_segment: int | None = None
    # A failure proven without search (`proofs.Separation`): final at every time limit.
    proof: Any = None

    @property
    def solved(self) -> bool:
        return self.path is not None

    @property
    def proven(self) -> bool:
        return self.proof is not None
