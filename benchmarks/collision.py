"""2D collision checks per second: the grid checker against shapely, in one run.

Draws a maze-like map like the paper's Maze benchmark (230 x 155 m at 0.1 m per cell,
20 m corridors, 5 m walls, openings closed by 20 x 2 m doors), samples random poses of the
Maze robot (a 10 x 10 m square) with a fixed seed, and times on the same poses, first with the
walls alone (the target: the single-pose check at least 20x the baseline), then with doors:

- the baseline: the footprint as a shapely polygon, ``intersects`` against the obstacle
  polygons traced from the same cells and against each door (how the paper's code checks);
- the same with prepared polygons (a stronger shapely baseline, for context);
- ``GridChecker.check`` and ``is_free``, one pose per call (how OMPL calls a checker);
- ``GridChecker.check_batch`` on all poses at once;
- ``GridChecker.check_exact`` (no slack), one pose per call.

It also counts disagreements with the exact baseline: missed collisions (must be 0) and the
poses the fast check calls colliding that are free (its conservativeness).
Each timing is the best of --repeat interleaved rounds.
Usage: python benchmarks/collision.py [--poses N] [--seed S] [--doors D] [--repeat R]
       [--tolerance CELLS] [--phases P]
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from typing import Any, Callable, Sequence

import numpy as np

from tampddl.manifest.model import Geometry
from tampddl.manifest.rosmap import OCCUPIED, OccupancyGrid
from tampddl.motion.collision2d import GridChecker, ShapelyChecker
from tampddl.motion.types import CollisionReport, Obstacle, Pose

sys.path.insert(0, str(__import__("pathlib").Path(__file__).parent))  # benchmarks/ siblings
from planning import median_planning_times  # noqa: E402

RESOLUTION = 0.1  # m per cell, as the paper's Maze map
CELL = 25.0  # m between wall centres: 20 m corridors (the paper's robot is 10 x 10 m)
WALL = 5.0  # m, as thick as the paper's
MAZE_COLS, MAZE_ROWS = 9, 6  # 230 x 155 m, about the paper's 236 x 160 m
ROBOT = ((-5.0, -5.0), (5.0, -5.0), (5.0, 5.0), (-5.0, 5.0))
OPENING = CELL - WALL
DOOR = ((-1.0, -OPENING / 2), (1.0, -OPENING / 2), (1.0, OPENING / 2), (-1.0, OPENING / 2))


# -- the map ---------------------------------------------------------------------------


def maze_cells(seed: int) -> tuple[np.ndarray, list[tuple[float, float, float]]]:
    """A maze (depth-first, plus a few loops) as nav_msgs cell values [row_from_bottom, col],
    and the poses (x, y, yaw) of the openings between maze cells, where doors may go."""
    rng = np.random.default_rng(seed)
    k, w = round(CELL / RESOLUTION), round(WALL / RESOLUTION)
    cells = np.full((MAZE_ROWS * k + w, MAZE_COLS * k + w), OCCUPIED, dtype=np.int8)
    for r in range(MAZE_ROWS):
        for c in range(MAZE_COLS):
            cells[r * k + w : (r + 1) * k, c * k + w : (c + 1) * k] = 0
    openings: list[tuple[float, float, float]] = []
    for (r, c), (r2, c2) in _maze_edges(rng):
        if r == r2:  # east-west neighbours: open the wall x = (c2 * k) cells
            x = max(c, c2) * k
            cells[r * k + w : (r + 1) * k, x : x + w] = 0
            openings.append(((x + w / 2) * RESOLUTION, (r + 0.5) * CELL + WALL / 2, 0.0))
        else:
            y = max(r, r2) * k
            cells[y : y + w, c * k + w : (c + 1) * k] = 0
            openings.append(((c + 0.5) * CELL + WALL / 2, (y + w / 2) * RESOLUTION, math.pi / 2))
    return cells, openings


def _maze_edges(rng: np.random.Generator) -> list[tuple[tuple[int, int], tuple[int, int]]]:
    seen, stack, edges = {(0, 0)}, [(0, 0)], []
    while stack:
        r, c = stack[-1]
        nexts = [
            (r + dr, c + dc)
            for dr, dc in ((1, 0), (-1, 0), (0, 1), (0, -1))
            if 0 <= r + dr < MAZE_ROWS and 0 <= c + dc < MAZE_COLS and (r + dr, c + dc) not in seen
        ]
        if not nexts:
            stack.pop()
            continue
        step = nexts[rng.integers(len(nexts))]
        seen.add(step)
        edges.append(((r, c), step))
        stack.append(step)
    for _ in range(MAZE_ROWS * MAZE_COLS // 8):  # a few loops, as in a real floor plan
        r, c = int(rng.integers(MAZE_ROWS - 1)), int(rng.integers(MAZE_COLS - 1))
        edges.append(((r, c), (r + 1, c) if rng.random() < 0.5 else (r, c + 1)))
    return edges


def doors(openings: Sequence[tuple[float, float, float]], count: int, seed: int) -> list[Obstacle]:
    rng = np.random.default_rng(seed + 1)
    chosen = rng.choice(len(openings), size=min(count, len(openings)), replace=False)
    geometry = Geometry(footprint=DOOR)
    return [Obstacle(f"d{i}", geometry, openings[j]) for i, j in enumerate(sorted(chosen))]


def random_poses(grid: OccupancyGrid, n: int, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    (x0, y0), (x1, y1) = grid.bounds
    return np.column_stack(
        [rng.uniform(x0, x1, n), rng.uniform(y0, y1, n), rng.uniform(-math.pi, math.pi, n)]
    )


# -- timing ----------------------------------------------------------------------------

Timed = Callable[[], tuple[int, list]]


def single(function: Callable[[Pose], CollisionReport | bool], poses: list[Pose]) -> Timed:
    return lambda: (len(poses), [function(p) for p in poses])


def best_rates(runs: dict[str, Timed], repeat: int) -> tuple[dict[str, float], dict[str, list]]:
    """Checks per second of each run, the best of ``repeat`` rounds (interleaved, so a busy
    moment of the machine hurts every checker alike), and each run's answers."""
    rates = {name: 0.0 for name in runs}
    answers: dict[str, list] = {}
    for _ in range(repeat):
        for name, run in runs.items():
            start = time.perf_counter()
            count, answers[name] = run()
            rates[name] = max(rates[name], count / (time.perf_counter() - start))
    return rates, answers


def scenario(
    title: str, grid: OccupancyGrid, obstacles: list[Obstacle], poses: np.ndarray, args: Any
) -> float:
    """Time every checker on the same poses; returns the single-pose ratio of check."""
    pose_list = [tuple(map(float, p)) for p in poses]
    print(f"\n== {title}")
    start = time.perf_counter()
    baseline = ShapelyChecker(grid, ROBOT, obstacles)
    prepared = ShapelyChecker(grid, ROBOT, obstacles, prepared=True, walls=baseline.walls.copy())
    traced = time.perf_counter() - start
    vertices = sum(len(p.exterior.coords) + sum(len(i.coords) for i in p.interiors)
                   for p in baseline.walls)
    print(f"shapely setup: {len(baseline.walls)} traced polygons, {vertices} vertices, "
          f"{traced:.2f} s")
    start = time.perf_counter()
    options = {k: v for k, v in (("tolerance", args.tolerance), ("phases", args.phases)) if v}
    fast = GridChecker(grid, ROBOT, obstacles, **options)
    built = time.perf_counter() - start
    start = time.perf_counter()
    fast.prepare()  # every heading bin and phase, so timings exclude first-use builds
    warm = time.perf_counter() - start
    print(f"grid setup: {built:.2f} s (distance field and layers, cached per map); "
          f"{fast.tables.count} footprint tables ({fast.tables.bins} heading bins x "
          f"{fast.tables.phases}^2 phases) built in {warm:.2f} s; slack {fast.slack * 100:.1f} cm")

    runs: dict[str, Timed] = {
        "shapely intersects (baseline, paper)": single(baseline.check, pose_list),
        "shapely intersects, prepared": single(prepared.check, pose_list),
        "GridChecker.check (single pose)": single(fast.check, pose_list),
        "GridChecker.is_free (single pose)": single(fast.is_free, pose_list),
        "GridChecker.check_batch (all poses)": lambda: (len(poses), [fast.check_batch(poses)]),
        "GridChecker.check_exact (single pose)": single(fast.check_exact, pose_list),
    }
    rates, answers = best_rates(runs, args.repeat)
    answers["GridChecker.check_batch (all poses)"] = answers[
        "GridChecker.check_batch (all poses)"][0].reports()  # arrays to reports, untimed
    base_rate = rates["shapely intersects (baseline, paper)"]
    print(f"{'checker':<42}{'checks/s':>12}{'vs baseline':>13}")
    for name, rate in rates.items():
        print(f"{name:<42}{rate:>12,.0f}{rate / base_rate:>12.1f}x")
    agreement(*(answers[name] for name in runs if "is_free" not in name))
    return rates["GridChecker.check (single pose)"] / base_rate


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--poses", type=int, default=20000)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--doors", type=int, default=10)
    parser.add_argument("--repeat", type=int, default=3, help="rounds; the best one counts")
    parser.add_argument("--tolerance", type=float, default=None, help="GridChecker tolerance")
    parser.add_argument("--phases", type=int, default=None, help="GridChecker phases")
    args = parser.parse_args()

    cells, openings = maze_cells(args.seed)
    grid = OccupancyGrid(RESOLUTION, (0.0, 0.0, 0.0), cells)
    poses = random_poses(grid, args.poses, args.seed)
    (x0, y0), (x1, y1) = grid.bounds
    print(f"map {x1 - x0:.0f} x {y1 - y0:.0f} m, {grid.cols} x {grid.rows} cells of "
          f"{RESOLUTION} m, {grid.occupied.mean():.1%} blocked; robot 10 x 10 m; "
          f"{len(poses)} random poses (seed {args.seed}); best of {args.repeat} rounds")
    walls = scenario("walls only: the obstacle polygons traced from the map", grid, [], poses, args)
    obstacles = doors(openings, args.doors, args.seed)
    scenario(f"walls and {len(obstacles)} doors (20 x 2 m) at closed poses", grid, obstacles,
             poses, args)
    print(f"\nsingle-pose check vs the shapely baseline, walls only: {walls:.1f}x (target 20x)")
    print("\nmedian planning time of fixed Doors and Maze queries:")
    median_planning_times()
    return 0


def agreement(
    base: list[CollisionReport],
    prep: list[CollisionReport],
    checked: list[CollisionReport],
    batch: list[CollisionReport],
    exact: list[CollisionReport],
) -> None:
    n = len(base)
    missed = sum(
        (b.fixed and not c.fixed) or not b.obstacles <= c.obstacles for b, c in zip(base, checked)
    )
    stricter = sum(b.free and not c.free for b, c in zip(base, checked))
    free = sum(b.free for b in base)
    print(f"baseline: {free} of {n} poses free ({free / n:.1%})", end="; ")
    print(f"GridChecker.check: {missed} missed collisions; {stricter} free poses called "
          f"colliding ({stricter / n:.2%} of all poses, {stricter / max(1, free):.2%} of the free)")
    print(f"equal answers on the {n} poses: check_batch and check {_same(checked, batch)}, "
          f"check_exact and baseline {_same(base, exact)}, prepared and baseline "
          f"{_same(base, prep)}")


def _same(a: list[CollisionReport], b: list[CollisionReport]) -> int:
    return sum(x == y for x, y in zip(a, b))


if __name__ == "__main__":
    sys.exit(main())
