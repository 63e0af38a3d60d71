"""Fetch (not in the paper; issue: carrying and navigation among movable obstacles): a robot
carries n_b boxes, one at a time, from the first of n_r rooms to the last, through doorways
0.8 m wide that a box passes only carried lengthwise; a chair stands in each of the first n_c
doorways and must be carried out of the way first. Grid: n_b ∈ {1..4} × n_r ∈ {2, 3, 4} ×
n_c ∈ {0 .. min(2, n_r - 1)} (32 instances); nothing is random.

Rooms are 6 × 6 m side by side (walls 0.2 m, 0.1 m per pixel), doorway i at x = 6(i + 1),
y 2.6 .. 3.4. Box j rests at (3.1, 5 - j) in room 0 and must go to (6(n_r - 1) + 3.6, 5 - j);
the robot picks or puts it down standing 1.25 m behind it (the collision checker is
conservative by about half a pixel, so every gap is 0.25 m). Chair i stands in doorway i, is
picked from 0.9 m before it and put down at (6i + 3.9, 1) in the room before it. The domain
is examples/fetch/domain.pddl.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from tampddl.bench import draw
from tampddl.bench.instance import Instance, Pose, pose_lines

ROOM = 6.0
WALL = 0.2
DOORWAY = (2.6, 3.4)      # y range of every doorway
REACH = 1.25              # from the robot's centre to a box it picks or puts down (0.25 m gap)
CHAIR_REACH = 0.9         # from the robot's centre to a chair it picks (0.25 m gap)
GRID_FULL = [(b, r, c) for b in (1, 2, 3, 4) for r in (2, 3, 4) for c in range(min(2, r - 1) + 1)]
GRIDS = {"paper": GRID_FULL,  # fetch is not in the paper: "paper" is its full grid
         "small": [(1, 2, 0), (1, 2, 1), (2, 2, 0), (2, 3, 1)]}
MANIFEST_TYPES = """types:
  box:
    footprint: [[-0.6, -0.15], [0.6, -0.15], [0.6, 0.15], [-0.6, 0.15]]
    grasp: [0.95, 0, 0]
  chair:
    footprint: [[-0.25, -0.25], [0.25, -0.25], [0.25, 0.25], [-0.25, 0.25]]
    grasp: [0.65, 0, 0]
objects:
  r1:
    footprint: [[-0.25, -0.25], [0.25, -0.25], [0.25, -0.05], [0.4, -0.05], [0.4, 0.05],
                [0.25, 0.05], [0.25, 0.25], [-0.25, 0.25]]
    motion: {model: se2}
"""


def walls(rooms: int) -> np.ndarray:
    """n_r rooms in a row, one doorway in each wall between them."""
    grid = draw.new_grid(ROOM * rooms, ROOM)
    draw.draw_border(grid, WALL / 2)
    for i in range(1, rooms):
        x = ROOM * i
        draw.fill(grid, draw.Box(x - WALL / 2, 0, x + WALL / 2, DOORWAY[0]), True)
        draw.fill(grid, draw.Box(x - WALL / 2, DOORWAY[1], x + WALL / 2, ROOM), True)
    return grid


def poses(boxes: int, rooms: int, chairs: int) -> dict[str, Pose]:
    found: dict[str, Pose] = {"s": (1.0, 1.0, 0)}
    last = ROOM * (rooms - 1)
    for j in range(boxes):
        y = 5.0 - j
        found |= {f"kp{j}": (3.1 - REACH, y, 0), f"p{j}": (3.1, y, 0),
                  f"kd{j}": (last + 3.6 - REACH, y, 0), f"d{j}": (last + 3.6, y, 0)}
    for i in range(chairs):
        x = ROOM * (i + 1)
        found |= {f"kc{i}": (x - CHAIR_REACH, 3.0, 0), f"c{i}": (x, 3.0, 0),
                  f"kcd{i}": (ROOM * i + 3.0, 1.0, 0), f"cd{i}": (ROOM * i + 3.0 + CHAIR_REACH, 1.0, 0)}
    return found


def instance(boxes: int, rooms: int, chairs: int) -> Instance:
    name = f"fetch-{boxes}b-{rooms}r-{chairs}c"
    robot_confs = ["s", *[f"kp{j} kd{j}" for j in range(boxes)],
                   *[f"kc{i} kcd{i}" for i in range(chairs)]]
    box_confs = [*[f"p{j} d{j}" for j in range(boxes)], *[f"c{i} cd{i}" for i in range(chairs)]]
    chair_objects = f" {' '.join(f'h{i}' for i in range(chairs))} - chair" if chairs else ""
    init = ["(= (pose r1) s)", "(hand-empty r1)"]
    for j in range(boxes):
        init += [f"(= (box-pose b{j}) p{j})", f"(reaches kp{j} p{j})", f"(reaches kd{j} d{j})"]
    for i in range(chairs):
        init += [f"(= (box-pose h{i}) c{i})", f"(reaches kc{i} c{i})", f"(reaches kcd{i} cd{i})"]
    goal = " ".join(f"(= (box-pose b{j}) d{j})" for j in range(boxes))
    problem = f"""(define (problem {name}) (:domain fetch)
  (:map "{name}.yaml")
  (:objects r1 - robot {' '.join(f'b{j}' for j in range(boxes))} - box{chair_objects}
            {' '.join(robot_confs)} - robot-conf {' '.join(box_confs)} - box-conf)
  (:init {' '.join(init)})
  (:goal (and {goal})))
"""
    manifest = (f"version: 1\nworkspace:\n  map: fetch-{rooms}.map.yaml\n" + MANIFEST_TYPES
                + "configurations:\n" + "\n".join(pose_lines(poses(boxes, rooms, chairs)))
                + "\n")
    return Instance(name, "fetch", f"fetch-{rooms}", problem, manifest,
                    {"boxes": boxes, "rooms": rooms, "chairs": chairs})


def generate(grid_name: str, seed: int) -> list[tuple[Instance, np.ndarray]]:
    """The grid's instances, each with the wall grid of its map (the seed is unused: the
    layout is fixed by the three sizes)."""
    maps: dict[int, np.ndarray] = {}
    return [(instance(b, r, c), maps.setdefault(r, walls(r))) for b, r, c in GRIDS[grid_name]]


def write_instance(folder: Path, boxes: int, rooms: int, chairs: int) -> tuple[Path, Path]:
    """One instance with its map in `folder`: domain.pddl and the problem's path."""
    from tampddl.bench.instance import write_instance as write

    folder.mkdir(parents=True, exist_ok=True)
    draw.write_map(walls(rooms), folder, f"fetch-{rooms}")
    return write(folder, instance(boxes, rooms, chairs))
