"""Disconnection proofs (motion/proofs.py): sound on random maps, checked against an exact
geometric construction of the disc's free space and against OMPL; exact explanations;
proven failures are final; paths are reused across obstacle placements."""

from __future__ import annotations

import math

import numpy as np
import pytest
import shapely

from tampddl.manifest import Geometry, MapWorkspace, OccupancyGrid
from tampddl.manifest.model import MotionSpec
from tampddl.motion.answer import CACHE, FIXED, PROOF, REUSE, SEARCH, MotionAnswerer
from tampddl.motion.checkers import make_checker
from tampddl.motion.collision2d import placed_polygon
from tampddl.motion.explain import explain
from tampddl.motion.planning import plan
from tampddl.motion.proofs import DiscProver
from tampddl.motion.types import MotionQuery, Obstacle


def box(width: float, height: float) -> tuple[tuple[float, float], ...]:
    w, h = width / 2, height / 2
    return ((-w, -h), (w, -h), (w, h), (-w, h))


ROBOT = box(2.0, 1.0)  # inscribed radius 0.5 m about its centre
SE2 = MotionSpec("se2")
CAR = Geometry(footprint=ROBOT, motion=MotionSpec("reeds-shepp", 1.0))
DOOR = Geometry(footprint=box(0.4, 3.0))


def random_rooms(rng: np.random.Generator, rows: int = 48, cols: int = 64,
                 resolution: float = 0.25) -> OccupancyGrid:
    """Walls across the map, each with a gap of random width (some just around the
    robot's sizes), random blocks, and a few unknown cells."""
    cells = np.zeros((rows, cols), dtype=np.int8)
    for _ in range(int(rng.integers(2, 5))):
        if rng.random() < 0.5:
            c = int(rng.integers(4, cols - 4))
            cells[:, c : c + 2] = 100
            g, width = int(rng.integers(2, rows - 8)), int(rng.integers(2, 8))
            cells[g : g + width, c : c + 2] = 0
        else:
            r = int(rng.integers(4, rows - 4))
            cells[r : r + 2, :] = 100
            g, width = int(rng.integers(2, cols - 8)), int(rng.integers(2, 8))
            cells[r : r + 2, g : g + width] = 0
    for _ in range(int(rng.integers(0, 6))):
        r, c = int(rng.integers(rows)), int(rng.integers(cols))
        cells[r : r + int(rng.integers(1, 4)), c : c + int(rng.integers(1, 4))] = 100
    cells[rng.random(cells.shape) < 0.002] = -1
    return OccupancyGrid(resolution, (-2.0, 1.0, 0.0), cells)


def exact_disc_space(grid: OccupancyGrid, radius: float, obstacles) -> shapely.Geometry:
    """P = {p : dist(p, blocked ∪ obstacles) >= r}, built exactly with shapely (arcs with
    128 segments per quarter, which only makes P a hair larger)."""
    (x0, y0), (x1, y1) = grid.bounds
    inner = shapely.box(x0 + radius, y0 + radius, x1 - radius, y1 - radius)
    blocked = [shapely.box(*b) for b in grid.occupied_world_boxes()]
    blocked += [placed_polygon(o.geometry.footprint, o.pose) for o in obstacles]
    if not blocked:
        return inner
    return inner.difference(shapely.union_all(blocked).buffer(radius, quad_segs=128))


def same_part(space: shapely.Geometry, a, b) -> bool:
    pa, pb = shapely.Point(a[:2]), shapely.Point(b[:2])
    for part in shapely.get_parts(space):
        if part.distance(pa) < 1e-9 and part.distance(pb) < 1e-9:
            return True
    return False


def random_pose(rng, grid: OccupancyGrid) -> tuple[float, float, float]:
    (x0, y0), (x1, y1) = grid.bounds
    return (float(rng.uniform(x0, x1)), float(rng.uniform(y0, y1)),
            float(rng.uniform(-math.pi, math.pi)))


def test_proofs_are_sound_against_the_exact_disc_space() -> None:
    """Thousands of random queries on random maps with random doors: every query called
    impossible has its start and target in different parts of the exact free space of the
    inscribed disc (so no body containing the disc can make the motion)."""
    rng = np.random.default_rng(11)
    proven = asked = 0
    for _ in range(30):
        grid = random_rooms(rng)
        prover = DiscProver(grid, ROBOT)
        doors = [Obstacle(f"d{k}", DOOR, random_pose(rng, grid)) for k in range(3)]
        space = exact_disc_space(grid, prover.radius, doors)
        for _ in range(150):
            a, b = random_pose(rng, grid), random_pose(rng, grid)
            asked += 1
            separation = prover.prove(a, [b], doors)
            if separation is None:
                continue
            proven += 1
            assert not same_part(space, a, b), (a, b)
            # the minimal ω still separates them, exactly
            kept = exact_disc_space(grid, prover.radius, separation.omega)
            assert not same_part(kept, a, b), (a, b, [o.name for o in separation.omega])
    assert asked == 4500
    assert proven > 1000, proven  # the maps do have separated regions


def test_omega_is_minimal_and_sigma_is_the_outside_of_the_start_component() -> None:
    rng = np.random.default_rng(3)
    checked = 0
    for _ in range(20):
        grid = random_rooms(rng)
        prover = DiscProver(grid, ROBOT)
        doors = [Obstacle(f"d{k}", DOOR, random_pose(rng, grid)) for k in range(4)]
        for _ in range(40):
            a, b = random_pose(rng, grid), random_pose(rng, grid)
            separation = prover.prove(a, [b], doors)
            if separation is None or not separation.omega:
                continue
            checked += 1
            for dropped in separation.omega:
                rest = [o for o in separation.omega if o is not dropped]
                assert prover.prove(a, [b], rest) is None  # every member is needed
            candidates = {f"q{i}": random_pose(rng, grid) for i in range(20)} | {"a": a, "b": b}
            inside, outside = separation.split(candidates)
            assert "a" in inside and "b" in outside
            for name in outside:  # none of σ is reachable from a, nor from any other start
                assert prover.prove(a, [candidates[name]], separation.omega) is not None
    assert checked > 20


def corridor(gap_cells: int) -> OccupancyGrid:
    """A 20 x 10 m room at 0.1 m split by a wall at x = 10 m with one opening of
    `gap_cells` cells, centred at y = 5 m."""
    cells = np.zeros((100, 200), dtype=np.int8)
    cells[:, 99:101] = 100
    low = 50 - gap_cells // 2
    cells[low : low + gap_cells, 99:101] = 0
    return OccupancyGrid(0.1, (0.0, 0.0, 0.0), cells)


def query(grid_geometry: Geometry = CAR, obstacles=(), start=(5.0, 5.0, 0.0),
          target=(15.0, 5.0, 0.0)) -> MotionQuery:
    return MotionQuery("r1", grid_geometry, start, (target,), tuple(obstacles))


def test_a_gap_just_wider_than_the_body_is_not_proven_and_is_solved() -> None:
    grid = corridor(12)  # 1.2 m opening, the body is 1 m wide
    workspace = MapWorkspace(None, None, grid)
    answer = MotionAnswerer(workspace, seed=1).answer(query(), 5.0)
    assert answer.how == SEARCH and answer.result.solved


def test_a_gap_only_the_inscribed_disc_fits_through_is_dont_know_then_ompl() -> None:
    """An equilateral triangle about its centre: inscribed disc 1 m across, narrowest width
    1.5 m. Through a 1.2 m opening the disc fits and the body does not: the proof says
    nothing, and OMPL's search decides (it fails)."""
    side = math.sqrt(3.0)  # inradius side / (2·√3) = 0.5 m
    triangle = ((-0.5, -side / 2), (1.0, 0.0), (-0.5, side / 2))
    body = Geometry(footprint=triangle, motion=SE2)
    grid = corridor(12)
    prover = DiscProver(grid, triangle)
    assert prover.radius == pytest.approx(0.5)
    assert prover.prove((5.0, 5.0, 0.0), [(15.0, 5.0, 0.0)], []) is None
    answer = MotionAnswerer(MapWorkspace(None, None, grid), seed=1).answer(query(body), 0.5)
    assert answer.how == "failed" and not answer.result.proven


def test_a_closed_gap_is_proven_in_milliseconds_and_ompl_agrees() -> None:
    grid = corridor(12)
    door = Obstacle("d0", DOOR, (10.0, 5.0, 0.0))  # stands in the opening
    workspace = MapWorkspace(None, None, grid)
    answer = MotionAnswerer(workspace, seed=1).answer(query(obstacles=[door]), 5.0)
    assert answer.how == PROOF and answer.result.proven
    assert answer.seconds < 1.0  # generous: milliseconds on any machine
    assert [o.name for o in answer.result.proof.omega] == ["d0"]
    checker = make_checker(workspace, CAR, [door])
    searched = plan(query(obstacles=[door]), checker, time_limit=2.0, seed=3)
    assert not searched.solved


def test_a_separation_names_the_obstacle_of_its_own_query() -> None:
    """Two movables of one shape at one pose: the second query's proof must name its own
    obstacle (a cached placement once answered with the first one's name, and the
    refinement then lost its obstacle: proven "impossible" even with the way clear)."""
    workspace = MapWorkspace(None, None, corridor(12))
    answerer = MotionAnswerer(workspace, seed=1)
    for name in ("d0", "d1"):
        door = Obstacle(name, DOOR, (10.0, 5.0, 0.0))
        answer = answerer.answer(query(obstacles=[door]), 5.0)
        assert answer.how == PROOF
        assert [o.name for o in answer.result.proof.omega] == [name]


@pytest.mark.slow
def test_proven_queries_are_never_solved_by_a_long_search() -> None:
    rng = np.random.default_rng(5)
    tried = 0
    while tried < 40:
        grid = random_rooms(rng)
        workspace = MapWorkspace(None, None, grid)
        doors = [Obstacle(f"d{k}", DOOR, random_pose(rng, grid)) for k in range(3)]
        prover = DiscProver(grid, ROBOT)
        a, b = random_pose(rng, grid), random_pose(rng, grid)
        checker = make_checker(workspace, Geometry(footprint=ROBOT, motion=SE2), doors)
        if prover.prove(a, [b], doors) is None or not checker.is_free(a) \
                or not checker.is_free(b):
            continue
        tried += 1
        result = plan(MotionQuery("r1", Geometry(footprint=ROBOT, motion=SE2), a, (b,),
                                  tuple(doors)), checker, time_limit=5.0, seed=tried)
        assert not result.solved, (a, b)


def test_explanation_from_a_proof_covers_the_start_component() -> None:
    grid = corridor(12)
    door = Obstacle("d0", DOOR, (10.0, 5.0, 0.0))
    far = Obstacle("d1", DOOR, (3.0, 8.0, 0.0))  # in the room, blocks nothing
    workspace = MapWorkspace(None, None, grid)
    q = query(obstacles=[door, far])
    result = MotionAnswerer(workspace).answer(q, 1.0).result
    candidates = {"s": (5.0, 5.0, 0.0), "g": (15.0, 5.0, 0.0), "left": (2.0, 2.0, 1.0),
                  "right": (18.0, 8.0, 0.0), "wall": (10.0, 9.0, 0.0)}
    found = explain(result, q, candidates, "all")
    assert found.omega == {"d0"}
    assert found.sigma == {"g", "right", "wall"}  # the pose inside the wall too
    assert found.starts == {"s", "left"}
    target_only = explain(result, q, candidates, "obstacles")
    assert target_only.sigma == {"g"} and target_only.starts == {"s"}


def test_proven_failures_are_final_and_paths_are_reused_across_placements() -> None:
    grid = corridor(12)
    workspace = MapWorkspace(None, None, grid)
    answerer = MotionAnswerer(workspace, seed=2)
    closed = Obstacle("d0", DOOR, (10.0, 5.0, 0.0))
    first = answerer.answer(query(obstacles=[closed]), 0.5)
    assert first.how == PROOF
    assert answerer.answer(query(obstacles=[closed]), 8.0).how == CACHE  # any limit
    opened = Obstacle("d0", DOOR, (10.0, 0.5, 0.0))  # moved out of the way, below
    fresh = answerer.answer(query(obstacles=[opened]), 2.0)
    assert fresh.how == FIXED and fresh.result.solved  # the fixed map's path is clear
    elsewhere = Obstacle("d0", DOOR, (10.0, 9.6, 0.0))  # another pose out of the way
    again = answerer.answer(query(obstacles=[elsewhere]), 2.0)
    assert again.how == REUSE and again.result.path == fresh.result.path
    counts = answerer.stats.counts
    assert counts == {PROOF: 1, CACHE: 1, FIXED: 1, REUSE: 1}


def test_proofs_off_is_the_search_only() -> None:
    grid = corridor(12)
    closed = Obstacle("d0", DOOR, (10.0, 5.0, 0.0))
    answerer = MotionAnswerer(MapWorkspace(None, None, grid), proofs=False)
    answer = answerer.answer(query(obstacles=[closed]), 0.3)
    assert answer.how == "failed" and not answer.result.proven
    assert answerer.stats.proof_attempts == 0


def test_more_obstacles_than_mask_bits_stay_sound() -> None:
    """70 obstacles: past the 62nd they share one bit, which only widens the free space;
    every proof still holds in the exact disc space."""
    rng = np.random.default_rng(8)
    grid = random_rooms(rng, rows=80, cols=100)
    prover = DiscProver(grid, ROBOT)
    small = Geometry(footprint=box(0.5, 0.5))
    stones = [Obstacle(f"o{k:02d}", small, random_pose(rng, grid)) for k in range(70)]
    space = exact_disc_space(grid, prover.radius, stones)
    proven = 0
    for _ in range(200):
        a, b = random_pose(rng, grid), random_pose(rng, grid)
        separation = prover.prove(a, [b], stones)
        if separation is not None:
            proven += 1
            assert not same_part(space, a, b)
            assert not same_part(exact_disc_space(grid, prover.radius, separation.omega), a, b)
    assert proven > 20
