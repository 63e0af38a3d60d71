"""The fixed map's parts for one workspace: the disconnection provers of each body (on a 2D
map, or on a 3D world's projection where that is sound) and, from them, which component of
the fixed map's free space a body is in at a pose, or that it collides there.

What the motion answerer's proofs and the proofs that no plan exists (`abstraction/
no_plan.py`) share; it loads no planner and no route finder until a 3D world needs its
projection, so `lint` can ask it without the motion planning layer.
"""

from __future__ import annotations

from typing import Any

from tampddl.manifest.model import Geometry, MapWorkspace, MeshWorkspace
from tampddl.motion.collision2d import footprint_of
from tampddl.motion.proofs import ComponentMap, DiscProver
from tampddl.motion.types import CollisionChecker, Obstacle, Pose


class FixedMapParts:
    """Provers and parts of one workspace, each built once per body."""

    def __init__(self, workspace: MapWorkspace | MeshWorkspace, projection: bool = True):
        self.workspace, self.use_projection = workspace, projection
        self._provers: dict[Any, DiscProver | None] = {}
        self._projections: dict[Any, Any] = {}
        self._parts: dict[Any, int | None] = {}
        self._checkers: dict[Any, CollisionChecker] = {}
        self._components: dict[Any, ComponentMap] = {}

    def prover(self, geometry: Geometry,
               obstacles: tuple[Obstacle, ...] = ()) -> tuple[DiscProver | None, tuple[Obstacle, ...]]:
        """The prover of the body on a 2D map, or on a 3D world's projection when one is
        sound (projection.py), and the obstacles as it takes them."""
        if isinstance(self.workspace, MeshWorkspace):
            projected = self.projection(geometry)
            if projected is None or projected.prover is None:
                return None, ()
            return projected.prover, projected.proof_obstacles(obstacles)
        if self.workspace.grid is None:
            return None, ()
        footprint = footprint_of(geometry)
        if footprint not in self._provers:
            prover = DiscProver(self.workspace.grid, footprint)
            self._provers[footprint] = prover if prover.usable else None
        return self._provers[footprint], obstacles

    def projection(self, geometry: Geometry):
        """The 3D world seen from above by the body (None: off, a 2D map, or no mesh)."""
        if not self.use_projection or not isinstance(self.workspace, MeshWorkspace):
            return None
        if geometry not in self._projections:
            from tampddl.motion.projection import project

            self._projections[geometry] = project(self.workspace, geometry)
        return self._projections[geometry]

    def part(self, geometry: Geometry, pose: Pose, exact: bool = True) -> int | None:
        """Which part of the fixed map's free space the body is in at `pose`, every movable
        obstacle removed: 0 when it collides with the fixed map there (no motion starts or
        ends at such a pose), else the proofs' component of its position (no motion joins
        poses in different components, whatever the obstacles); None where there is no
        proof for this body (no prover, or the position is cut only by the proofs' cells).
        Without `exact`, collisions are only those the proofs' disc shows (the body deep in
        a wall), and the collision checker's tables (seconds on a large map) are not built."""
        key = (geometry, tuple(pose), exact)
        if key not in self._parts:
            self._parts[key] = self._part(geometry, pose, exact)
        return self._parts[key]

    def _part(self, geometry: Geometry, pose: Pose, exact: bool) -> int | None:
        if not exact:
            return self.disc_part(geometry, pose)
        if self.collides(geometry, pose):
            return 0
        return self.disc_part(geometry, pose) or None  # free, yet cut for the disc: no proof

    def collides(self, geometry: Geometry, pose: Pose) -> bool:
        """Whether the body at `pose` overlaps the fixed map, checked as the validator does."""
        if geometry not in self._checkers:
            from tampddl.motion.checkers import make_checker

            self._checkers[geometry] = make_checker(self.workspace, geometry)
        checker = self._checkers[geometry]
        return getattr(checker, "check_exact", checker.check)(pose).fixed

    def extent(self, geometry: Geometry, part: int) -> tuple[float, float, float, float] | None:
        """The box in metres (x0, y0, x1, y1) of a part `part` returned for the body."""
        prover, _ = self.prover(geometry)
        if prover is None or part <= 0:
            return None
        if geometry not in self._components:
            regions = prover.regions(())
            self._components[geometry] = ComponentMap(regions.components(())[regions.ids],
                                                      prover.size, prover.x0, prover.y0)
        return self._components[geometry].extent(part)

    def disc_part(self, geometry: Geometry, pose: Pose) -> int | None:
        """The proofs' component at the pose's position; 0 where the disc, which the body
        always holds, meets the fixed map."""
        prover, _ = self.prover(geometry)
        if prover is None:
            return None
        regions = prover.regions(())
        return int(regions.components(())[regions.region_at(pose)])
