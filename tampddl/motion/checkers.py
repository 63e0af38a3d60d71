"""One entry point for collision checkers: ``make_checker`` picks 2D or 3D from the workspace.

2D (a ``MapWorkspace``): ``GridChecker`` on the map's occupancy grid, at the map's resolution,
for the moving object's footprint (or its mesh seen from above). 3D (a ``MeshWorkspace``):
``MeshChecker`` with FCL, resolution 1% of the bounds' longest side. Both follow the
``CollisionChecker`` protocol of ``tampddl.motion.types``; both also offer ``check_batch``.
"""

from __future__ import annotations

from typing import Sequence

from tampddl.manifest.meshes import workspace_mesh
from tampddl.manifest.model import Geometry, MapWorkspace, MeshWorkspace
from tampddl.motion.collision2d import GridChecker, ShapelyChecker, footprint_of
from tampddl.motion.collision3d import MeshChecker, geometry_mesh
from tampddl.motion.types import CollisionChecker, Obstacle


def make_checker(
    workspace: MapWorkspace | MeshWorkspace,
    moving: Geometry,
    obstacles: Sequence[Obstacle] = (),
    *,
    tolerance: float | None = None,
    phases: int | None = None,
) -> CollisionChecker:
    """A collision checker for ``moving`` in ``workspace`` among ``obstacles`` at their poses.

    ``tolerance`` and ``phases`` tune the 2D checker (see ``GridChecker``; by default the
    finest its table budget allows). Raises
    ValueError when the workspace did not load or a shape is missing.
    """
    if isinstance(workspace, MapWorkspace):
        if workspace.grid is None:
            raise ValueError("the map workspace did not load: no occupancy grid")
        footprint = footprint_of(moving)
        return GridChecker(workspace.grid, footprint, obstacles, tolerance, phases)
    if isinstance(workspace, MeshWorkspace):
        if moving.mesh is None:
            raise ValueError("a 3D workspace needs a mesh for the moving object")
        mesh = workspace_mesh(workspace)
        moving_mesh = geometry_mesh(moving, workspace.bounds)
        return MeshChecker(mesh, workspace.bounds, moving_mesh, obstacles)
    raise TypeError(f"not a workspace: {workspace!r}")


def make_reference_checker(
    workspace: MapWorkspace, moving: Geometry, obstacles: Sequence[Obstacle] = ()
) -> ShapelyChecker:
    """The exact, slow 2D checker (shapely polygons), for tests and benchmarks."""
    if workspace.grid is None:
        raise ValueError("the map workspace did not load: no occupancy grid")
    return ShapelyChecker(workspace.grid, footprint_of(moving), obstacles)
