"""Timed Doors and timed Delivery (not in the paper: the paper's maps with durative actions and
several robots that move at once).

Timed Doors: n_d ∈ {1, 2} doors × n_r ∈ {1, 2, 3} robots, 6 instances; nothing is random.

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

Timed Delivery (`timed-delivery`, tampddl/bench/domains/timed-delivery.pddl): 2 parcel setups
× n_r ∈ {1, 2, 3} robots, 6 instances. The map, walls, doors, pick-up and unloading poses,
spots and rows are those of tampddl/bench/delivery.py; each instance is the setup's sequential
instance with one closed door and capacity 1 (`delivery-1-SETUP-1`: the same closed door and
parcels from the same seed), the one robot replaced by n_r. Robot k (from 1) starts 12(k - 1) m
east of the paper's start (13, 190), so the 10 x 10 m bodies stand 2 m apart in the top
corridor; every robot is the paper's (reeds-shepp, turning radius 2 m) with a top speed of
1 m/s, and each door slides at 1 m/s. `move` and the door's `open` last their paths' time;
load, load-covering, park and unload last DELIVERY_STEP_TIME seconds, the robot standing still.
The capacity stays numeric (`carried` < `capacity`, each robot its own): Tamer and Kairos both
take numeric fluents in temporal problems. Tamer finds no first plan here (not in 60 s on the
1-robot instance, with the capacity or without it: the numbers are not the cause), so
benchmarks/temporal.py solves timed Delivery with Kairos. A robot does one thing at a time
(`idle`). A configuration is `occupied` from the moment a robot
sets off for it until it has left, which with several robots keeps two from heading for one
place and a parcel from being put down where a robot stands (the sequential domain's one robot
needs only to keep off it itself).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from tampddl.bench import delivery, doors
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


DELIVERY_SETUPS = ((1, 1, 0, 0), (3, 0, 0, 0))  # (n_r, n_g, d_r, d_g) of the published rule
DELIVERY_GRIDS = {"paper": [(s, r) for s in DELIVERY_SETUPS for r in (1, 2, 3)],
                  "small": [((1, 1, 0, 0), 1), ((1, 1, 0, 0), 2)]}
DELIVERY_SPACING = 12.0    # metres between neighbouring robots' centres (bodies 10 m wide)
DELIVERY_STEP_TIME = 1     # seconds of each load, park and unload
DELIVERY_DOORS, DELIVERY_CAPACITY = 1, 1


def delivery_starts(robots: int) -> dict[str, Pose]:
    """Start s_k of each robot k (from 1), east of the paper's start along the top corridor."""
    x, y, yaw = delivery.START
    return {f"s{k + 1}": (x + DELIVERY_SPACING * k, y, yaw) for k in range(robots)}


def delivery_problem(name: str, setup: tuple[int, int, int, int], robots: int,
                     seed: int) -> tuple[str, list[str], dict[str, str]]:
    """The problem's text, its closed doors and its parcels' starting spots."""
    closed, parcels = delivery.draw_choices(DELIVERY_DOORS, setup, DELIVERY_CAPACITY, seed)
    rs = [f"r{k}" for k in range(1, robots + 1)]
    init = [f"(= (pose r{k}) s{k}) (occupied s{k}) (idle r{k}) (= (carried r{k}) 0) "
            f"(= (capacity r{k}) {DELIVERY_CAPACITY})" for k in range(1, robots + 1)]
    init += delivery.door_facts(closed) + delivery.parcel_facts(parcels)
    confs = [*delivery_starts(robots), *delivery.PICKUPS, *delivery.UNLOADS]
    text = (f"(define (problem {name}) (:domain timed-delivery)\n  (:map \"{name}.yaml\")\n"
            f"  (:objects {' '.join(rs)} - robot {' '.join(closed)} - door "
            f"{' '.join(parcels)} - parcel\n            {' '.join(delivery.SPOTS)} - spot\n"
            f"            {' '.join(confs)} - robot-conf "
            f"{' '.join(f'{d}-closed {d}-open' for d in closed)} - door-conf)\n"
            "  (:init " + "\n         ".join(init) + ")\n"
            f"  (:goal (and {' '.join(f'(delivered {p})' for p in parcels)})))\n")
    return text, closed, parcels


def delivery_manifest(closed: list[str], robots: int) -> str:
    poses = delivery_starts(robots) | delivery.PICKUPS | delivery.UNLOADS \
        | delivery.door_poses(closed)
    return f"""version: 1
workspace:
  map: delivery.map.yaml
types:
  door:                                   # 15 x 2 m, slides along its long side
    footprint: [[-7.5, -1], [7.5, -1], [7.5, 1], [-7.5, 1]]
    motion: {{model: se2, max_speed: {MAX_SPEED:g}}}
  robot:                                  # 10 x 10 m
    footprint: [[-5, -5], [5, -5], [5, 5], [-5, 5]]
    motion: {{model: reeds-shepp, turning_radius: 2.0, max_speed: {MAX_SPEED:g}}}
configurations:
""" + "\n".join(pose_lines(poses)) + "\n"


def delivery_instance(setup: tuple[int, int, int, int], robots: int, seed: int) -> Instance:
    name = f"timed-delivery-{''.join(map(str, setup))}-{robots}r"
    problem, closed, parcels = delivery_problem(name, setup, robots, seed)
    return Instance(name, "timed-delivery", "delivery", problem,
                    delivery_manifest(closed, robots),
                    {"setup": ",".join(map(str, setup)), "robots": robots,
                     "closed": " ".join(closed),
                     "parcels": " ".join(f"{p}@{s}" for p, s in parcels.items())})


def generate_delivery(grid_name: str, seed: int) -> list[tuple[Instance, np.ndarray]]:
    """The grid's instances, all on the one Delivery map; the seed draws the closed door and
    the parcels' spots as it does for the sequential Delivery."""
    grid = delivery.walls()
    return [(delivery_instance(s, r, seed), grid) for s, r in DELIVERY_GRIDS[grid_name]]


def write_delivery_instance(folder: Path, setup: tuple[int, int, int, int], robots: int,
                            seed: int = 0) -> tuple[Path, Path]:
    """One instance with its map in `folder`: domain.pddl and the problem's path."""
    from tampddl.bench import draw
    from tampddl.bench.instance import write_instance as write

    folder.mkdir(parents=True, exist_ok=True)
    draw.write_map(delivery.walls(), folder, "delivery")
    return write(folder, delivery_instance(setup, robots, seed))
