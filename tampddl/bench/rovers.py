"""Rovers (the paper's sections 5 and 7, Figure 2c): IPC's Rover domain with motion
(domains/rovers.pddl), n_d ∈ {2, 4, 6, 8, 10} rovers, each in a column of its own with a door
between it and its sample (soil in even columns, rock in odd ones: n/2 of each); n_c ∈ 0..4
objectives around each sample, each to be sent in high resolution: 25 instances per dimension.

Built as the paper's original code builds it (fbk-pso/tampest, benchmarks/rover/problem.py):
one store and one camera (colour and high resolution) per rover, each rover equipped for its
column's sample and for imaging; the camera's calibration targets are its column's
objectives, each visible from every image waypoint of the column; visibility links start and
sample, each image waypoint with both, and start and sample towards the lander's waypoint in
the corridor. A door opens by its own motion, no rover involved.

Rovers are 10 × 10 m (Reeds-Shepp, turning radius 2 m), doors 20 × 2 m sliding (SE(2)).
Column i starts at x = PITCH·i: the original code placed rovers and doors 112.25 m apart, but
its maps have the columns 109.6 m apart (so on the larger maps its poses drift into walls and
door 9 misses its gap); we draw the columns at 109.6 m and put the original's poses of column
0 (rover at (20, 120), door closed at (56.16, 52), open at (76.16, 52), sample at (56.16, 20),
image waypoints at ±10 m around it) in every column at that pitch.

`rovers-simple` (domains/rovers-simple.pddl) is a simplified example, not the paper's: no
stores, cameras, visibility or lander, a rover opens its door at a button (25, 65), and rock
or soil is drawn from the seed.
"""

from __future__ import annotations

import math
import random
from collections.abc import Callable

import numpy as np

from tampddl.bench import draw, world3d
from tampddl.bench.instance import Instance, Pose, pose_lines

PITCH = 109.6
HEIGHT = 180.0
SEPARATOR = (0.1, 5.2)             # a column's wall, from its x offset
ROVERS = (2, 4, 6, 8, 10)
GRIDS = {"paper": [(n, c) for n in ROVERS for c in range(5)], "small": [(2, 0), (2, 1), (2, 4), (4, 1)]}
SAMPLE = (56.16, 20)                                     # column frame
IMAGE_OFFSETS = ((-10, 10), (-10, -10), (10, 10), (10, -10))  # image waypoints, from the sample
TYPES = """types:
  door:                                                          # 20 x 2 m, slides
    footprint: [[-10, -1], [10, -1], [10, 1], [-10, 1]]
    motion: {model: se2}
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
# quarter about z to lie along x as the 2D doors do). The published data files have no 3D
# poses for Rovers, and the original code's own (mirrored columns, rovers at the outer side of
# their rooms) do not follow its meshes' layout: ours are the 2D ones placed the same way as
# the walls, at z = 0.
SCALE_3D = 0.3347
BOTTOM_3D = -30.08            # where y = 0 of the 2D map goes
WALL_Z = BOUNDS_Z = (-3.75, 3.75)
ROBOT_BOX, DOOR_BOX = (2.0, 2.0, 2.0), (0.5, 7.0, 6.0)
DOOR_KINDS = ("c", "o")       # door configurations: closed, open
TYPES_3D = """types:
  door: {mesh: door.stl, motion: {model: se3}}        # 0.5 x 7 x 6 m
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
    """Column i's poses: the rover's start s, the button b (the simplified example's only),
    the sample p, the door closed c and open o, and the image waypoints v around the sample
    (at ±10 m in x and y, in the original code's order)."""
    x = PITCH * i
    sample = (SAMPLE[0] + x, SAMPLE[1])
    poses = {f"s{i}": (20 + x, 120, 0), f"b{i}": (25 + x, 65, 0), f"p{i}": (*sample, 0),
             f"c{i}": (56.16 + x, 52, 0), f"o{i}": (76.16 + x, 52, 0)}
    for k, (dx, dy) in enumerate(IMAGE_OFFSETS):
        poses[f"v{i}-{k}"] = (sample[0] + dx, sample[1] + dy, 0)
    return {name: (round(px, 2), py, yaw) for name, (px, py, yaw) in poses.items()}


def lander_pose(rovers: int) -> Pose:
    """The original code's lander waypoint, in the corridor above the columns (at its own
    112.25 m pitch: it is in no column, so that pitch puts it nowhere wrong)."""
    return (round(rovers * 112.25 / 2, 3), 158.7, 0)


def kind(i: int) -> str:
    """Even columns hold a soil sample, odd ones a rock sample (n/2 of each)."""
    return "soil" if i % 2 == 0 else "rock"


def visible_pairs(i: int, objectives: int) -> list[tuple[str, str]]:
    """The original code's visibility in column i: start and sample both ways, each image
    waypoint with both, and start and sample towards the lander (one way)."""
    start, sample = f"s{i}", f"p{i}"
    pairs = [(start, sample), (sample, start)]
    for k in range(objectives):
        image = f"v{i}-{k}"
        pairs += [(start, image), (image, start), (sample, image), (image, sample)]
    return pairs + [(start, "l"), (sample, "l")]


def ipc_objects(rovers: int, objectives: int) -> str:
    cols = range(rovers)
    images = [f"v{i}-{k}" for i in cols for k in range(objectives)]
    lines = [f"{' '.join(f'r{i}' for i in cols)} - rover",
             f"{' '.join(f'd{i}' for i in cols)} - door",
             f"{' '.join(f'store{i}' for i in cols)} - store",
             f"{' '.join(f'cam{i}' for i in cols)} - camera",
             "colour high_res low_res - mode  general - lander",
             f"{' '.join(f's{i} p{i}' for i in cols)} {' '.join(images)} l - waypoint",
             f"{' '.join(f'c{i} o{i}' for i in cols)} - door-conf"]
    if objectives:
        lines.append(f"{' '.join(f'obj{v[1:]}' for v in images)} - objective")
    return "\n            ".join(lines)


def ipc_column_init(i: int, rovers: int, objectives: int) -> list[str]:
    """Column i's rover, store, camera, door, sample and objectives; every rover may
    traverse every visible pair (the original's navigate asks only visibility: the walls,
    not the task, keep each rover in its column)."""
    r, s, cam = f"r{i}", f"store{i}", f"cam{i}"
    init = [f"(= (at {r}) s{i}) (available {r}) (store_of {s} {r}) (empty {s})",
            f"(equipped_for_{kind(i)}_analysis {r}) (equipped_for_imaging {r}) "
            f"(on_board {cam} {r}) (supports {cam} colour) (supports {cam} high_res)",
            f"(at_{kind(i)}_sample p{i}) (= (door-pose d{i}) c{i}) "
            f"(= (closed-pose d{i}) c{i}) (= (open-pose d{i}) o{i})"]
    for x, y in visible_pairs(i, objectives):
        init.append(f"(visible {x} {y}) "
                    + " ".join(f"(can_traverse r{k} {x} {y})" for k in range(rovers)))
    for k in range(objectives):
        init.append(f"(calibration_target {cam} obj{i}-{k}) "
                    + " ".join(f"(visible_from obj{i}-{k} v{i}-{j})" for j in range(objectives)))
    return init


def ipc_problem(name: str, rovers: int, objectives: int) -> str:
    cols = range(rovers)
    init = ["(at_lander general l) (channel_free general)"]
    for i in cols:
        init += ipc_column_init(i, rovers, objectives)
    goal = [f"(communicated_{kind(i)}_data p{i})" for i in cols]
    goal += [f"(communicated_image_data obj{i}-{k} high_res)" for i in cols
             for k in range(objectives)]
    return (f"(define (problem {name}) (:domain rovers)\n  (:map \"{name}.yaml\")\n"
            f"  (:objects {ipc_objects(rovers, objectives)})\n  (:init "
            + "\n         ".join(init) + ")\n"
            f"  (:goal (and {' '.join(goal)})))\n")


def instance(rovers: int, objectives: int, seed: int, dim: str = "2d") -> Instance:
    """IPC's Rovers as the original setup builds it (nothing is random: `seed` is unused)."""
    name = f"rovers{'3d' if dim == '3d' else ''}-{rovers}-{objectives}"
    poses: dict[str, Pose] = {}
    for i in range(rovers):
        poses |= {n: p for n, p in column_poses(i).items() if n[0] in "spco"
                  or (n[0] == "v" and int(n.split("-")[1]) < objectives)}
    poses["l"] = lander_pose(rovers)
    return Instance(name, "rovers", map_stem(rovers, dim), ipc_problem(name, rovers, objectives),
                    manifest(rovers, poses, dim), {"rovers": rovers, "objectives": objectives})


def map_stem(rovers: int, dim: str) -> str:
    return f"rovers{'3d' if dim == '3d' else ''}-{rovers}"


def manifest(rovers: int, poses: dict[str, Pose], dim: str) -> str:
    stem = map_stem(rovers, dim)
    if dim == "3d":
        return ("version: 1\n" + world_3d(rovers).workspace_yaml(stem) + TYPES_3D
                + "configurations:\n"
                + "\n".join(world3d.pose3_lines(poses_3d(rovers, poses))) + "\n")
    return (f"version: 1\nworkspace:\n  map: {stem}.map.yaml\n" + TYPES
            + "configurations:\n" + "\n".join(pose_lines(poses)) + "\n")


def simple_instance(rovers: int, objectives: int, seed: int, dim: str = "2d") -> Instance:
    """The simplified example (rovers-simple.pddl): each rover opens its door at a button;
    whether a sample is rock or soil is drawn from the seed."""
    rng = random.Random(f"rovers-{seed}-{rovers}-{objectives}")
    kinds = [rng.choice(("rock", "soil")) for _ in range(rovers)]
    name = f"rovers-simple{'3d' if dim == '3d' else ''}-{rovers}-{objectives}"
    cols = range(rovers)
    views = [f"v{i}-{k}" for i in cols for k in range(objectives)]
    objects = (f"{' '.join(f'r{i}' for i in cols)} - rover {' '.join(f'd{i}' for i in cols)} - door"
               f"\n            {' '.join(f'x{i}' for i in cols)} - sample"
               + (f" {' '.join(f'j{v[1:]}' for v in views)} - objective" if views else "")
               + f"\n            {' '.join(f's{i} b{i} p{i}' for i in cols)} {' '.join(views)} "
               f"- rover-conf {' '.join(f'c{i} o{i}' for i in cols)} - door-conf")
    init = []
    for i in cols:
        init += [f"(= (pose r{i}) s{i}) (empty r{i}) ({kinds[i]} x{i}) (= (sample-at x{i}) p{i})",
                 f"(= (door-pose d{i}) c{i}) (= (open-pose d{i}) o{i}) (= (button d{i}) b{i})"]
    init += [f"(= (objective-at j{v[1:]}) {v})" for v in views]
    goal = [f"(sent-analysis x{i})" for i in cols] + [f"(sent-image j{v[1:]})" for v in views]
    problem = (f"(define (problem {name}) (:domain rovers-simple)\n  (:map \"{name}.yaml\")\n"
               f"  (:objects {objects})\n  (:init " + "\n         ".join(init) + ")\n"
               f"  (:goal (and {' '.join(goal)})))\n")
    poses: dict[str, Pose] = {}
    for i in cols:
        poses |= {n: p for n, p in column_poses(i).items()
                  if not n.startswith("v") or n in views}
    return Instance(name, "rovers-simple", map_stem(rovers, dim), problem,
                    manifest(rovers, poses, dim),
                    {"rovers": rovers, "objectives": objectives, "kinds": " ".join(kinds)})


def generate(grid_name: str, seed: int, dim: str = "2d",
             build: Callable[..., Instance] = instance) -> list[tuple[Instance, object]]:
    maps: dict[int, object] = {}
    make = world_3d if dim == "3d" else walls
    return [(build(n, c, seed, dim), maps.setdefault(n, make(n)))
            for n, c in GRIDS[grid_name]]


def generate_simple(grid_name: str, seed: int, dim: str = "2d") -> list[tuple[Instance, object]]:
    return generate(grid_name, seed, dim, simple_instance)
