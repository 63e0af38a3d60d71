"""Timed Doors (not in the paper: the paper's Doors map with durative actions and several
robots): n_d ∈ {1, 2} doors × n_r ∈ {1, 2, 3} robots, 6 instances; nothing is random.

The map, the doors, their buttons and the first robot's start and goal are those of
tampddl/bench/doors.py: rooms side by side, door i closed at (16.3 + 10i, 15) and open at
(16.3 + 10i, 21), its button at (12.2 + 10i, 15), start (3, 26), goal (26 + 10(n-1), 26).
Robot k (from 1) starts 3(k - 1) m east of that start and parks 3(k - 1) m west of that
goal, facing the same way, so that the 2 x 1 m bodies stand side by side, 2 m apart. Every robot
is the paper's (reeds-shepp, turning radius 2 m) with a top speed of 1 m/s; a move lasts its
path's time at that speed, and avoids every other robot and every door where they stand.

A door opens for good: `open` keeps its robot on the button for OPEN_TIME seconds and
moves the door to its pocket at the end, as the sequential Doors' `open` does. A door that
stays open only while a robot holds its button (`hold` in examples/timed) cannot be used
here: the buttons are in front of the doors, so the last robot through a door would have to
leave the button and find the door shut; no robot could reach the last room, and with one
robot none could ever pass. With `open`, one robot opens a door while the others drive,
and all of them then pass it, each at its own time.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from tampddl.bench import doors
from tampddl.bench.instance import Instance, Pose, pose_lines

GRIDS = {"paper": [(d, r) for d in (1, 2) for r in (1, 2, 3)],  # the whole grid
         "small": [(1, 1), (1, 2)]}
SPACING = 3.0      # metres between neighbouring robots' centres (bodies 1 m wide)
MAX_SPEED = 1.0    # m/s
OPEN_TIME = 2      # seconds a robot stands on a button before its door is open


def robot_poses(n_doors: int, robots: int) -> dict[str, Pose]:
    """Start s_k and goal g_k of each robot k (from 1), beside the paper's s and g."""
    goal_x = 26 + 10 * (n_doors - 1)
    poses: dict[str, Pose] = {}
    for k in range(robots):
        poses[f"s{k + 1}"] = (3 + SPACING * k, 26, -1.5708)
        poses[f"g{k + 1}"] = (goal_x - SPACING * k, 26, 1.5708)
    return poses


def door_poses(n_doors: int) -> dict[str, Pose]:
    """Button, closed and open pose of each door, as in the sequential Doors."""
    poses: dict[str, Pose] = {}
    for i in range(n_doors):
        poses |= {f"b{i}": (round(12.2 + 10 * i, 1), 15, -1.5708),
                  f"c{i}": (round(16.3 + 10 * i, 1), 15, 0),
                  f"o{i}": (round(16.3 + 10 * i, 1), 21, 0)}
    return poses


def problem_text(name: str, n_doors: int, robots: int) -> str:
    rs = range(1, robots + 1)
    ds = range(n_doors)
    init = [f"(= (pose r{k}) s{k})" for k in rs] + [
        f"(= (door-pose d{i}) c{i}) (= (open-pose d{i}) o{i}) (= (button d{i}) b{i})"
        for i in ds]
    goal = " ".join(f"(= (pose r{k}) g{k})" for k in rs)
    robot_confs = " ".join([f"s{k} g{k}" for k in rs] + [f"b{i}" for i in ds])
    return f"""(define (problem {name}) (:domain timed-doors)
  (:map "{name}.yaml")
  (:objects {' '.join(f'r{k}' for k in rs)} - robot {' '.join(f'd{i}' for i in ds)} - door
            {robot_confs} - robot-conf {' '.join(f'c{i} o{i}' for i in ds)} - door-conf)
  (:init {' '.join(init)})
  (:goal (and {goal})))
"""


def manifest_text(n_doors: int, robots: int) -> str:
    poses = robot_poses(n_doors, robots) | door_poses(n_doors)
    return f"""version: 1
workspace:
  map: doors-{n_doors}.map.yaml
types:
  door: {{footprint: [[-0.5, -3], [0.5, -3], [0.5, 3], [-0.5, 3]]}}
  robot:
    footprint: [[-1, -0.5], [1, -0.5], [1, 0.5], [-1, 0.5]]
    motion: {{model: reeds-shepp, turning_radius: 2.0, max_speed: {MAX_SPEED:g}}}
configurations:
""" + "\n".join(pose_lines(poses)) + "\n"


def instance(n_doors: int, robots: int) -> Instance:
    name = f"timed-doors-{n_doors}d-{robots}r"
    return Instance(name, "timed-doors", f"doors-{n_doors}", problem_text(name, n_doors, robots),
                    manifest_text(n_doors, robots), {"doors": n_doors, "robots": robots})


def generate(grid_name: str, seed: int) -> list[tuple[Instance, np.ndarray]]:
    """The grid's instances, each with the wall grid of its map (the seed is unused: the
    layout is fixed by the two sizes)."""
    maps: dict[int, np.ndarray] = {}
    return [(instance(d, r), maps.setdefault(d, doors.walls(d))) for d, r in GRIDS[grid_name]]


def write_instance(folder: Path, n_doors: int, robots: int) -> tuple[Path, Path]:
    """One instance with its map in `folder`: domain.pddl and the problem's path."""
    from tampddl.bench import draw
    from tampddl.bench.instance import write_instance as write

    folder.mkdir(parents=True, exist_ok=True)
    draw.write_map(doors.walls(n_doors), folder, f"doors-{n_doors}")
    return write(folder, instance(n_doors, robots))
