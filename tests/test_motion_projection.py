"""3D worlds decided on their 2D projection (motion/projection.py): sound on random box
worlds with walls the body can and cannot pass over, checked against FCL on random free
poses, against the exact free space of the disc, and against OMPL's SE(3) search; routes
in a 3D world."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import shapely

from tampddl.bench.world3d import centred_box, stl_bytes, triangles, yaw_pose
from tampddl.manifest.model import Geometry, MeshWorkspace, MotionSpec
from tampddl.motion.answer import FIXED, PROOF, MotionAnswerer
from tampddl.motion.checkers import make_checker
from tampddl.motion.planning import plan
from tampddl.motion.projection import Prism, disc_radius, project
from tampddl.motion.types import MotionQuery, Obstacle

BOUNDS = ((0.0, 0.0, 0.0), (16.0, 12.0, 3.0))
SE3 = MotionSpec("se3")
TALL, LOW = (0.0, 2.2), (0.0, 0.6)  # a 1 m cube (ball 0.5) cannot pass a 2.2 m wall, can a 0.6 m


def write(folder: Path, name: str, boxes) -> Path:
    path = folder / f"{name}.stl"
    path.write_bytes(stl_bytes(triangles(list(boxes))))
    return path


def random_world(rng: np.random.Generator, folder: Path) -> list[tuple]:
    """Walls across the room, 0.4 m thick, each with a gap (some narrower than the 1 m
    cube), some tall and some low; random posts. Returns the boxes."""
    boxes = []
    for _ in range(int(rng.integers(2, 5))):
        z0, z1 = TALL if rng.random() < 0.7 else LOW
        gap = float(rng.uniform(0.3, 2.0))
        if rng.random() < 0.5:
            x, g = float(rng.uniform(2, 14)), float(rng.uniform(1, 9))
            boxes += [(x, 0, z0, x + 0.4, g, z1), (x, g + gap, z0, x + 0.4, 12, z1)]
        else:
            y, g = float(rng.uniform(2, 10)), float(rng.uniform(1, 13))
            boxes += [(0, y, z0, g, y + 0.4, z1), (g + gap, y, z0, 16, y + 0.4, z1)]
    for _ in range(int(rng.integers(0, 4))):
        x, y = float(rng.uniform(0, 15)), float(rng.uniform(0, 11))
        z0, z1 = TALL if rng.random() < 0.5 else LOW
        boxes.append((x, y, z0, x + 0.8, y + 0.8, z1))
    write(folder, "walls", boxes)
    return boxes


def random_worlds(rng: np.random.Generator, tmp_path: Path, count: int):
    """`count` random worlds, each in its own folder: (boxes, workspace, robot, door)."""
    for world in range(count):
        folder = tmp_path / f"w{world}"
        folder.mkdir()
        boxes = random_world(rng, folder)
        yield (boxes, *setup(folder))


def setup(folder: Path) -> tuple[MeshWorkspace, Geometry, Geometry]:
    robot = write(folder, "robot", [centred_box((1.0, 1.0, 1.0))])
    door = write(folder, "door", [centred_box((0.3, 2.5, 2.4))])
    return (MeshWorkspace(folder / "walls.stl", BOUNDS), Geometry(None, robot, SE3),
            Geometry(None, door, SE3))


def random_doors(rng, door: Geometry) -> list[Obstacle]:
    """Doors standing (prisms) or tilted (not prisms: left out of proofs)."""
    doors = []
    for k in range(3):
        x, y, z = float(rng.uniform(1, 15)), float(rng.uniform(1, 11)), 1.2
        if rng.random() < 0.75:
            pose = yaw_pose(x, y, z, float(rng.uniform(-math.pi, math.pi)))
        else:
            q = rng.normal(size=4)
            pose = (x, y, z, *(q / np.linalg.norm(q)))
        doors.append(Obstacle(f"d{k}", door, tuple(float(v) for v in pose)))
    return doors


def random_pose(rng, z: tuple[float, float] = (0.5, 2.5)) -> tuple[float, ...]:
    q = rng.normal(size=4)
    q /= np.linalg.norm(q)
    return (float(rng.uniform(0, 16)), float(rng.uniform(0, 12)), float(rng.uniform(*z)),
            *(float(v) for v in q))


def upright(rng) -> tuple[float, ...]:
    return yaw_pose(float(rng.uniform(0.5, 15.5)), float(rng.uniform(0.5, 11.5)), 0.5, 0.0)


def free_cell(projection, obstacles, pose) -> bool:
    """Whether the pose's (x, y) lies in the proofs' free cells with all obstacles."""
    regions = projection.prover.regions(projection.proof_obstacles(obstacles))
    return regions.components(regions.obstacles)[regions.region_at(pose)] != 0


def test_every_free_pose_projects_into_the_proofs_free_space(tmp_path: Path) -> None:
    """The lemma the proofs rest on, against FCL: a pose free for the body itself (any
    orientation and height, over low walls too) has its (x, y) in the projection's free
    cells. Were a wall the cube can pass over used, poses above it would fail this."""
    rng = np.random.default_rng(3)
    free = over_low = 0
    for boxes, workspace, robot, door in random_worlds(rng, tmp_path, 12):
        projection = project(workspace, robot)
        assert projection.prover is not None
        doors = random_doors(rng, door)
        checker = make_checker(workspace, robot, doors)
        low = [shapely.box(b[0], b[1], b[3], b[4]) for b in boxes if b[5] == LOW[1]]
        for _ in range(1500):
            pose = random_pose(rng)
            if not checker.check_exact(pose).free:
                continue
            free += 1
            over_low += any(p.contains(shapely.Point(pose[:2])) for p in low)
            assert free_cell(projection, doors, pose), pose
    assert free > 5000, free
    assert over_low > 20, over_low  # the low walls were flown over


def exact_space(projection, boxes, obstacles) -> shapely.Geometry:
    """P for the projection's disc, exactly: the room less every used wall's and door's
    polygon grown by r (shapely, 128 segments per quarter)."""
    r = projection.radius
    (x0, y0, _), (x1, y1, _) = BOUNDS
    # the STL's float32 heights differ from the boxes' by 1e-7
    cut = [disc_radius(projection.ball, projection.centre_z, Prism(None, b[2], b[5]))
           for b in boxes]
    used = [shapely.box(b[0], b[1], b[3], b[4]) for b, c in zip(boxes, cut) if c >= r - 1e-6]
    used += [shapely.Polygon(np.array(o.geometry.footprint) + o.pose[:2])
             for o in projection.proof_obstacles(obstacles)]
    inner = shapely.box(x0 + r, y0 + r, x1 - r, y1 - r)
    return inner.difference(shapely.union_all(used).buffer(r, quad_segs=128)) if used else inner


def same_part(space: shapely.Geometry, a, b) -> bool:
    pa, pb = shapely.Point(a[:2]), shapely.Point(b[:2])
    return any(p.distance(pa) < 1e-9 and p.distance(pb) < 1e-9 for p in shapely.get_parts(space))


def test_proofs_are_sound_against_the_exact_disc_space(tmp_path: Path) -> None:
    """Random queries between upright poses: every one proven impossible has its ends in
    different parts of the exact free space of the disc (walls the body cannot pass, and
    standing doors), and so does its minimal ω alone."""
    rng = np.random.default_rng(5)
    proven = asked = 0
    for boxes, workspace, robot, door in random_worlds(rng, tmp_path, 15):
        answerer = MotionAnswerer(workspace)
        doors = random_doors(rng, door)
        projection = answerer._projection(MotionQuery("r", robot, upright(rng), ()))
        space = exact_space(projection, boxes, doors)
        for _ in range(120):
            a, b = upright(rng), upright(rng)
            asked += 1
            result = answerer.prove(MotionQuery("r", robot, a, (b,), tuple(doors)))
            if result is None:
                continue
            proven += 1
            assert not same_part(space, a, b), (a, b)
            omega = {o.name for o in result.proof.omega}
            kept = exact_space(projection, boxes, [d for d in doors if d.name in omega])
            assert not same_part(kept, a, b), (a, b)
    assert asked == 1800
    assert proven > 300, proven


def passage(folder: Path, height: tuple[float, float]) -> tuple[MeshWorkspace, Geometry]:
    """A wall right across the room (no gap), of the given height."""
    z0, z1 = height
    write(folder, "walls", [(7.8, 0, z0, 8.2, 12, z1)])
    workspace, robot, _ = setup(folder)
    return workspace, robot


def test_a_wall_the_body_passes_over_is_not_proven_and_is_solved(tmp_path: Path) -> None:
    workspace, robot = passage(tmp_path, LOW)
    query = MotionQuery("r", robot, yaw_pose(4, 6, 0.5, 0), (yaw_pose(12, 6, 0.5, 0),))
    answerer = MotionAnswerer(workspace)
    assert answerer.prove(query) is None
    answer = answerer.answer(query, 20.0)
    assert answer.result.solved
    checker = make_checker(workspace, robot)
    assert all(checker.check_exact(p).free for p in answer.result.path)
    assert max(p[2] for p in answer.result.path) > 1.1  # over the wall


def test_a_wall_the_body_cannot_pass_is_proven_and_ompl_agrees(tmp_path: Path) -> None:
    workspace, robot = passage(tmp_path, TALL)
    query = MotionQuery("r", robot, yaw_pose(4, 6, 0.5, 0), (yaw_pose(12, 6, 0.5, 0),))
    assert MotionAnswerer(workspace).answer(query, 1.0).how == PROOF
    searched = plan(query, make_checker(workspace, robot), time_limit=2.0, seed=0)
    assert not searched.solved


def test_without_projection_3d_queries_are_searched(tmp_path: Path) -> None:
    workspace, robot = passage(tmp_path, TALL)
    query = MotionQuery("r", robot, yaw_pose(4, 6, 0.5, 0), (yaw_pose(12, 6, 0.5, 0),))
    answerer = MotionAnswerer(workspace, projection=False)
    assert answerer.prove(query) is None
    assert answerer.answer(query, 0.5).how != PROOF


def test_tilted_and_low_obstacles_are_left_out_of_proofs(tmp_path: Path) -> None:
    write(tmp_path, "walls", [(7.8, 0, 0, 8.2, 12, 2.2)])
    workspace, robot, door = setup(tmp_path)
    projection = project(workspace, robot)
    standing = Obstacle("a", door, yaw_pose(4, 6, 1.2, 0.3))
    tilted = Obstacle("b", door, (4.0, 6.0, 1.2, 0.2, 0.0, 0.0, math.sqrt(0.96)))
    low = Obstacle("c", door, yaw_pose(4, 6, -1.0, 0.0))  # sunk: its top at 0.2 m
    assert [o.name for o in projection.proof_obstacles([standing, tilted, low])] == ["a"]
    assert [o.name for o in projection.route_obstacles([standing, tilted, low])] == ["a", "b", "c"]


@pytest.mark.parametrize("worlds,seconds", [
    (10, 1.0), pytest.param(40, 5.0, marks=pytest.mark.slow)])
def test_proven_queries_are_never_solved_by_a_search(tmp_path: Path, worlds: int,
                                                     seconds: float) -> None:
    """A proven query of each random world (where one is found), each given to OMPL's
    SE(3) search (RRTConnect) for `seconds`."""
    rng = np.random.default_rng(8)
    searched = 0
    for _, workspace, robot, door in random_worlds(rng, tmp_path, worlds):
        answerer, doors = MotionAnswerer(workspace), random_doors(rng, door)
        checker = make_checker(workspace, robot, doors)
        for _ in range(200):
            query = MotionQuery("r", robot, upright(rng), (upright(rng),), tuple(doors))
            if not (checker.is_free(query.start) and checker.is_free(query.waypoints[0])):
                continue
            if answerer.prove(query) is not None:
                assert not plan(query, checker, time_limit=seconds, seed=0).solved
                searched += 1
                break
    assert searched >= worlds // 2, searched  # most worlds have separated parts


def test_a_long_3d_motion_follows_a_route(tmp_path: Path) -> None:
    """A zig-zag of tall walls: the motion is planned leg by leg along the projection's
    route, and every state of the path is free for the body itself."""
    walls = [(3.8, 0, 0, 4.2, 9.5, 2.2), (7.8, 2.5, 0, 8.2, 12, 2.2),
             (11.8, 0, 0, 12.2, 9.5, 2.2)]
    write(tmp_path, "walls", walls)
    workspace, robot, _ = setup(tmp_path)
    query = MotionQuery("r", robot, yaw_pose(1.5, 1.5, 0.5, 0), (yaw_pose(14.5, 10.5, 0.5, 0),))
    answerer = MotionAnswerer(workspace)
    answer = answerer.answer(query, 5.0)
    assert answer.result.solved and answerer.stats.routed == 1
    checker = make_checker(workspace, robot)
    assert all(checker.check_exact(p).free for p in answer.result.path)


@pytest.mark.parametrize("proofs", [True, False])
def test_fixed_map_paths_and_routes_with_obstacles(tmp_path: Path, proofs: bool) -> None:
    """With a door out of the way the fixed-map path is the answer (one route for both)."""
    write(tmp_path, "walls", [(7.8, 0, 0, 8.2, 9.0, 2.2)])
    workspace, robot, door = setup(tmp_path)
    aside = Obstacle("d", door, yaw_pose(2, 10, 1.2, 0))
    query = MotionQuery("r", robot, yaw_pose(4, 2, 0.5, 0), (yaw_pose(12, 2, 0.5, 0),), (aside,))
    answer = MotionAnswerer(workspace, proofs=proofs).answer(query, 10.0)
    assert answer.result.solved
    if proofs:
        assert answer.how == FIXED
