"""Maze (the paper's sections 5 and 7, Figure 2a): a 10 × 10 m robot enters a 236.2 × 160.4 m
maze at the top left (c0) and leaves it at the bottom right (c10), visiting n_c inspection
targets among c1..c9 on the way; n_d of the ten 15 × 2 m sliding doors are closed, and opening
one is a motion of the door itself (the domain's `open` carries a path constraint for it).

The walls are drawn from the rectangles below (metres, y up), which follow the paper's map:
5.5 m thick walls on corridors about 17-20 m wide. Door and robot poses are the paper's. Grid:
n_d ∈ 1..10 closed doors × n_c ∈ 0..9 targets (100 instances; the published data has no
target list for n_c = 10). Which doors are closed and which targets are visited is drawn from
the seed, as the paper draws them at random.
"""

from __future__ import annotations

import random

import numpy as np

from tampddl.bench import draw, world3d
from tampddl.bench.instance import Instance, Pose, pose_lines

SIZE = (236.2, 160.4)          # metres
WALLS = (                      # (x0, y0, x1, y1)
    (23.0, 135.9, 235.5, 141.4), (0.0, 18.9, 5.5, 138.4), (69.5, 87.9, 75.0, 135.9),
    (138.0, 113.9, 143.5, 135.9), (230.5, 21.4, 235.5, 135.9), (24.0, 110.9, 49.5, 116.4),
    (94.5, 110.9, 121.0, 116.4), (161.5, 110.9, 212.5, 116.4), (24.0, 87.9, 29.5, 110.9),
    (115.5, 87.9, 121.0, 110.9), (161.0, 90.4, 166.5, 110.9), (184.0, 63.9, 189.5, 110.9),
    (29.5, 87.9, 69.5, 92.9), (75.0, 87.9, 97.0, 92.9), (121.0, 87.9, 143.5, 92.9),
    (207.5, 87.9, 230.5, 92.9), (45.0, 66.4, 51.0, 87.9), (91.5, 65.4, 97.0, 87.9),
    (138.0, 63.9, 143.5, 87.9), (207.5, 66.4, 213.0, 87.9), (69.0, 65.4, 91.5, 70.9),
    (5.5, 63.9, 26.5, 69.4), (143.5, 63.9, 184.0, 69.4), (115.5, 43.4, 121.0, 66.4),
    (69.0, 43.4, 74.5, 65.4), (161.5, 43.4, 167.0, 63.9), (27.0, 43.4, 69.0, 48.9),
    (121.0, 43.4, 161.5, 48.9), (186.5, 40.9, 230.5, 46.4), (91.5, 18.9, 97.0, 45.9),
    (138.5, 18.9, 144.0, 43.4), (5.5, 18.9, 91.5, 23.9), (97.0, 18.9, 138.5, 23.9),
    (144.0, 18.9, 212.5, 23.9),
)
DOORS: dict[str, tuple[Pose, Pose]] = {    # name: (closed, open)
    "d0": ((60, 118.5, 0), (40, 118.5, 0)), "d1": ((53, 58, 1.57), (53, 78, 1.57)),
    "d2": ((15, 42, 0), (35, 42, 0)), "d3": ((99, 56, 1.57), (99, 36, 1.57)),
    "d4": ((123, 77, 1.57), (123, 58, 1.57)), "d5": ((128.5, 118.5, 0), (112, 118.5, 0)),
    "d6": ((221, 118.5, 0), (205, 118.5, 0)), "d7": ((152, 95, 0), (132, 95, 0)),
    "d8": ((214.5, 56, 1.57), (214.5, 76, 1.57)), "d9": ((175, 39, 0), (195, 39, 0)),
}
ROBOT_CONFS: dict[str, Pose] = {
    "c0": (13, 150, 0), "c1": (40, 102.5, 0), "c2": (80, 80, 0), "c3": (53, 34, 0),
    "c4": (125, 34, 0), "c5": (152, 57, 0), "c6": (115, 128, 0), "c7": (175, 102.5, 0),
    "c8": (221, 128, 0), "c9": (221, 80, 0), "c10": (221, 10, 0),
}
TARGETS = [f"c{i}" for i in range(1, 10)]
GRIDS = {"paper": [(d, c) for d in range(1, 11) for c in range(0, 10)],
         "small": [(1, 0), (1, 1), (2, 1), (3, 2)]}
TYPES = """types:
  door:                                   # 15 x 2 m, slides along its long side
    footprint: [[-7.5, -1], [7.5, -1], [7.5, 1], [-7.5, 1]]
    motion: {model: se2}
objects:
  r1:                                     # 10 x 10 m
    footprint: [[-5, -5], [5, -5], [5, 5], [-5, 5]]
    motion: {model: reeds-shepp, turning_radius: 2.0}
"""


# 3D (the published 3D world: this layout at 0.3177 m per metre, centred on the origin, walls
# 2 m tall from z = -1; a 2 m cube robot and 0.5 x 6.15 x 2 m doors, long along y, at z = 0).
PLACEMENT_3D = world3d.Placement(0.3177, (-37.41, -25.56))
WALL_Z = (-1.0, 1.0)
BOUNDS_Z = (-1.0, 2.9)  # floor at the walls; below 3 m so a 2 m cube cannot pass over them
ROBOT_BOX, DOOR_BOX = (2.0, 2.0, 2.0), (0.5, 6.15, 2.0)
DOORS_3D: dict[str, tuple[tuple[float, ...], tuple[float, ...]]] = {   # published, axis-angle
    "d0": ((-18.75, 9.375, 0, 0, 0, 1, 1.57), (-24.375, 9.375, 0, 0, 0, 1, 1.57)),
    "d1": ((-21, -6.7485, 0, 0, 0, 0, 0), (-21, -1.685, 0, 0, 0, 0, 0)),
    "d2": ((-32.25, -12.187, 0, 0, 0, 1, 1.57), (-26.25, -12.187, 0, 0, 0, 1, 1.57)),
    "d3": ((-12.937, -14.437, 0, 0, 0, 0, 0), (-12.937, -9, 0, 0, 0, 0, 0)),
    "d4": ((1.3875, -0.9375, 0, 0, 0, 0, 0), (1.3875, -6.975, 0, 0, 0, 0, 0)),
    "d5": ((3.1125, 12, 0, 0, 0, 1, 1.57), (-1.875, 12, 0, 0, 0, 1, 1.57)),
    "d6": ((10.4793, 4.5, 0, 0, 0, 1, 1.57), (5.3625, 4.5, 0, 0, 0, 1, 1.57)),
    "d7": ((32.2976, 12.1875, 0, 0, 0, 1, 1.57), (27.375, 12.1875, 0, 0, 0, 1, 1.57)),
    "d8": ((30.75, -7.5, 0, 0, 0, 0, 0), (30.75, -1.65, 0, 0, 0, 0, 0)),
    "d9": ((18.375, -12.1875, 0, 0, 0, 1, 1.57), (12.75, -12.1875, 0, 0, 0, 1, 1.57)),
}
ROBOT_CONFS_3D: dict[str, tuple[float, float]] = {    # published (x, y); z = 0, no rotation
    "c0": (-33.35, 14.25), "c1": (-25.125, 7.125), "c2": (-12.375, 0), "c3": (-22.5, -14.625),
    "c4": (2.625, -14.625), "c5": (10.425, -7.5), "c6": (-3.375, 14.625), "c7": (18.375, 6.75),
    "c8": (33, 14.625), "c9": (33, -0.375), "c10": (33, -15),
}


def walls() -> np.ndarray:
    grid = draw.new_grid(*SIZE)
    for box in WALLS:
        draw.fill(grid, draw.Box(*box), True)
    return grid


def choose(doors: int, targets: int, seed: int) -> tuple[list[str], list[str]]:
    """Which doors are closed and which targets are visited, from the seed."""
    rng = random.Random(f"maze-{seed}-{doors}-{targets}")
    return (sorted(rng.sample(sorted(DOORS), doors), key=lambda d: int(d[1:])),
            sorted(rng.sample(TARGETS, targets), key=lambda c: int(c[1:])))


def instance(doors: int, targets: int, seed: int, dim: str = "2d") -> Instance:
    closed, visit = choose(doors, targets, seed)
    name = f"maze{'3d' if dim == '3d' else ''}-{doors}-{targets}"
    confs = " ".join(f"{d}-closed {d}-open" for d in closed)
    init = " ".join(f"(= (door-pose {d}) {d}-closed) (= (open-pose {d}) {d}-open)"
                    for d in closed)
    goal = " ".join(f"(visited {c})" for c in visit + ["c10"])
    problem = f"""(define (problem {name}) (:domain maze)
  (:map "{name}.yaml")
  (:objects r1 - robot {' '.join(closed)} - door
            {' '.join(ROBOT_CONFS)} - robot-conf {confs} - door-conf)
  (:init (= (pose r1) c0) {init})
  (:goal (and {goal})))
"""
    manifest = manifest_3d(closed) if dim == "3d" else manifest_2d(closed)
    return Instance(name, "maze", "maze3d" if dim == "3d" else "maze", problem, manifest,
                    {"doors": doors, "targets": targets, "closed": " ".join(closed),
                     "visit": " ".join(visit)})


def manifest_2d(closed: list[str]) -> str:
    poses = dict(ROBOT_CONFS)
    for d in closed:
        poses |= {f"{d}-closed": DOORS[d][0], f"{d}-open": DOORS[d][1]}
    return ("version: 1\nworkspace:\n  map: maze.map.yaml\n" + TYPES + "configurations:\n"
            + "\n".join(pose_lines(poses)) + "\n")


TYPES_3D = """types:
  door: {mesh: door.stl, motion: {model: se3}}     # 0.5 x 6.15 x 2 m
objects:
  r1: {mesh: robot.stl, motion: {model: se3}}      # a 2 m cube
"""


def world_3d() -> world3d.World3D:
    return world3d.door_world([PLACEMENT_3D.rect(w) for w in WALLS], DOORS_3D, DOOR_BOX,
                              WALL_Z, BOUNDS_Z, ROBOT_BOX)


def manifest_3d(closed: list[str]) -> str:
    poses = {c: world3d.yaw_pose(x, y, 0.0, 0.0) for c, (x, y) in ROBOT_CONFS_3D.items()}
    for d in closed:
        poses |= {f"{d}-closed": world3d.axis_angle_pose(*DOORS_3D[d][0]),
                  f"{d}-open": world3d.axis_angle_pose(*DOORS_3D[d][1])}
    return ("version: 1\n" + world_3d().workspace_yaml("maze3d") + TYPES_3D
            + "configurations:\n" + "\n".join(world3d.pose3_lines(poses)) + "\n")


def generate(grid_name: str, seed: int, dim: str = "2d") -> list[tuple[Instance, object]]:
    world = world_3d() if dim == "3d" else walls()
    return [(instance(d, c, seed, dim), world) for d, c in GRIDS[grid_name]]
