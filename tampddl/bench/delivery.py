"""Delivery (the paper's sections 5 and 7, Figure 2b): the Maze's corridors above an
unloading area (a 236.2 × 200 m map); a 10 × 10 m robot with capacity n_l ∈ 1..4 collects
n_r red and n_g green parcels (at t1..t8, where the Maze's targets were) and delivers them in
two rows, red in front (spots q5..q8, reached from u1..u4) and green behind (q9..q12, reached
from u5..u8); d_r and d_g of them start on their rows; n_d doors are closed.

Choices the published setup leaves open (docs/benchmarks.md): parcels have no geometry, but a
parcel on front spot q_k stands where the robot must be (u_k) to reach the back spot behind it,
so that configuration is blocked while it is there (the paper's non-monotonicity: a parcel in
the way is moved and brought back); the capacity is a numeric test (load < capacity); and
`move` avoids the doors, which the original code never passed to it as obstacles. Poses are
the paper's. Parcel setups (n_r, n_g, d_r, d_g) are the 50 of the published grid's rule:
(n_r, n_g) ∈ {(0, k), (k, 0), (k, k)} for k = 1..4 and (1, 1) once, d ≤ min(3, n - 1).
"""

from __future__ import annotations

import random

import numpy as np

from tampddl.bench import draw, world3d
from tampddl.bench.instance import Instance, Pose, pose_lines
from tampddl.bench.maze import TYPES, TYPES_3D

SIZE = (236.2, 200.0)
WALLS = (
    (23.0, 175.5, 235.5, 181.0), (0.5, 0.0, 5.5, 178.0), (70.0, 127.5, 75.0, 175.5),
    (138.5, 153.5, 143.5, 175.5), (230.5, 0.0, 235.5, 175.5), (24.5, 151.0, 50.0, 156.0),
    (94.5, 151.0, 121.0, 156.0), (161.5, 151.0, 213.0, 156.0), (24.5, 127.5, 30.0, 151.0),
    (115.5, 127.5, 121.0, 151.0), (161.5, 130.0, 167.0, 151.0), (184.0, 103.5, 189.5, 151.0),
    (30.0, 127.5, 69.5, 133.0), (75.0, 127.5, 97.0, 132.5), (121.0, 127.5, 143.5, 132.5),
    (207.5, 127.5, 230.5, 132.5), (45.5, 106.5, 51.0, 127.5), (92.0, 105.5, 97.0, 127.5),
    (207.5, 106.5, 213.0, 127.5), (138.0, 103.5, 143.5, 127.5), (69.5, 105.5, 92.0, 110.5),
    (5.5, 103.5, 27.0, 109.0), (143.5, 103.5, 184.0, 109.0), (115.5, 83.5, 121.0, 106.0),
    (69.5, 83.2, 75.0, 105.5), (161.5, 83.2, 167.0, 103.5), (27.0, 83.2, 69.5, 88.5),
    (121.0, 83.2, 161.5, 88.5), (92.0, 58.5, 97.0, 86.0), (187.0, 80.5, 230.5, 86.0),
    (138.5, 58.5, 144.0, 83.0), (5.5, 58.5, 92.0, 64.0), (97.0, 58.5, 138.5, 64.0),
    (144.0, 58.5, 213.0, 64.0), (5.5, 0.0, 230.5, 5.0),
)
DOORS: dict[str, tuple[Pose, Pose]] = {    # name: (closed, open)
    "d0": ((60, 158.5, 0), (40, 158.5, 0)), "d1": ((53, 98, 1.57), (53, 118, 1.57)),
    "d2": ((15, 82, 0), (35, 82, 0)), "d3": ((99, 96, 1.57), (99, 76, 1.57)),
    "d4": ((123, 117, 1.57), (123, 98, 1.57)), "d5": ((128.5, 158.5, 0), (112, 158.5, 0)),
    "d6": ((221, 158.5, 0), (205, 158.5, 0)), "d7": ((152, 135, 0), (132, 135, 0)),
    "d8": ((214.5, 96, 1.57), (214.5, 116, 1.57)), "d9": ((175, 79, 0), (195, 79, 0)),
}
PICKUPS: dict[str, Pose] = {     # robot configuration c_k serves parcel spot t_k
    "c1": (40, 142.5, 0), "c2": (80, 120, 0), "c3": (53, 74, 0), "c4": (125, 74, 0),
    "c5": (152, 97, 0), "c6": (115, 168, 0), "c7": (175, 142.5, 0), "c8": (221, 120, 0),
}
COLUMNS = (93.1, 108.1, 128.1, 143.1)
UNLOADS: dict[str, Pose] = {f"u{k + 1}": (x, 45, 0) for k, x in enumerate(COLUMNS)} | {
    f"u{k + 5}": (x, 30, 0) for k, x in enumerate(COLUMNS)}   # u5..u8 stand on q5..q8
START: Pose = (13, 190, 0)
SPOTS = [f"t{k}" for k in range(1, 9)] + [f"q{k}" for k in range(5, 13)]  # parcels' places
SETUPS = sorted({(nr, ng, dr, dg)
                 for nr, ng in [(0, k) for k in range(1, 5)] + [(k, 0) for k in range(1, 5)]
                 + [(k, k) for k in range(1, 5)]
                 for dr in range(min(3, max(0, nr - 1)) + 1)
                 for dg in range(min(3, max(0, ng - 1)) + 1)})
DOOR_COUNTS = (1, 2, 4, 6, 8, 10)
GRIDS = {"paper": [(n, s, c) for n in DOOR_COUNTS for s in SETUPS for c in range(1, 5)],
         "small": [(1, (1, 0, 0, 0), 1), (1, (0, 2, 0, 1), 2), (1, (1, 1, 0, 0), 2),
                   (2, (2, 2, 1, 0), 4)]}


# 3D (the published 3D world: this layout at 0.3185 m per metre, walls 7.5 m tall around
# z = 0, a 2 m cube robot and 0.5 x 7 x 6 m doors; only seven doors, d0..d6, and the
# published 3D poses, axis-angle).
PLACEMENT_3D = world3d.Placement(0.3185, (-37.53, -31.75))
WALL_Z = BOUNDS_Z = (-3.75, 3.75)
ROBOT_BOX, DOOR_BOX = (2.0, 2.0, 2.0), (0.5, 7.0, 6.0)
DOORS_3D: dict[str, tuple[tuple[float, ...], tuple[float, ...]]] = {   # (closed, open)
    "d0": ((-19.0, 15.0, 0, 0, 0, 1, 1.57), (-24.0, 15.0, 0, 0, 0, 1, 1.57)),
    "d1": ((-20, 0.5, 0, 0, 0, 0, 0), (-20, 4.0, 0, 0, 0, 0, 0)),
    "d2": ((-31, -3, 0, 0, 0, 1, 1.57), (-25, -3, 0, 0, 0, 1, 1.57)),
    "d3": ((-6, -2, 0, 0, 0, 0, 0), (-6, -7, 0, 0, 0, 0, 0)),
    "d4": ((2, 5, 0, 0, 0, 0, 0), (2, 0.5, 0, 0, 0, 0, 0)),
    "d5": ((32, 19, 0, 0, 0, 1, 1.57), (26, 19, 0, 0, 0, 1, 1.57)),
    "d6": ((31, 0.5, 0, 0, 0, 0, 0), (31, 5, 0, 0, 0, 0, 0)),
}
ROBOT_CONFS_3D: dict[str, tuple[float, float]] = {    # (x, y); z = 0, no rotation
    "c0": (-33.0, 25.0), "c1": (-20.0, 13.0), "c2": (-24, -9.0), "c3": (-4.0, -3.0),
    "c4": (-4.0, 21.0), "c5": (5.0, 13.0), "c6": (16.0, 21.0), "c7": (26.0, 5.0),
    "c8": (19.0, -3.0), "u1": (-8.0, -18.0), "u2": (-4.0, -18.0), "u3": (4.0, -18.0),
    "u4": (8.0, -18.0), "u5": (-8.0, -22.0), "u6": (-4.0, -22.0), "u7": (4.0, -22.0),
    "u8": (8.0, -22.0),
}
TOP_3D = 1.5  # the start c0 (y = 25) is above the top wall's edge: room for the robot there
DOOR_COUNTS_3D = (1, 2, 4, 6)
GRIDS_3D = {"paper": [(n, s, c) for n in DOOR_COUNTS_3D for s in SETUPS for c in range(1, 5)],
            "small": GRIDS["small"]}


def walls() -> np.ndarray:
    grid = draw.new_grid(*SIZE)
    for box in WALLS:
        draw.fill(grid, draw.Box(*box), True)
    return grid


def placement(setup: tuple[int, int, int, int], rng: random.Random) -> dict[str, str]:
    """Parcel -> its starting spot: d_r red on q5..q8, d_g green on q9..q12, the rest on
    t1..t8."""
    nr, ng, dr, dg = setup
    pickups = rng.sample([f"t{k}" for k in range(1, 9)], nr + ng - dr - dg)
    front, back = rng.sample([f"q{k}" for k in range(5, 9)], dr), \
        rng.sample([f"q{k}" for k in range(9, 13)], dg)
    reds = front + pickups[:nr - dr]
    greens = back + pickups[nr - dr:]
    return {f"red{i}": s for i, s in enumerate(reds)} | {f"green{i}": s for i, s in
                                                        enumerate(greens)}


def static_facts(parcels: dict[str, str]) -> list[str]:
    facts = [f"(serves c{k} t{k}) (standalone t{k}) (parking t{k})" for k in range(1, 9)]
    facts += [f"(serves u{k} q{k + 4})" for k in range(1, 9)]
    facts += [f"(covers q{k} u{k})" for k in range(5, 9)]
    facts += [f"(standalone q{k})" for k in range(9, 13)]
    for parcel in parcels:
        row = range(5, 9) if parcel.startswith("red") else range(9, 13)
        facts.append(" ".join(f"(fits {parcel} q{k})" for k in row))
    return facts


def draw_choices(doors: int, setup: tuple[int, int, int, int], capacity: int, seed: int,
                 dim: str = "2d") -> tuple[list[str], dict[str, str]]:
    """The closed doors and each parcel's starting spot of one instance, from the seed."""
    three = dim == "3d"
    rng = random.Random(f"delivery{'3d' if three else ''}-{seed}-{doors}-{setup}-{capacity}")
    closed = sorted(rng.sample(sorted(DOORS_3D if three else DOORS), doors),
                    key=lambda d: int(d[1:]))
    return closed, placement(setup, rng)


def door_facts(closed: list[str]) -> list[str]:
    return [f"(= (door-pose {d}) {d}-closed) (= (open-pose {d}) {d}-open)" for d in closed]


def parcel_facts(parcels: dict[str, str]) -> list[str]:
    """Where the parcels are, which spots are clear and blocked, and the static facts."""
    taken = set(parcels.values())
    init = [f"(at {p} {s})" + (" (delivered " + p + ")" if s.startswith("q") else "")
            for p, s in parcels.items()]
    # in the parcels' order: a set's order changes with the process's hash seed
    init += [f"(blocked u{s[1:]})" for s in parcels.values() if s in {"q5", "q6", "q7", "q8"}]
    init += [" ".join(f"(clear {s})" for s in SPOTS if s not in taken)]
    return init + static_facts(parcels)


def instance(doors: int, setup: tuple[int, int, int, int], capacity: int,
             seed: int, dim: str = "2d") -> Instance:
    three = dim == "3d"
    closed, parcels = draw_choices(doors, setup, capacity, seed, dim)
    name = f"delivery{'3d' if three else ''}-{doors}-{''.join(map(str, setup))}-{capacity}"
    init = [f"(= (pose r1) c0) (= (carried r1) 0) (= (capacity r1) {capacity})"]
    init += door_facts(closed) + parcel_facts(parcels)
    confs = ["c0", *PICKUPS, *UNLOADS]
    problem = (f"(define (problem {name}) (:domain delivery)\n  (:map \"{name}.yaml\")\n"
               f"  (:objects r1 - robot {' '.join(closed)} - door {' '.join(parcels)} - parcel"
               f"\n            {' '.join(SPOTS)} - spot\n            {' '.join(confs)} - robot-conf"
               f" {' '.join(f'{d}-closed {d}-open' for d in closed)} - door-conf)\n"
               "  (:init " + "\n         ".join(init) + ")\n"
               f"  (:goal (and {' '.join(f'(delivered {p})' for p in parcels)})))\n")
    manifest = manifest_3d(closed) if three else manifest_2d(closed)
    return Instance(name, "delivery", "delivery3d" if three else "delivery", problem, manifest,
                    {"doors": doors, "setup": ",".join(map(str, setup)), "capacity": capacity,
                     "closed": " ".join(closed), "parcels": " ".join(f"{p}@{s}" for p, s in
                                                                      parcels.items())})


def door_poses(closed: list[str]) -> dict[str, Pose]:
    """The closed and open pose of each closed door (2D)."""
    return {f"{d}-{state}": DOORS[d][i] for d in closed
            for i, state in enumerate(("closed", "open"))}


def manifest_2d(closed: list[str]) -> str:
    poses = {"c0": START} | PICKUPS | UNLOADS | door_poses(closed)
    return ("version: 1\nworkspace:\n  map: delivery.map.yaml\n" + TYPES
            + "configurations:\n" + "\n".join(pose_lines(poses)) + "\n")


def world_3d() -> world3d.World3D:
    return world3d.door_world([PLACEMENT_3D.rect(w) for w in WALLS], DOORS_3D, DOOR_BOX,
                              WALL_Z, BOUNDS_Z, ROBOT_BOX, TOP_3D)


def manifest_3d(closed: list[str]) -> str:
    poses = {c: world3d.yaw_pose(x, y, 0.0, 0.0) for c, (x, y) in ROBOT_CONFS_3D.items()}
    for d in closed:
        poses |= {f"{d}-closed": world3d.axis_angle_pose(*DOORS_3D[d][0]),
                  f"{d}-open": world3d.axis_angle_pose(*DOORS_3D[d][1])}
    return ("version: 1\n" + world_3d().workspace_yaml("delivery3d")
            + TYPES_3D.replace("0.5 x 6.15 x 2 m", "0.5 x 7 x 6 m")
            + "configurations:\n" + "\n".join(world3d.pose3_lines(poses)) + "\n")


def generate(grid_name: str, seed: int, dim: str = "2d") -> list[tuple[Instance, object]]:
    if dim == "3d":
        world = world_3d()
        return [(instance(n, s, c, seed, dim), world) for n, s, c in GRIDS_3D[grid_name]]
    grid = walls()
    return [(instance(n, s, c, seed), grid) for n, s, c in GRIDS[grid_name]]
