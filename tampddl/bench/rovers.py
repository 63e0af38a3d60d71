"""Rovers (the paper's sections 5 and 7, Figure 2c): n_d ∈ {2, 4, 6, 8, 10} rovers, each in a
column of its own with a door between it and its rock or soil sample; n_c ∈ 0..4 objectives
around each sample to photograph: 25 instances in 2D.

Rovers are 10 × 10 m (Reeds-Shepp, turning radius 2 m), doors 20 × 2 m. Column i starts at
x = PITCH·i: the original code placed rovers and doors 112.25 m apart, but its maps have the
columns 109.6 m apart (so on the larger maps its poses drift into walls and door 9 misses its
gap); we draw the columns at 109.6 m and put the paper's poses of column 0 (rover at (20, 120),
door closed at (56.16, 52), open at (76.16, 52)) in every column at that pitch. Sample,
objective and button poses are not in the published data: ours are below. Whether a sample
is rock or soil is drawn from the seed.
"""

from __future__ import annotations

import math
import random

import numpy as np

from tampddl.bench import draw, world3d
from tampddl.bench.instance import Instance, Pose, pose_lines

PITCH = 109.6
HEIGHT = 180.0
SEPARATOR = (0.1, 5.2)             # a column's wall, from its x offset
ROVERS = (2, 4, 6, 8, 10)
GRIDS = {"paper": [(n, c) for n in ROVERS for c in range(5)], "small": [(2, 0), (2, 1), (2, 4), (4, 1)]}
OBJECTIVES = ((25, 15), (90, 15), (25, 32), (90, 32))   # around the sample, column frame
TYPES = """types:
  door: {footprint: [[-10, -1], [10, -1], [10, 1], [-10, 1]]}     # 20 x 2 m
  rover:
    footprint: [[-5, -5], [5, -5], [5, 5], [-5, 5]]              # 10 x 10 m
    motion: {model: reeds-shepp, turning_radius: 2.0}
"""


def wall_rects(rovers: int) -> list[tuple[float, float, float, float]]:
    """Columns side by side under one corridor; each column a room above a sample room."""
    width = PITCH * rovers + SEPARATOR[1]
    rects = [(0, 175.2, width, HEIGHT), (0, 0.2, width, 4.7)]       # top, bottom
    for k in range(rovers + 1):
        x = PITCH * k
        rects.append((x + SEPARATOR[0], 0.2, x + SEPARATOR[1], HEIGHT if k == rovers else 140.7))
    for i in range(rovers):
        x = PITCH * i
        rects += [(x + 9.5, 135.2, x + 105.5, 140.7),               # the room's ceiling
                  (x + SEPARATOR[1], 42.2, x + 46.3, 47.7),         # the wall with the door
                  (x + 68.9, 42.2, x + PITCH + SEPARATOR[0], 47.7)]
    return rects


def walls(rovers: int) -> np.ndarray:
    grid = draw.new_grid(PITCH * rovers + SEPARATOR[1], HEIGHT)
    for rect in wall_rects(rovers):
        draw.fill(grid, draw.Box(*rect), True)
    return grid


# 3D (the published 3D worlds: these maps at about 0.3347 m per metre, centred on the origin,
# walls 7.5 m tall around z = 0, a 2 m cube rover, 0.5 x 7 x 6 m doors long along y, turned a
# quarter about z to lie along x as the 2D doors do). The published data has no 3D poses for
# Rovers: ours are the 2D ones placed the same way as the walls, at z = 0.
SCALE_3D = 0.3347
BOTTOM_3D = -30.08            # where y = 0 of the 2D map goes
WALL_Z = BOUNDS_Z = (-3.75, 3.75)
ROBOT_BOX, DOOR_BOX = (2.0, 2.0, 2.0), (0.5, 7.0, 6.0)
DOOR_KINDS = ("c", "o")       # door configurations: closed, open
TYPES_3D = """types:
  door: {mesh: door.stl}                               # 0.5 x 7 x 6 m
  rover: {mesh: robot.stl, motion: {model: se3}}       # a 2 m cube
"""


def placement_3d(rovers: int) -> world3d.Placement:
    width = PITCH * rovers + SEPARATOR[1] - SEPARATOR[0]
    return world3d.Placement(SCALE_3D, (-SCALE_3D * (SEPARATOR[0] + width / 2), BOTTOM_3D))


def poses_3d(rovers: int, poses: dict[str, Pose]) -> dict[str, world3d.Pose3]:
    place = placement_3d(rovers)
    return {name: world3d.yaw_pose(*place.point(x, y), 0.0,
                                   math.pi / 2 if name[0] in DOOR_KINDS else 0.0)
            for name, (x, y, _) in poses.items()}


def world_3d(rovers: int) -> world3d.World3D:
    place = placement_3d(rovers)
    doors = {}
    for i in range(rovers):
        column = poses_3d(rovers, column_poses(i))
        doors[f"d{i}"] = tuple(_axis_angle(column[f"{k}{i}"]) for k in DOOR_KINDS)
    return world3d.door_world([place.rect(r) for r in wall_rects(rovers)], doors, DOOR_BOX,
                              WALL_Z, BOUNDS_Z, ROBOT_BOX)


def _axis_angle(pose: world3d.Pose3) -> tuple[float, ...]:
    x, y, z, _, _, qz, qw = pose
    return (x, y, z, 0, 0, 1, 2 * math.atan2(qz, qw))


def column_poses(i: int) -> dict[str, Pose]:
    x = PITCH * i
    poses = {f"s{i}": (20 + x, 120, 0), f"b{i}": (25 + x, 65, 0), f"p{i}": (57.6 + x, 23, 0),
             f"c{i}": (56.16 + x, 52, 0), f"o{i}": (76.16 + x, 52, 0)}
    for k, (ox, oy) in enumerate(OBJECTIVES):
        poses[f"v{i}-{k}"] = (ox + x, oy, 0)
    return {name: (round(px, 2), py, yaw) for name, (px, py, yaw) in poses.items()}


def instance(rovers: int, objectives: int, seed: int, dim: str = "2d") -> Instance:
    three = dim == "3d"
    rng = random.Random(f"rovers-{seed}-{rovers}-{objectives}")
    kinds = [rng.choice(("rock", "soil")) for _ in range(rovers)]
    name = f"rovers{'3d' if three else ''}-{rovers}-{objectives}"
    cols = range(rovers)
    views = [f"v{i}-{k}" for i in cols for k in range(objectives)]
    objects = (f"{' '.join(f'r{i}' for i in cols)} - rover {' '.join(f'd{i}' for i in cols)} - door"
               f"\n            {' '.join(f'x{i}' for i in cols)} - sample"
               + (f" {' '.join(f'j{v[1:]}' for v in views)} - objective" if views else "")
               + 
               f"\n            {' '.join(f's{i} b{i} p{i}' for i in cols)} {' '.join(views)} "
               f"- rover-conf {' '.join(f'c{i} o{i}' for i in cols)} - door-conf")
    init = []
    for i in cols:
        init += [f"(= (pose r{i}) s{i}) (empty r{i}) ({kinds[i]} x{i}) (= (sample-at x{i}) p{i})",
                 f"(= (door-pose d{i}) c{i}) (= (open-pose d{i}) o{i}) (= (button d{i}) b{i})"]
    init += [f"(= (objective-at j{v[1:]}) {v})" for v in views]
    goal = [f"(sent-analysis x{i})" for i in cols] + [f"(sent-image j{v[1:]})" for v in views]
    problem = (f"(define (problem {name}) (:domain rovers)\n  (:map \"{name}.yaml\")\n"
               f"  (:objects {objects})\n  (:init " + "\n         ".join(init) + ")\n"
               f"  (:goal (and {' '.join(goal)})))\n")
    poses: dict[str, Pose] = {}
    for i in cols:
        poses |= {n: p for n, p in column_poses(i).items()
                  if not n.startswith("v") or n in views}
    if three:
        stem = f"rovers3d-{rovers}"
        manifest = ("version: 1\n" + world_3d(rovers).workspace_yaml(stem) + TYPES_3D
                    + "configurations:\n"
                    + "\n".join(world3d.pose3_lines(poses_3d(rovers, poses))) + "\n")
    else:
        stem = f"rovers-{rovers}"
        manifest = (f"version: 1\nworkspace:\n  map: {stem}.map.yaml\n" + TYPES
                    + "configurations:\n" + "\n".join(pose_lines(poses)) + "\n")
    return Instance(name, "rovers", stem, problem, manifest,
                    {"rovers": rovers, "objectives": objectives, "kinds": " ".join(kinds)})


def generate(grid_name: str, seed: int, dim: str = "2d") -> list[tuple[Instance, object]]:
    maps: dict[int, object] = {}
    make = world_3d if dim == "3d" else walls
    return [(instance(n, c, seed, dim), maps.setdefault(n, make(n)))
            for n, c in GRIDS[grid_name]]
