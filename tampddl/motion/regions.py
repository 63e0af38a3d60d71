"""Configurations drawn from a manifest region: seeded rejection sampling, each draw
collision-free against the fixed map for every shape it must fit (the exact check
`validate` uses).

The candidates come from one random stream per region (its seed and name), and a draw is
the next free candidate: the first k draws are the same whatever the count, so raising a
region's count only adds configurations.
"""

from __future__ import annotations

import math
import random
from collections.abc import Sequence

from tampddl.manifest.model import Geometry, MapWorkspace, Region, Workspace
from tampddl.motion.checkers import make_checker
from tampddl.motion.types import Pose

TRIES_PER_DRAW = 1000  # candidates tried per configuration asked for, before giving up
DIGITS = 4  # coordinates are rounded (0.1 mm, 1e-4 rad) before they are checked


def draw_region(workspace: Workspace, shapes: Sequence[Geometry], region: Region,
                count: int | None = None) -> list[Pose]:
    """Up to ``count`` (default the region's) collision-free poses, in the order drawn;
    fewer when ``TRIES_PER_DRAW * count`` candidates did not give them all."""
    wanted = region.count if count is None else count
    exact_checks = [exact_check(workspace, shape) for shape in shapes]
    candidates = candidate_poses(region, workspace.dimension)
    found: list[Pose] = []
    for _ in range(TRIES_PER_DRAW * wanted):
        if len(found) == wanted:
            break
        pose = next(candidates)
        if pose is not None and all(not check(pose).fixed for check in exact_checks):
            found.append(pose)
    return found


def exact_check(workspace: Workspace, shape: Geometry):
    checker = make_checker(workspace, shape)
    return getattr(checker, "check_exact", checker.check)


def candidate_poses(region: Region, dimension: int):
    """Endless candidates: None for a point of the area's bounding box outside the area
    (a polygon), else a pose in the workspace's coordinates."""
    stream = random.Random(f"{region.seed}:{region.name}")  # str seeds are stable across runs
    xs, ys = [p[0] for p in region.area], [p[1] for p in region.area]
    while True:
        x = stream.uniform(min(xs), max(xs))
        y = stream.uniform(min(ys), max(ys))
        yaw = stream.uniform(*region.yaw)
        z = stream.uniform(*region.z) if region.z is not None else 0.0
        if not inside(region.area, x, y):
            yield None
        elif dimension == 2:
            yield rounded((x, y, yaw))
        else:
            yield rounded((x, y, z, *(region.orientation or yaw_quaternion(yaw))))


def yaw_quaternion(yaw: float) -> tuple[float, float, float, float]:
    """(qx, qy, qz, qw) of a rotation by ``yaw`` about z."""
    return 0.0, 0.0, math.sin(yaw / 2), math.cos(yaw / 2)


def rounded(pose: tuple[float, ...]) -> Pose:
    return tuple(round(value, DIGITS) + 0.0 for value in pose)  # + 0.0: no -0.0


def inside(polygon: Sequence[tuple[float, float]], x: float, y: float) -> bool:
    """Whether (x, y) is inside ``polygon`` (even-odd rule; the boundary may go either way)."""
    result = False
    for (x1, y1), (x2, y2) in zip(polygon, [*polygon[1:], polygon[0]]):
        if (y1 > y) != (y2 > y) and x < x1 + (y - y1) * (x2 - x1) / (y2 - y1):
            result = not result
    return result


def workspace_can_draw(workspace: Workspace | None) -> bool:
    """A 2D map whose grid loaded, or a 3D world (its mesh is read by the checker)."""
    if isinstance(workspace, MapWorkspace):
        return workspace.grid is not None
    return workspace is not None
