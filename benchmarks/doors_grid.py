"""The paper's Doors grid, drawn by the project itself: n_d ∈ {1, 2, 4, 6, 8, 10} doors ×
extra robot configurations (reachable at the start, unreachable at the start) ∈ {(0, 0),
(10, 0), (0, 10), (5, 5)}: 24 instances.

Maps come from `examples/draw_maps.py` (the same rooms, pocket doors and poses as the
examples, which follow the paper's layout: a (30 + 10(n-1)) × 30 m map at 0.1 m, door i
closed at (16.3 + 10i, 15), open at (16.3 + 10i, 21), its button at (12.2 + 10i, 15), start
(3, 26), goal (26 + 10(n-1), 26)). The extra configurations are drawn from a seed: the
reachable ones in the first room, the unreachable ones in the rooms behind the doors, each
collision-free for the robot with room to spare. Nothing is read from the reference data.

    from doors_grid import GRID, write_instance
    domain, problem = write_instance(folder, doors=4, reachable=5, unreachable=5)
"""

from __future__ import annotations

import functools
import importlib.util
import math
import random
import shutil
import sys
from pathlib import Path

import numpy as np

PROJECT = Path(__file__).resolve().parents[1]
DOORS = (1, 2, 4, 6, 8, 10)
EXTRAS = ((0, 0), (10, 0), (0, 10), (5, 5))
GRID = [(n, r, u) for n in DOORS for r, u in EXTRAS]
ROBOT = ((-1, -0.5), (1, -0.5), (1, 0.5), (-1, 0.5))
CLEARANCE = 0.6  # metres between an extra configuration's footprint and any wall


@functools.cache
def draw_maps():
    """examples/draw_maps.py as a module (it is a script, not part of the package)."""
    spec = importlib.util.spec_from_file_location("draw_maps", PROJECT / "examples" /
                                                  "draw_maps.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules["draw_maps"] = module  # dataclasses look their module up there
    spec.loader.exec_module(module)
    return module


def write_map(folder: Path, doors: int) -> np.ndarray:
    """doors-N.png and doors-N.map.yaml in `folder`; the wall grid (row 0 = top)."""
    maps = draw_maps()
    walls = maps.doors_walls([maps.doors_door(i) for i in range(doors)])
    from PIL import Image

    Image.fromarray(np.where(walls, 0, 255).astype(np.uint8)).save(folder / f"doors-{doors}.png")
    (folder / f"doors-{doors}.map.yaml").write_text(maps.map_yaml(f"doors-{doors}.png"))
    return walls


def extra_poses(walls: np.ndarray, doors: int, reachable: int, unreachable: int,
                seed: int) -> dict[str, tuple[float, float, float]]:
    """Extra robot configurations: `reachable` in room 0, `unreachable` behind the doors,
    each at least CLEARANCE from any wall, away from the door slots and pockets."""
    rng = random.Random(seed * 1000 + doors * 100 + reachable * 10 + unreachable)
    height = walls.shape[0] * 0.1
    poses: dict[str, tuple[float, float, float]] = {}

    def sample(x_low: float, x_high: float) -> tuple[float, float, float]:
        while True:
            pose = (round(rng.uniform(x_low, x_high), 2), round(rng.uniform(2, height - 2), 2),
                    round(rng.uniform(-math.pi, math.pi), 4))
            near_a_door = any(abs(pose[0] - (16.3 + 10 * i)) < 2.5 for i in range(doors))
            if not near_a_door and clear(walls, pose):
                return pose

    for k in range(reachable):
        poses[f"e{k}"] = sample(1.5, 15.0)
    for k in range(unreachable):
        room = rng.randrange(doors)
        poses[f"u{k}"] = sample(17.0 + 10 * room, 26.0 + 10 * room)
    return poses


def clear(walls: np.ndarray, pose: tuple[float, float, float]) -> bool:
    """The robot's footprint grown by CLEARANCE touches no wall pixel."""
    x, y, yaw = pose
    c, s = math.cos(yaw), math.sin(yaw)
    corners = [(x + c * px - s * py, y + s * px + c * py) for px, py in ROBOT]
    reach = math.hypot(1, 0.5) + CLEARANCE
    rows, cols = walls.shape
    for row in range(max(0, int((rows * 0.1 - y - reach) / 0.1)),
                     min(rows, int((rows * 0.1 - y + reach) / 0.1) + 1)):
        for col in range(max(0, int((x - reach) / 0.1)), min(cols, int((x + reach) / 0.1) + 1)):
            if walls[row, col] and _near(corners, (col + 0.5) * 0.1, rows * 0.1 - (row + 0.5) * 0.1):
                return False
    return 0 < x - reach and x + reach < cols * 0.1 and 0 < y - reach and y + reach < rows * 0.1


def _near(corners, px: float, py: float) -> bool:
    """A pixel centre within CLEARANCE + half a pixel diagonal of the footprint."""
    from shapely import Point, Polygon

    return Polygon(corners).distance(Point(px, py)) < CLEARANCE + 0.0708


def write_instance(folder: Path, doors: int, reachable: int = 0, unreachable: int = 0,
                   seed: int = 0) -> tuple[Path, Path]:
    """domain.pddl, the problem and its manifest, and the map, in `folder`."""
    folder.mkdir(parents=True, exist_ok=True)
    shutil.copy(PROJECT / "examples" / "doors" / "domain.pddl", folder / "domain.pddl")
    walls = write_map(folder, doors)
    extra = extra_poses(walls, doors, reachable, unreachable, seed)
    name = f"doors-{doors}-{reachable}-{unreachable}"
    confs = " ".join(f"c{i} o{i}" for i in range(doors))
    buttons = " ".join(f"b{i}" for i in range(doors))
    init = " ".join(f"(= (door-pose d{i}) c{i}) (= (open-pose d{i}) o{i}) (= (button d{i}) b{i})"
                    for i in range(doors))
    visits = " ".join(f"(visited {n})" for n in extra)
    (folder / f"{name}.pddl").write_text(f"""(define (problem {name}) (:domain doors)
  (:map "{name}.yaml")
  (:objects r1 - robot {' '.join(f'd{i}' for i in range(doors))} - door
            s g {buttons} {' '.join(extra)} - robot-conf {confs} - door-conf)
  (:init (= (pose r1) s) {init})
  (:goal (and (visited g) {visits})))
""")
    lines = ["  s: [3, 26, -1.5708]", f"  g: [{26 + 10 * (doors - 1)}, 26, 1.5708]"]
    for i in range(doors):
        lines += [f"  b{i}: [{12.2 + 10 * i:.1f}, 15, -1.5708]",
                  f"  c{i}: [{16.3 + 10 * i:.1f}, 15, 0]", f"  o{i}: [{16.3 + 10 * i:.1f}, 21, 0]"]
    lines += [f"  {n}: [{x}, {y}, {yaw}]" for n, (x, y, yaw) in extra.items()]
    (folder / f"{name}.yaml").write_text(f"""version: 1
workspace:
  map: doors-{doors}.map.yaml
types:
  door: {{footprint: [[-0.5, -3], [0.5, -3], [0.5, 3], [-0.5, 3]]}}
objects:
  r1:
    footprint: [[-1, -0.5], [1, -0.5], [1, 0.5], [-1, 0.5]]
    motion: {{model: reeds-shepp, turning_radius: 2.0}}
configurations:
""" + "\n".join(lines) + "\n")
    return folder / "domain.pddl", folder / f"{name}.pddl"
