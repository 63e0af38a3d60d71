"""Motion planning, explanations of failures and the motion cache, on maps drawn here.

The corridor: 30 x 14 m at 0.1 m per cell, a corridor y in [3, 7] closed by door d0 at
x = 15; each door has a slot in the wall above the corridor to slide into when open (d1's
slot is at x = 8 and d1 stays open). The robot is the paper's 2 x 1 m Reeds-Shepp car.

The planner uses the project's checkers (`make_checker`). Paths are re-checked, at a quarter
of the planner's validity-check step, by exact references that share no code with them: in
2D `make_reference_checker` (shapely polygons, touching allowed), in 3D `BoxWorldChecker`
(FCL boxes, below).
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Sequence

import numpy as np
import pytest

from tampddl.manifest.model import Geometry, MapWorkspace, MeshWorkspace, MotionSpec
from tampddl.manifest.rosmap import FREE, OCCUPIED, OccupancyGrid
from tampddl.motion.cache import MotionCache
from tampddl.motion.checkers import make_checker, make_reference_checker
from tampddl.motion.explain import Hull, explain, placed, unreachable
from tampddl.motion.planning import (
    DIRECT,
    INVALID_GOAL,
    INVALID_START,
    PlanningError,
    available_planners,
    interpolate_path,
    plan,
    planner_info,
    validity_step,
)
from tampddl.motion.types import CollisionReport, MotionQuery, MotionResult, Obstacle, Pose

RES = 0.1
ROBOT = Geometry(((-1, -0.5), (1, -0.5), (1, 0.5), (-1, 0.5)), None, MotionSpec("reeds-shepp", 2.0))
DOOR = Geometry(((-0.5, -3), (0.5, -3), (0.5, 3), (-0.5, 3)))
D0_CLOSED, D0_OPEN, D1_OPEN = (15.0, 5.0, 0.0), (15.0, 10.8, 0.0), (8.0, 10.8, 0.0)
START, GOAL = (3.0, 5.0, 0.0), (27.0, 5.0, math.pi / 2)  # no direct curve: the car manoeuvres
FRONT = {"s": START, "f1": (6.0, 5.0, 0.0), "f2": (10.0, 5.0, math.pi), "f3": (12.0, 4.8, 0.0)}
BEHIND = {"b1": (18.0, 5.0, 0.0), "b2": (22.0, 5.2, math.pi), "g": GOAL}
CANDIDATES = {**FRONT, **BEHIND}
ROOM_START, ROOM_GOAL = (3.0, 5.0, 0.0), (17.0, 5.0, 0.0)
FAIL_LIMIT = 1.0  # seconds for queries that cannot succeed: long enough to explore the front
OK_LIMIT = 2.0  # seconds for feasible queries (they take a few milliseconds)


# -- maps and checkers drawn by the tests ---------------------------------------------------


def drawn_grid(width: float, height: float, free_boxes: Sequence[tuple[float, ...]]) -> OccupancyGrid:
    """A map that is occupied except for the given (xmin, ymin, xmax, ymax) boxes."""
    cells = np.full((round(height / RES), round(width / RES)), OCCUPIED, dtype=np.int8)
    for x0, y0, x1, y1 in free_boxes:
        cells[round(y0 / RES) : round(y1 / RES), round(x0 / RES) : round(x1 / RES)] = FREE
    return OccupancyGrid(RES, (0.0, 0.0, 0.0), cells)


def corridor() -> OccupancyGrid:
    return drawn_grid(30, 14, [(0.5, 3, 29.5, 7), (14.5, 7, 15.5, 13.9), (7.5, 7, 8.5, 13.9)])


def doors(d0: Pose = D0_CLOSED) -> tuple[Obstacle, ...]:
    return (Obstacle("d0", DOOR, d0), Obstacle("d1", DOOR, D1_OPEN))


def map_workspace(grid: OccupancyGrid) -> MapWorkspace:
    return MapWorkspace(None, None, grid)


def exact_checker(grid: OccupancyGrid, moving: Geometry, obstacles: Sequence[Obstacle]):
    """The exact 2D reference: shapely polygons, touching allowed."""
    return make_reference_checker(map_workspace(grid), moving, obstacles)


def corridor_query(d0: Pose = D0_CLOSED, goal: Pose = GOAL, *waypoints: Pose) -> MotionQuery:
    return MotionQuery("r1", ROBOT, START, (*waypoints, goal), doors(d0))


def corridor_plan(query: MotionQuery, limit: float, seed: int = 7, **options) -> MotionResult:
    checker = make_checker(map_workspace(corridor()), ROBOT, query.obstacles)
    return plan(query, checker, time_limit=limit, seed=seed, **options)


def assert_free_when_rechecked(path: list[Pose], moving: Geometry, reference, step: float) -> None:
    """Every state of `path`, interpolated along the model's curves at `step`, is free."""
    dense = interpolate_path(path, moving, reference.bounds, step)
    assert len(dense) > len(path)
    blocked = [p for p in dense if not reference.check(p).free]
    assert not blocked, f"{len(blocked)} of {len(dense)} re-checked states collide, e.g. {blocked[0]}"


@pytest.fixture(scope="module")
def closed_result() -> MotionResult:
    return corridor_plan(corridor_query(), FAIL_LIMIT)


# -- planners ----------------------------------------------------------------------------


def test_the_issue_s_planners_are_available_and_lazyrrt_is_explained() -> None:
    names = available_planners()
    assert {"rrt", "rrtconnect", "rrtstar", "prm", "kpiece1"} <= set(names)
    assert planner_info("RRT*").name == "rrtstar" and planner_info("RRT-Connect").ompl_class == "RRTConnect"
    with pytest.raises(PlanningError, match="not in the installed OMPL bindings"):
        planner_info("LazyRRT")
    with pytest.raises(PlanningError, match="unknown planner"):
        planner_info("teleport")


def test_dubins_is_refused_by_planners_that_reverse_motions() -> None:
    car = Geometry(ROBOT.footprint, None, MotionSpec("dubins", 2.0))
    query = MotionQuery("r1", car, START, (GOAL,), doors(D0_OPEN))
    assert "rrt" in available_planners("dubins") and "prm" not in available_planners("dubins")
    with pytest.raises(PlanningError, match="cannot be reversed"):
        plan(query, make_checker(map_workspace(corridor()), car, query.obstacles), planner="prm")


def room() -> OccupancyGrid:
    """20 x 10 m, open but for a pillar in the middle, between ROOM_START and ROOM_GOAL:
    easy for every planner, FMT's fixed 1000 samples included (they miss the corridor)."""
    grid = drawn_grid(20, 10, [(0.5, 0.5, 19.5, 9.5)])
    grid.cells[40:60, 95:105] = OCCUPIED
    return grid


@pytest.mark.parametrize("model", ["reeds-shepp", "dubins", "se2"])
def test_every_2d_motion_model_plans_around_the_pillar(model: str) -> None:
    moving = Geometry(ROBOT.footprint, None, MotionSpec(model, 2.0 if model != "se2" else None))
    query = MotionQuery("r1", moving, ROOM_START, (ROOM_GOAL,))
    checker = make_checker(map_workspace(room()), moving, ())
    result = plan(query, checker, time_limit=OK_LIMIT, seed=1)
    assert result.solved and result.status != DIRECT, result.status
    assert result.path[0] == ROOM_START and result.path[-1] == ROOM_GOAL
    assert_free_when_rechecked(result.path, moving, exact_checker(room(), moving, ()),
                               validity_step(moving, RES) / 4)


ISSUE_PLANNERS = ("rrt", "rrtconnect", "rrtstar", "prm", "kpiece1")  # the rest take longer
PLANNER_CASES = [p if p in ISSUE_PLANNERS else pytest.param(p, marks=pytest.mark.slow)
                 for p in available_planners()]


@pytest.mark.parametrize("planner", PLANNER_CASES)
def test_every_available_planner_finds_a_valid_path(planner: str) -> None:
    moving = Geometry(ROBOT.footprint, None, MotionSpec("se2"))
    query = MotionQuery("r1", moving, ROOM_START, (ROOM_GOAL,))
    checker = make_checker(map_workspace(room()), moving, ())
    limit = 10.0 if planner in ("fmt", "bfmt") else OK_LIMIT  # batch planners: 1000 samples first
    result = plan(query, checker, planner=planner, time_limit=limit, seed=2)
    assert result.solved, result.status
    assert_free_when_rechecked(result.path, moving, exact_checker(room(), moving, ()),
                               validity_step(moving, RES) / 4)


# -- the corridor and its door -------------------------------------------------------------


def test_closed_door_fails_with_the_door_in_omega_and_the_far_side_in_sigma(closed_result) -> None:
    assert not closed_result.solved and closed_result.failed_segment == 0
    explanation = explain(closed_result, corridor_query(), CANDIDATES, "all")
    assert explanation.movable == "r1" and explanation.start == START
    assert explanation.omega == {"d0"}  # d1 stands open in its slot: never hit
    assert set(BEHIND) <= explanation.sigma
    assert not explanation.sigma & set(FRONT)


def test_open_door_path_is_collision_free_at_a_finer_resolution() -> None:
    query = corridor_query(D0_OPEN)
    result = corridor_plan(query, OK_LIMIT)
    assert result.solved and result.status != DIRECT, result.status
    assert result.path[0] == START and result.path[-1] == GOAL
    reference = exact_checker(corridor(), ROBOT, query.obstacles)
    assert_free_when_rechecked(result.path, ROBOT, reference, validity_step(ROBOT, RES) / 4)


def test_the_same_seed_gives_the_same_path() -> None:
    query = corridor_query(D0_OPEN)
    first = corridor_plan(query, OK_LIMIT, seed=11)
    corridor_plan(query, OK_LIMIT, seed=12)  # other searches in between change nothing
    corridor_plan(query, OK_LIMIT, seed=11, planner="kpiece1")
    again = corridor_plan(query, OK_LIMIT, seed=11)
    assert first.solved and first.status != DIRECT  # a real search
    assert first.path == again.path


def test_simplify_and_interpolate_keep_the_path_valid() -> None:
    query = corridor_query(D0_OPEN)
    raw = corridor_plan(query, OK_LIMIT, seed=5)
    simplified = corridor_plan(query, OK_LIMIT, seed=5, simplify=True)
    dense = corridor_plan(query, OK_LIMIT, seed=5, interpolate=True)
    assert raw.solved and simplified.solved and dense.solved
    assert len(dense.path) > len(raw.path)
    reference = exact_checker(corridor(), ROBOT, query.obstacles)
    for result in (simplified, dense):
        assert_free_when_rechecked(result.path, ROBOT, reference, validity_step(ROBOT, RES) / 4)


def test_a_door_slides_along_its_slot_by_the_direct_motion() -> None:
    """A door as wide as its slot moves along a line of measure zero: no sampling planner
    finds it, the direct motion checked before searching does."""
    door = Geometry(DOOR.footprint, None, MotionSpec("se2"))
    query = MotionQuery("d0", door, D0_OPEN, ((15.0, 10.2, 0.0),), (Obstacle("r1", ROBOT, START),))
    checker = exact_checker(corridor(), door, query.obstacles)
    result = plan(query, checker, time_limit=OK_LIMIT)
    assert result.status == DIRECT and result.path == [D0_OPEN, (15.0, 10.2, 0.0)]
    dense = plan(query, checker, time_limit=OK_LIMIT, interpolate=True).path
    assert len(dense) > 10 and all(p[0] == 15.0 and p[2] == 0.0 for p in dense)


def test_optimizing_planners_stop_at_their_first_solution_unless_asked_to_optimize() -> None:
    query = MotionQuery("r1", ROBOT, ROOM_START, (ROOM_GOAL,))
    checker = make_checker(map_workspace(room()), ROBOT, ())
    first = plan(query, checker, planner="rrtstar", time_limit=0.5, seed=1)
    best = plan(query, checker, planner="rrtstar", time_limit=0.5, seed=1, optimize=True)
    assert first.solved and best.solved
    assert first.planning_time < 0.25 <= 0.45 < best.planning_time


def test_approximate_solutions_are_rejected() -> None:
    result = corridor_plan(corridor_query(), 0.3, planner="rrt")  # OMPL's RRT reports one
    assert result.path is None and result.status == "Approximate solution"


def test_refinement_modes(closed_result) -> None:
    query = corridor_query()
    everything = explain(closed_result, query, CANDIDATES, "all")
    reachable = explain(closed_result, query, CANDIDATES, "reachable")
    obstacles = explain(closed_result, query, CANDIDATES, "obstacles")
    none = explain(closed_result, query, CANDIDATES, "none")
    assert reachable.sigma == everything.sigma and reachable.omega == {"d0", "d1"}
    assert obstacles.sigma == {"g"} and obstacles.omega == everything.omega
    assert none.sigma == {"g"} and none.omega == {"d0", "d1"}
    with pytest.raises(ValueError, match="refinement mode"):
        explain(closed_result, query, CANDIDATES, "some")


def test_waypoints_are_planned_in_turn_and_the_failing_segment_is_explained() -> None:
    through = FRONT["f2"]
    open_result = corridor_plan(corridor_query(D0_OPEN, GOAL, through), OK_LIMIT)
    assert open_result.solved and through in open_result.path
    query = corridor_query(D0_CLOSED, GOAL, through)
    closed = corridor_plan(query, FAIL_LIMIT)
    assert closed.failed_segment == 1
    explanation = explain(closed, query, CANDIDATES)
    assert explanation.start == through and explanation.omega == {"d0"}
    assert set(BEHIND) <= explanation.sigma and not explanation.sigma & set(FRONT)


def test_a_goal_inside_a_door_is_explained_without_searching() -> None:
    query = corridor_query(D0_CLOSED, D0_CLOSED)  # the robot's goal is where the door stands
    result = corridor_plan(query, FAIL_LIMIT)
    assert result.status == INVALID_GOAL and result.planning_time < 0.1
    explanation = explain(result, query, {**CANDIDATES, "in-door": D0_CLOSED})
    assert explanation.sigma == {"in-door"} and explanation.omega == {"d0"}


def test_a_start_in_collision_reaches_nothing() -> None:
    query = MotionQuery("r1", ROBOT, (15.0, 5.0, 0.0), (GOAL,), doors())
    result = corridor_plan(query, FAIL_LIMIT)
    assert result.status == INVALID_START
    assert explain(result, query, CANDIDATES).sigma == set(CANDIDATES)


# -- hulls -------------------------------------------------------------------------------


def test_hull_of_degenerate_samples() -> None:
    point = Geometry(None, None, MotionSpec("se2"))  # no shape: its origin only
    on_line = {"a": (1.0, 1.0, 0.0), "b": (2.5, 2.5, 0.0), "off": (2.0, 1.0, 0.0), "far": (4.0, 4.0, 0.0)}
    line = [(1.0, 1.0, 0.0), (2.0, 2.0, 1.0), (3.0, 3.0, 2.0)]  # collinear positions
    assert unreachable(on_line, point, line) == {"off", "far"}
    assert unreachable(on_line, point, line[:2]) == {"b", "off", "far"}  # a segment
    assert unreachable(on_line, point, [(1.0, 1.0, 0.0)]) == {"b", "off", "far"}  # a point
    assert unreachable(on_line, point, []) == set(on_line)
    turned = {"same": (1.0, 1.0, 0.0), "half-turn": (1.0, 1.0, math.pi), "quarter": (1.0, 1.0, 1.5)}
    assert unreachable(turned, ROBOT, [(1.0, 1.0, 0.0)]) == {"quarter"}  # one footprint's hull


def test_hull_in_3d_coplanar_and_full() -> None:
    square = np.array([[0, 0, 1], [2, 0, 1], [2, 2, 1], [0, 2, 1]], dtype=float)
    flat = Hull(square)
    assert flat.contains(np.array([[1.0, 1.0, 1.0]])) and not flat.contains(np.array([[1.0, 1.0, 1.1]]))
    solid = Hull(np.vstack([square, square + [0, 0, 2]]))
    assert solid.contains(np.array([[1.0, 1.0, 2.0], [0.0, 0.0, 1.0]]))
    assert not solid.contains(np.array([[1.0, 1.0, 3.5]]))


# -- the motion cache --------------------------------------------------------------------


def test_motion_cache_plans_each_query_once_and_retries_failures_only_with_more_time() -> None:
    cache = MotionCache()
    open_query, closed_query = corridor_query(D0_OPEN), corridor_query()
    checker_open = make_checker(map_workspace(corridor()), ROBOT, open_query.obstacles)
    checker_closed = make_checker(map_workspace(corridor()), ROBOT, closed_query.obstacles)
    first = cache.plan(open_query, checker_open, time_limit=OK_LIMIT, seed=1)
    assert cache.plan(open_query, checker_open, time_limit=0.01, seed=1) is first
    failed = cache.plan(closed_query, checker_closed, time_limit=0.2, seed=1)
    assert not failed.solved
    assert cache.plan(closed_query, checker_closed, time_limit=0.1) is failed  # less time
    assert (cache.hits, cache.misses) == (2, 2)
    retried = cache.plan(closed_query, checker_closed, time_limit=0.4, seed=1)
    assert retried is not failed and cache.misses == 3
    assert cache.lookup(closed_query, 0.4) is retried
    moved = corridor_query((15.0, 10.7, 0.0))  # d0 open, but at another pose: another query
    assert cache.lookup(moved, OK_LIMIT) is None


# -- 3D: a box robot, a wall with a hole, a door mesh ----------------------------------------


BOUNDS_3D = ((0.0, 0.0, 0.0), (10.0, 10.0, 4.0))
WALL_PIECES = [  # (centre, size): a wall x in [4.8, 5.2] with a 2 x 2 m hole y in [4, 6], z in [1, 3]
    ((5.0, 2.0, 2.0), (0.4, 4.0, 4.0)),
    ((5.0, 8.0, 2.0), (0.4, 4.0, 4.0)),
    ((5.0, 5.0, 0.5), (0.4, 2.0, 1.0)),
    ((5.0, 5.0, 3.5), (0.4, 2.0, 1.0)),
]
IDENTITY = (0.0, 0.0, 0.0, 1.0)
DOOR_3D_CLOSED, DOOR_3D_OPEN = (4.6, 5.0, 2.0, *IDENTITY), (4.6, 8.5, 2.0, *IDENTITY)
QUARTER_TURN = (0.0, 0.0, math.sin(math.pi / 4), math.cos(math.pi / 4))  # about z
START_3D, GOAL_3D = (2.0, 5.0, 2.0, *IDENTITY), (8.0, 2.0, 1.0, *QUARTER_TURN)  # not in line
FRONT_3D = {"s": START_3D, "f1": (2.5, 3.0, 2.0, *IDENTITY), "f2": (3.0, 7.0, 1.5, *IDENTITY)}
BEHIND_3D = {"b1": (7.0, 3.0, 2.0, *IDENTITY), "b2": (7.5, 7.5, 2.5, *IDENTITY), "g": GOAL_3D}


class BoxWorldChecker:
    """Exact 3D reference for worlds of boxes (FCL primitives): the moving mesh and the
    obstacle meshes are taken as their bounding boxes, which is exact for the box meshes here."""

    dimension = 3
    resolution = 0.1

    def __init__(self, workspace: MeshWorkspace, moving: Geometry, obstacles: Sequence[Obstacle]):
        import fcl

        self.fcl, self.bounds = fcl, workspace.bounds
        self.walls = [self._box(c, s) for c, s in WALL_PIECES]
        self.robot_size = _mesh_extents(moving.mesh)
        self.robot = self._box((0, 0, 0), self.robot_size)
        self.corners = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)]) \
            * np.array(self.robot_size) / 2
        self.obstacles = [(o.name, self._placed_box(_mesh_extents(o.geometry.mesh), o.pose)) for o in obstacles]

    def _box(self, centre, size):
        return self.fcl.CollisionObject(self.fcl.Box(*size), self.fcl.Transform(np.eye(3), np.array(centre, float)))

    def _placed_box(self, size, pose):
        from scipy.spatial.transform import Rotation

        box = self.fcl.CollisionObject(self.fcl.Box(*size))
        box.setTransform(self.fcl.Transform(Rotation.from_quat(pose[3:7]).as_matrix(), np.array(pose[:3])))
        return box

    def _hits(self, a, b) -> bool:
        return self.fcl.collide(a, b, self.fcl.CollisionRequest(), self.fcl.CollisionResult()) > 0

    def check(self, pose: Pose) -> CollisionReport:
        from scipy.spatial.transform import Rotation

        corners = placed(self.corners, pose)
        low, high = self.bounds
        outside = bool((corners < np.array(low)).any() or (corners > np.array(high)).any())
        robot = self._placed_box(self.robot_size, pose)
        fixed = outside or any(self._hits(robot, wall) for wall in self.walls)
        return CollisionReport(fixed, frozenset(n for n, box in self.obstacles if self._hits(robot, box)))

    def is_free(self, pose: Pose) -> bool:
        return self.check(pose).free


def _mesh_extents(path) -> tuple[float, float, float]:
    import trimesh

    return tuple(float(v) for v in trimesh.load(str(path), force="mesh").extents)


@pytest.fixture(scope="module")
def box_world(tmp_path_factory) -> dict:
    import trimesh

    folder: Path = tmp_path_factory.mktemp("box-world")
    wall = trimesh.util.concatenate([trimesh.creation.box(s, trimesh.transformations.translation_matrix(c))
                                     for c, s in WALL_PIECES])
    wall.export(folder / "wall.stl")
    trimesh.creation.box((0.8, 0.8, 0.8)).export(folder / "robot.stl")
    trimesh.creation.box((0.2, 2.4, 2.4)).export(folder / "door.stl")
    return {
        "workspace": MeshWorkspace(folder / "wall.stl", BOUNDS_3D, wall),
        "robot": Geometry(None, folder / "robot.stl", MotionSpec("se3")),
        "door": Geometry(None, folder / "door.stl"),
    }


def box_world_query(world: dict, door: Pose) -> MotionQuery:
    return MotionQuery("r1", world["robot"], START_3D, (GOAL_3D,), (Obstacle("d", world["door"], door),))


def test_3d_door_mesh_blocks_the_hole_and_is_explained(box_world) -> None:
    query = box_world_query(box_world, DOOR_3D_CLOSED)
    checker = make_checker(box_world["workspace"], box_world["robot"], query.obstacles)
    result = plan(query, checker, time_limit=FAIL_LIMIT, seed=3)
    assert not result.solved
    explanation = explain(result, query, {**FRONT_3D, **BEHIND_3D})
    assert explanation.omega == {"d"}
    assert set(BEHIND_3D) <= explanation.sigma and not explanation.sigma & set(FRONT_3D)


def test_3d_open_door_lets_the_box_through(box_world) -> None:
    query = box_world_query(box_world, DOOR_3D_OPEN)
    checker = make_checker(box_world["workspace"], box_world["robot"], query.obstacles)
    result = plan(query, checker, time_limit=OK_LIMIT, seed=3)
    assert result.solved and result.status != DIRECT, result.status
    reference = BoxWorldChecker(box_world["workspace"], box_world["robot"], query.obstacles)
    assert_free_when_rechecked(result.path, box_world["robot"], reference,
                               validity_step(box_world["robot"], reference.resolution) / 4)
