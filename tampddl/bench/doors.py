"""Doors (the paper's sections 5 and 7): n_d ∈ {1, 2, 4, 6, 8, 10} doors × extra robot
configurations (reachable at the start, unreachable at the start) ∈ {(0, 0), (10, 0), (0, 10),
(5, 5)}: 24 instances.

Rooms side by side on a (30 + 10(n-1)) × 30 m map at 0.1 m, door i closed at (16.3 + 10i, 15),
open at (16.3 + 10i, 21), its button at (12.2 + 10i, 15), start (3, 26), goal
(26 + 10(n-1), 26), as in the paper; doors slide into pockets (`draw.draw_pocket_door`). The
extra configurations are drawn from the seed: the reachable ones in the first room, the
unreachable ones in the rooms behind the doors, each clear of any wall by CLEARANCE.
"""

from __future__ import annotations

import math
import random
from pathlib import Path

import numpy as np

from tampddl.bench import draw
from tampddl.bench.instance import Instance, Pose, pose_lines

DOORS = (1, 2, 4, 6, 8, 10)
EXTRAS = ((0, 0), (10, 0), (0, 10), (5, 5))
GRIDS = {"paper": [(n, r, u) for n in DOORS for r, u in EXTRAS],
         "small": [(1, 0, 0), (1, 5, 5), (2, 0, 0), (2, 10, 0)]}
ROBOT = ((-1, -0.5), (1, -0.5), (1, 0.5), (-1, 0.5))
CLEARANCE = 0.6  # metres between an extra configuration's footprint and any wall


def walls(doors: int) -> np.ndarray:
    return draw.doors_walls([draw.doors_door(i) for i in range(doors)])


def extra_poses(grid: np.ndarray, doors: int, reachable: int, unreachable: int,
                seed: int) -> dict[str, Pose]:
    """`reachable` poses in room 0 and `unreachable` ones behind the doors, away from the
    door slots and pockets."""
    rng = random.Random(seed * 1000 + doors * 100 + reachable * 10 + unreachable)
    height = grid.shape[0] * draw.RES

    def sample(x_low: float, x_high: float) -> Pose:
        while True:
            pose = (round(rng.uniform(x_low, x_high), 2), round(rng.uniform(2, height - 2), 2),
                    round(rng.uniform(-math.pi, math.pi), 4))
            near_a_door = any(abs(pose[0] - (16.3 + 10 * i)) < 2.5 for i in range(doors))
            if not near_a_door and clear(grid, pose):
                return pose

    poses = {f"e{k}": sample(1.5, 15.0) for k in range(reachable)}
    for k in range(unreachable):
        room = rng.randrange(doors)
        poses[f"u{k}"] = sample(17.0 + 10 * room, 26.0 + 10 * room)
    return poses


def clear(grid: np.ndarray, pose: Pose) -> bool:
    """The robot's footprint grown by CLEARANCE touches no wall pixel."""
    x, y, yaw = pose
    c, s = math.cos(yaw), math.sin(yaw)
    corners = [(x + c * px - s * py, y + s * px + c * py) for px, py in ROBOT]
    reach = math.hypot(1, 0.5) + CLEARANCE
    rows, cols = grid.shape
    for row in range(max(0, int((rows * 0.1 - y - reach) / 0.1)),
                     min(rows, int((rows * 0.1 - y + reach) / 0.1) + 1)):
        for col in range(max(0, int((x - reach) / 0.1)), min(cols, int((x + reach) / 0.1) + 1)):
            if grid[row, col] and _near(corners, (col + 0.5) * 0.1,
                                        rows * 0.1 - (row + 0.5) * 0.1):
                return False
    return 0 < x - reach and x + reach < cols * 0.1 and 0 < y - reach and y + reach < rows * 0.1


def _near(corners, px: float, py: float) -> bool:
    """A pixel centre within CLEARANCE + half a pixel diagonal of the footprint."""
    from shapely import Point, Polygon

    return Polygon(corners).distance(Point(px, py)) < CLEARANCE + 0.0708


def instance(doors: int, reachable: int, unreachable: int, seed: int,
             grid: np.ndarray) -> Instance:
    extra = extra_poses(grid, doors, reachable, unreachable, seed)
    name = f"doors-{doors}-{reachable}-{unreachable}"
    confs = " ".join(f"c{i} o{i}" for i in range(doors))
    buttons = " ".join(f"b{i}" for i in range(doors))
    init = " ".join(f"(= (door-pose d{i}) c{i}) (= (open-pose d{i}) o{i}) (= (button d{i}) b{i})"
                    for i in range(doors))
    visits = " ".join(f"(visited {n})" for n in extra)
    problem = f"""(define (problem {name}) (:domain doors)
  (:map "{name}.yaml")
  (:objects r1 - robot {' '.join(f'd{i}' for i in range(doors))} - door
            s g {buttons} {' '.join(extra)} - robot-conf {confs} - door-conf)
  (:init (= (pose r1) s) {init})
  (:goal (and (visited g) {visits})))
"""
    poses: dict[str, Pose] = {"s": (3, 26, -1.5708), "g": (26 + 10 * (doors - 1), 26, 1.5708)}
    for i in range(doors):
        poses |= {f"b{i}": (round(12.2 + 10 * i, 1), 15, -1.5708),
                  f"c{i}": (round(16.3 + 10 * i, 1), 15, 0),
                  f"o{i}": (round(16.3 + 10 * i, 1), 21, 0)}
    manifest = f"""version: 1
workspace:
  map: doors-{doors}.map.yaml
types:
  door: {{footprint: [[-0.5, -3], [0.5, -3], [0.5, 3], [-0.5, 3]]}}
objects:
  r1:
    footprint: [[-1, -0.5], [1, -0.5], [1, 0.5], [-1, 0.5]]
    motion: {{model: reeds-shepp, turning_radius: 2.0}}
configurations:
""" + "\n".join(pose_lines(poses | extra)) + "\n"
    return Instance(name, "doors", f"doors-{doors}", problem, manifest,
                    {"doors": doors, "reachable": reachable, "unreachable": unreachable})


def generate(grid_name: str, seed: int) -> list[tuple[Instance, np.ndarray]]:
    """The grid's instances, each with the wall grid of its map."""
    maps: dict[int, np.ndarray] = {}
    out = []
    for doors, reachable, unreachable in GRIDS[grid_name]:
        grid = maps.setdefault(doors, walls(doors))
        out.append((instance(doors, reachable, unreachable, seed, grid), grid))
    return out


def write_instance(folder: Path, doors: int, reachable: int = 0, unreachable: int = 0,
                   seed: int = 0) -> tuple[Path, Path]:
    """One instance with its map in `folder` (what benchmarks/motion_proofs.py uses)."""
    from tampddl.bench.instance import write_instance as write

    folder.mkdir(parents=True, exist_ok=True)
    grid = walls(doors)
    draw.write_map(grid, folder, f"doors-{doors}")
    return write(folder, instance(doors, reachable, unreachable, seed, grid))
