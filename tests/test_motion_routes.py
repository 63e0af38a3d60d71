"""Routes on the generated Maze: a long motion that is possible is found by following a
route (no failed search at the 1 s motion limit), a closed door that separates the robot
from its target is proven, and a route never makes an impossible motion possible."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from tampddl.bench import maze
from tampddl.bench.generate import write_grid
from tampddl.frontend import load
from tampddl.manifest import Geometry, MapWorkspace
from tampddl.manifest.model import MotionSpec
from tampddl.motion.answer import FAILED, FIXED, PROOF, MotionAnswerer, is_clear
from tampddl.motion.checkers import make_checker
from tampddl.motion.planning import plan
from tampddl.motion.routes import RouteFinder, Turning, pivoted_waypoints, routed_waypoints
from tampddl.motion.types import MotionQuery, Obstacle
from test_motion_proofs import SE2, corridor, query


@pytest.fixture(scope="module")
def maze_grid(tmp_path_factory) -> Path:
    folder = tmp_path_factory.mktemp("maze")
    write_grid(folder, maze.generate("small", 0))
    return folder


def manifest_of(folder: Path, name: str):
    task = load(folder / "domain.pddl", [folder / f"{name}.pddl"]).tasks[0]
    return task.manifest


def closed_doors(manifest) -> tuple[Obstacle, ...]:
    door = manifest.types["door"]
    return tuple(Obstacle(name[: -len("-closed")], door, pose)
                 for name, pose in manifest.configurations.items() if name.endswith("-closed"))


def test_a_long_motion_across_the_maze_follows_a_route(maze_grid: Path) -> None:
    """maze-1-0: c0 (top left) to c10 (bottom right) around the closed door. RRTConnect
    needed 2-4 s for it, so at the 1 s limit it used to fail (and teach a false refinement)."""
    manifest = manifest_of(maze_grid, "maze-1-0")
    robot, places = manifest.objects["r1"], manifest.configurations
    doors = closed_doors(manifest)
    answerer = MotionAnswerer(manifest.workspace, seed=0)
    q = MotionQuery("r1", robot, places["c0"], (places["c10"],), doors)
    answer = answerer.answer(q, 10.0)  # the legs take well under 1 s; room for a busy machine
    assert answer.how == FIXED and answer.result.solved
    assert answerer.stats.routed == 1 and FAILED not in answerer.stats.counts
    path = answer.result.path
    assert path[0] == places["c0"] and path[-1] == places["c10"]
    assert is_clear(make_checker(manifest.workspace, robot, doors), path)
    steps = [math.dist(a[:2], b[:2]) for a, b in zip(path, path[1:])]
    assert max(steps) < 0.5  # dense: consecutive states a validity-check step apart


def test_a_closed_door_in_the_maze_is_proven_without_a_search(maze_grid: Path) -> None:
    """maze-3-2: each of its three doors, closed, cuts c0 off from c10."""
    manifest = manifest_of(maze_grid, "maze-3-2")
    robot, places = manifest.objects["r1"], manifest.configurations
    doors = closed_doors(manifest)
    answerer = MotionAnswerer(manifest.workspace, seed=0)
    for door in doors:
        q = MotionQuery("r1", robot, places["c0"], (places["c10"],), (door,))
        answer = answerer.answer(q, 1.0)
        assert answer.how == PROOF and answer.result.proven
        assert [o.name for o in answer.result.proof.omega] == [door.name]
    assert answerer.stats.counts == {PROOF: len(doors)}
    assert answerer.stats.route_attempts == 0


def test_a_route_through_a_gap_the_body_cannot_pass_is_no_path() -> None:
    """The triangle of test_motion_proofs: the route finder finds a route for its inscribed
    disc through a 1.4 m opening (its narrowest width is 1.5 m), the legs fail, and the
    answer is a failure."""
    side = math.sqrt(3.0)
    triangle = ((-0.5, -side / 2), (1.0, 0.0), (-0.5, side / 2))
    body = Geometry(footprint=triangle, motion=SE2)
    grid = corridor(14)
    start, target = (5.0, 2.0, 0.0), (15.0, 8.0, 0.0)  # not in line: a route with corners
    corners = RouteFinder(grid, triangle).route(start, target)
    assert corners is not None and len(corners) > 2
    answerer = MotionAnswerer(MapWorkspace(None, None, grid), seed=1)
    answer = answerer.answer(query(body, start=start, target=target), 0.5)
    assert answer.how == FAILED and not answer.result.solved
    assert answerer.stats.route_attempts == 1 and answerer.stats.routed == 0


def test_routed_waypoints_head_along_the_route_and_end_at_the_goal() -> None:
    corners = [(0.0, 0.0), (10.0, 0.0), (10.0, 10.0)]
    forward = routed_waypoints(corners, (0.0, 0.0, 0.0), (10.0, 10.0, 1.0), reverses=True)
    assert forward[-1] == (10.0, 10.0, 1.0) and len(forward) == 2
    assert forward[0][:2] == (10.0, 0.0)
    assert forward[0][2] == pytest.approx(math.pi / 4)  # from the corner before to the next
    backward = routed_waypoints(corners, (0.0, 0.0, math.pi), (10.0, 10.0, 1.0), reverses=True)
    assert math.cos(backward[0][2] - math.pi / 4) == pytest.approx(-1.0)  # drives backwards
    car = routed_waypoints(corners, (0.0, 0.0, math.pi), (10.0, 10.0, 1.0), reverses=False)
    assert math.cos(car[0][2] - math.pi / 4) == pytest.approx(1.0)


@pytest.mark.parametrize("domain", ["maze", "delivery"])
def test_every_door_pose_of_the_drawn_maps_is_free_for_the_planner(domain: str) -> None:
    """A door whose open pose the planner's checker calls colliding can never open (Delivery's
    d2 did: its pocket's wall was drawn 0.2 m low, touching the open door, where the paper's
    map leaves 0.2 m of play)."""
    import importlib

    import numpy as np

    from tampddl.manifest import OccupancyGrid

    module = importlib.import_module(f"tampddl.bench.{domain}")
    cells = np.flipud(np.where(module.walls(), 100, 0)).astype(np.int8).copy()
    workspace = MapWorkspace(None, None, OccupancyGrid(0.1, (0.0, 0.0, 0.0), cells))
    door = Geometry(footprint=((-7.5, -1.0), (7.5, -1.0), (7.5, 1.0), (-7.5, 1.0)))
    checker = make_checker(workspace, door)
    blocked = [(name, pose) for name, poses in module.DOORS.items() for pose in poses
               if not checker.is_free(pose)]
    assert blocked == []


def test_a_door_sliding_into_its_pocket_is_its_direct_motion() -> None:
    """examples/maze: door d2 slides 10 m into a pocket of its own width plus a cell. No
    route has clearance there, so the direct motion must be tried before any route (a
    route's failing legs used to take the whole limit, and the search never ran)."""
    from tampddl.motion.planning import DIRECT

    examples = Path(__file__).resolve().parents[1] / "examples" / "maze"
    task = load(examples / "domain.pddl", [examples / "problem.pddl"]).tasks[0]
    places, door = task.manifest.configurations, task.manifest.types["door"]
    answerer = MotionAnswerer(task.manifest.workspace, seed=0)
    q = MotionQuery("d2", door, places["d2-closed"], (places["d2-open"],), ())
    answer = answerer.answer(q, 1.0)
    assert answer.result.solved and answer.result.status == DIRECT
    assert answerer.stats.route_attempts == 0


def delivery_workspace() -> MapWorkspace:
    """The paper's Delivery map, drawn as `bench generate` draws it (0.1 m cells)."""
    import numpy as np

    from tampddl.bench import delivery
    from tampddl.manifest import OccupancyGrid

    cells = np.flipud(np.where(delivery.walls(), 100, 0)).astype(np.int8).copy()
    return MapWorkspace(None, None, OccupancyGrid(0.1, (0.0, 0.0, 0.0), cells))


DELIVERY_ROBOT = Geometry(footprint=((-5.0, -5.0), (5.0, -5.0), (5.0, 5.0), (-5.0, 5.0)),
                          motion=MotionSpec("reeds-shepp", 2.0))
DOOR = Geometry(footprint=((-7.5, -1.0), (7.5, -1.0), (7.5, 1.0), (-7.5, 1.0)),
                motion=MotionSpec("se2"))


@pytest.mark.parametrize("start, target, opened", [
    ("c8", "u6", ("d0", "d5", "d8", "d9")),  # out of d8's pocket, its open door 0.5 m beside
    ("u3", "c5", ("d2", "d3", "d4", "d5", "d6", "d9")),  # into c5's pocket, past d4 open
])
def test_motions_into_and_out_of_delivery_pockets_turn_on_the_spot(
        start: str, target: str, opened: tuple[str, ...]) -> None:
    """Motions of delivery-6-0402-2 and delivery-10-1100-2 that exist and failed at the 1 s
    motion limit: a 10 m square Reeds-Shepp robot must turn 90 degrees in a 15 m wide
    pocket, which no Reeds-Shepp curve between two route poses does and RRTConnect did not
    find within 1 s. The route's legs now turn on the spot where the body's disc is free."""
    from tampddl.bench import delivery

    places = delivery.PICKUPS | delivery.UNLOADS
    doors = tuple(Obstacle(name, DOOR, poses[name in opened])
                  for name, poses in delivery.DOORS.items())
    workspace = delivery_workspace()
    answerer = MotionAnswerer(workspace, seed=0)
    q = MotionQuery("r1", DELIVERY_ROBOT, places[start], (places[target],), doors)
    answer = answerer.answer(q, 1.0)
    assert answer.result.solved and FAILED not in answerer.stats.counts
    assert answerer.stats.pivoted >= 1
    path = answer.result.path
    assert path[0] == places[start] and path[-1] == places[target]
    assert is_clear(make_checker(workspace, DELIVERY_ROBOT, doors), path)


def test_a_turn_on_the_spot_is_found_on_the_poses_heading_line() -> None:
    """In a 12 m corridor a 10 m square cannot turn (its diagonal is 14.1 m); past the
    corridor's open end it can. The turning point lies on the pose's heading line, and the
    pivoted poses drive straight to it, turn there, drive on to the goal, and turn there."""
    import numpy as np

    from tampddl.manifest import OccupancyGrid

    cells = np.zeros((400, 600), dtype=np.int8)  # 60 x 40 m; x < 30 m is a corridor
    cells[:100, :300] = cells[220:, :300] = 100  # y from 10 to 22 m
    workspace = MapWorkspace(None, None, OccupancyGrid(0.1, (0.0, 0.0, 0.0), cells))
    checker = make_checker(workspace, DELIVERY_ROBOT)
    turning = Turning(checker.is_free, 0.2, 40.0, 0.5, 0.1 / math.sqrt(50))
    start = (8.0, 16.0, 0.0)
    assert not turning.turns(start[:2], 0.0, math.pi / 2)
    found = turning.point(start, reverses=True)
    assert found is not None and found[1] == pytest.approx(16.0)
    assert 33.7 < found[0] < 36.0  # where the disc clears the walls' ends (33.74 m)
    goal = (50.0, 30.0, math.pi / 2)
    poses = pivoted_waypoints([found, goal[:2]], start, goal, True, turning)
    leg = math.atan2(goal[1] - found[1], goal[0] - found[0])
    spot = [p for p in poses if p[:2] == found]  # arrive, then turn to head along the leg
    assert poses[: len(spot)] == spot and spot[0] == (found[0], 16.0, 0.0)
    assert spot[-1][2] == pytest.approx(leg) and len(spot) == 1 + math.ceil(leg / 0.2)
    assert poses[-1] == goal and poses[-2][:2] == goal[:2]  # the goal's turn on the spot
    legs = MotionQuery("r1", DELIVERY_ROBOT, start, tuple(poses))
    assert plan(legs, checker, search=False).solved  # every leg a direct motion
