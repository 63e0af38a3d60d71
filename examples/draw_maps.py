#!/usr/bin/env python3
"""Draw the maps of the examples and check their geometry.

    python examples/draw_maps.py

For every example this draws an occupancy map (black = wall, white = free,
0.1 m per pixel, origin at the lower-left corner), then checks it against the
example's map manifest(s) and only then writes the PNG and its ROS map_server
YAML next to the manifest. The checks run on the pixels just drawn:

* every configuration's footprint (robot or door, from the manifest) lies inside
  the map and clear of every black pixel, with half a pixel diagonal to spare;
* every door can slide in a straight line from its closed pose to its open pose;
* closed doors seal their passage: not even a disc as wide as the robot (1 m)
  gets past one; and opening the doors in the intended order makes the intended
  targets reachable along passages at least ~5 m wide, which leaves room for a
  car-like robot with a 2 m turning radius to manoeuvre.

Doors sit in pocket slots: the slot through the wall is the door's footprint
plus a small clearance on every side, and the pocket the door slides into when
it opens is walled in, so a closed door leaves only a crack (0.1-0.2 m) that no
robot fits through, and an open door clears the whole passage.

Nothing here is random: the same script writes the same bytes.
"""

from __future__ import annotations

import math
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import yaml
from PIL import Image

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # run from a checkout
from tampddl.bench.draw import (  # noqa: E402
    RES, WALL, Box, Door, Grid, Pose, doors_door, doors_walls, draw_border, draw_pocket_door,
    fill, map_yaml, new_grid, span,
)

HERE = Path(__file__).resolve().parent
MARGIN = RES / math.sqrt(2)   # a footprint must clear black pixel centres by this much
ROBOT_HALF_WIDTH = 0.5        # inscribed radius of the 2 x 1 m robot
PASSAGE_HALF_WIDTH = 2.4      # "~5 m wide" passages for a 2 m turning radius
HALF_PI = 1.5708              # pi/2 as written in the manifests



class GeometryError(Exception):
    """A drawn map does not fit its manifest."""


def require(ok: bool, message: str) -> None:
    if not ok:
        raise GeometryError(message)


# ------------------------------------------------------------------ shapes


@dataclass(frozen=True)
class Stage:
    """Which robot configurations the start reaches while `opened` doors are open."""

    opened: frozenset[str]
    reach: tuple[str, ...]
    blocked: tuple[str, ...]


@dataclass(frozen=True)
class Example:
    """One map and the manifests that use it."""

    stem: Path                  # <stem>.png and <stem>.map.yaml
    manifests: tuple[Path, ...]
    walls: Grid
    doors: tuple[Door, ...]
    robot: str
    start: str
    stages: tuple[Stage, ...]


# ------------------------------------------------------------------ drawing


# ------------------------------------------------------------------ the maps


def doors_stages(n: int) -> tuple[Stage, ...]:
    """Door k's button is reachable once doors 0..k-1 are open; g once all are."""
    stages = []
    for k in range(n + 1):
        buttons = tuple(f"b{i}" for i in range(min(k + 1, n)))
        behind = (f"b{k + 1}",) if k + 1 < n else ()
        stages.append(Stage(frozenset(f"d{i}" for i in range(k)),
                            ("s",) + buttons + (("g",) if k == n else ()),
                            () if k == n else ("g",) + behind))
    return tuple(stages)


def doors_example(folder: str, n: int) -> Example:
    doors = [doors_door(i) for i in range(n)]
    stem = HERE / folder / f"doors-{n}"
    return Example(stem, (stem.with_suffix(".yaml"),), doors_walls(doors),
                   tuple(doors), "r1", "s", doors_stages(n))


MAZE_CELLS = (6, 4)           # columns x rows of 10 m cells: a 60 x 40 m map
MAZE_PITCH = 10.0
# Inner walls on the cell grid: ("v", x, y_from, y_to) or ("h", y, x_from, x_to).
MAZE_WALLS = (
    ("v", 1, 1, 3), ("v", 2, 0, 4), ("v", 3, 1, 3), ("v", 4, 0, 1),
    ("h", 1, 4, 6), ("h", 2, 0, 1), ("h", 2, 3, 5), ("h", 3, 2, 5),
)
MAZE_DOORS = (
    Door("d0", "d0-closed", "d0-open", (20, 35, 0), (20, 25, 0), 1.0, 8.6, 0.2),
    Door("d1", "d1-closed", "d1-open", (20, 5, 0), (20, 15, 0), 1.0, 8.6, 0.2),
    Door("d2", "d2-closed", "d2-open", (55, 10, HALF_PI), (45, 10, HALF_PI), 1.0, 8.6, 0.2),
)
MAZE_STAGES = (
    Stage(frozenset(), ("s", "c0"), ("c1", "c2", "c3")),
    Stage(frozenset({"d2"}), ("c0",), ("c1", "c2", "c3")),
    Stage(frozenset({"d0"}), ("c1", "c2"), ("c3",)),
    Stage(frozenset({"d1"}), ("c1", "c2"), ("c3",)),
    Stage(frozenset({"d0", "d2"}), ("c0", "c1", "c2", "c3"), ()),
    Stage(frozenset({"d1", "d2"}), ("c0", "c1", "c2", "c3"), ()),
)


def maze_wall_box(kind: str, at: float, lo: float, hi: float) -> Box:
    p, t = MAZE_PITCH, WALL / 2
    if kind == "v":
        return Box(at * p - t, lo * p - t, at * p + t, hi * p + t)
    return Box(lo * p - t, at * p - t, hi * p + t, at * p + t)


def maze_walls() -> Grid:
    grid = new_grid(MAZE_CELLS[0] * MAZE_PITCH, MAZE_CELLS[1] * MAZE_PITCH)
    draw_border(grid)
    for wall in MAZE_WALLS:
        fill(grid, maze_wall_box(*wall), True)
    for door in MAZE_DOORS:
        draw_pocket_door(grid, door)
    return grid


def maze_example() -> Example:
    stem = HERE / "maze" / "maze"
    return Example(stem, (HERE / "maze" / "maze.yaml",), maze_walls(),
                   MAZE_DOORS, "r1", "s", MAZE_STAGES)


def all_examples() -> list[Example]:
    examples = [doors_example("doors", n) for n in (1, 2, 4)]
    return examples + [doors_example("design", 2), maze_example()]


# ------------------------------------------------------------------ rasterizing


def place(footprint: np.ndarray, pose: Pose) -> np.ndarray:
    """The footprint polygon (body frame) moved to `pose`, counter-clockwise."""
    x, y, yaw = pose
    c, s = math.cos(yaw), math.sin(yaw)
    poly = footprint @ np.array([[c, s], [-s, c]]) + (x, y)
    nxt = np.roll(poly, -1, axis=0)
    area = (poly[:, 0] * nxt[:, 1] - nxt[:, 0] * poly[:, 1]).sum()
    return poly if area > 0 else poly[::-1]


def polygon_mask(shape: tuple[int, int], poly: np.ndarray, margin: float) -> Grid:
    """Pixels whose centre lies in the convex polygon grown by `margin`."""
    h, w = shape
    lo, hi = poly.min(axis=0) - margin, poly.max(axis=0) + margin
    cols, rows = span(lo[0], hi[0], w), span(lo[1], hi[1], h)
    xs = (np.arange(cols.start, cols.stop) + 0.5) * RES
    ys = (np.arange(rows.start, rows.stop) + 0.5) * RES
    px, py = np.meshgrid(xs, ys)
    inside = np.ones(px.shape, dtype=bool)
    for p, q in zip(poly, np.roll(poly, -1, axis=0)):
        nx, ny = (q - p)[1], -(q - p)[0]
        norm = math.hypot(nx, ny)
        inside &= (nx * (px - p[0]) + ny * (py - p[1])) / norm <= margin
    mask = np.zeros(shape, dtype=bool)
    mask[h - rows.stop:h - rows.start, cols] = inside[::-1]
    return mask


def pixel_of(shape: tuple[int, int], pose: Pose) -> tuple[int, int]:
    return shape[0] - 1 - int(pose[1] / RES), int(pose[0] / RES)


# ------------------------------------------------------------------ free space


def hdilate(mask: Grid, w: int) -> Grid:
    """True where some pixel within `w` columns is True."""
    padded = np.pad(mask, ((0, 0), (w + 1, w))).astype(np.int32)
    c = np.cumsum(padded, axis=1)
    return (c[:, 2 * w + 1:] - c[:, :-2 * w - 1]) > 0


def dilate(mask: Grid, radius: float) -> Grid:
    """True where some True pixel lies within `radius` metres (a disc)."""
    r = round(radius / RES)
    out = np.zeros_like(mask)
    h = mask.shape[0]
    for dy in range(-r, r + 1):
        row = hdilate(mask, math.isqrt(r * r - dy * dy))
        out[max(0, -dy):h - max(0, dy)] |= row[max(0, dy):h - max(0, -dy)]
    return out


def run_ids(free: Grid) -> np.ndarray:
    """A distinct id for every maximal horizontal run of free pixels."""
    starts = free.copy()
    starts[:, 1:] &= ~free[:, :-1]
    return np.cumsum(starts.ravel()).reshape(free.shape)


def flood(free: Grid, seed: tuple[int, int]) -> Grid:
    """The 4-connected component of `free` holding `seed`."""
    rows, cols = run_ids(free), run_ids(free.T).T
    region = np.zeros_like(free)
    region[seed] = True
    while True:
        grown = region
        for ids in (rows, cols):
            hit = np.zeros(ids.max() + 1, dtype=bool)
            hit[ids[grown]] = True
            grown = hit[ids] & free
        if (grown == region).all():
            return region
        region = grown


# ------------------------------------------------------------------ checks


def footprint_of(manifest: dict[str, Any], name: str, type_name: str) -> np.ndarray:
    own = manifest.get("objects", {}).get(name, {}).get("footprint")
    shared = manifest.get("types", {}).get(type_name, {}).get("footprint")
    require(own or shared, f"no footprint for {name}")
    return np.array(own or shared, dtype=float)


def check_free(walls: Grid, poly: np.ndarray, what: str) -> None:
    h, w = walls.shape
    require(bool((poly >= 0).all() and (poly[:, 0] <= w * RES).all()
                 and (poly[:, 1] <= h * RES).all()), f"{what}: outside the map")
    hits = int((walls & polygon_mask(walls.shape, poly, MARGIN)).sum())
    require(hits == 0, f"{what}: footprint overlaps {hits} wall pixel(s)")


def check_door(walls: Grid, door: Door, foot: np.ndarray, confs: dict) -> None:
    for conf, pose in ((door.shut_conf, door.closed), (door.open_conf, door.opened)):
        require(np.allclose(confs[conf], pose, atol=1e-4),
                f"{conf}: manifest says {confs[conf]}, the map is drawn for {pose}")
        check_free(walls, place(foot, pose), f"{door.name} at {conf}")
    start, end = np.array(door.closed), np.array(door.opened)
    steps = math.ceil(np.linalg.norm(end[:2] - start[:2]) / RES)
    for t in np.linspace(0, 1, steps + 1):
        x, y, yaw = (float(v) for v in start + t * (end - start))
        check_free(walls, place(foot, (x, y, yaw)),
                   f"{door.name} sliding, at ({x:.2f}, {y:.2f}, {yaw:.4f})")


def stage_walls(ex: Example, foot: np.ndarray, opened: frozenset[str]) -> Grid:
    walls = ex.walls.copy()
    for door in ex.doors:
        pose = door.opened if door.name in opened else door.closed
        walls |= polygon_mask(walls.shape, place(foot, pose), 0.0)
    return walls


def check_stage(ex: Example, foot: np.ndarray, confs: dict, stage: Stage) -> None:
    walls = stage_walls(ex, foot, stage.opened)
    start = pixel_of(walls.shape, tuple(confs[ex.start]))
    label = f"doors open {sorted(stage.opened) or 'none'}"
    wide_free = ~dilate(walls, PASSAGE_HALF_WIDTH)
    wide = flood(wide_free, start)
    for name in (ex.start,) + stage.reach:
        pixel = pixel_of(walls.shape, tuple(confs[name]))
        require(bool(wide_free[pixel]),
                f"{label}: {name} is closer than {PASSAGE_HALF_WIDTH} m to a wall or door")
        require(bool(wide[pixel]), f"{label}: {name} not reachable along >= 5 m passages")
    narrow_free = ~dilate(walls, ROBOT_HALF_WIDTH)
    narrow = flood(narrow_free, start)
    for name in stage.blocked:
        pixel = pixel_of(walls.shape, tuple(confs[name]))
        require(bool(narrow_free[pixel] and not narrow[pixel]),
                f"{label}: {name} should be sealed off but is reachable")


def check_manifest(ex: Example, path: Path) -> str:
    manifest = yaml.safe_load(path.read_text())
    require(manifest["workspace"]["map"] == ex.stem.name + ".map.yaml",
            f"{path.name}: workspace.map is not {ex.stem.name}.map.yaml")
    confs = manifest["configurations"]
    robot = footprint_of(manifest, ex.robot, "robot")
    door_foot = footprint_of(manifest, ex.doors[0].name, "door")
    door_confs = {c for d in ex.doors for c in (d.shut_conf, d.open_conf)}
    for name in sorted(set(confs) - door_confs):
        check_free(ex.walls, place(robot, tuple(confs[name])), f"{ex.robot} at {name}")
    for door in ex.doors:
        check_door(ex.walls, door, footprint_of(manifest, door.name, "door"), confs)
    for stage in ex.stages:
        check_stage(ex, door_foot, confs, stage)
    return (f"{len(confs) - len(door_confs)} robot poses and {len(door_confs)} door poses "
            f"free, {len(ex.doors)} door slides free, {len(ex.stages)} door stages as intended")


# ------------------------------------------------------------------ output


def write_map(ex: Example) -> None:
    pixels = np.where(ex.walls, 0, 255).astype(np.uint8)
    Image.fromarray(pixels).save(ex.stem.with_suffix(".png"), optimize=False)
    ex.stem.with_suffix(".map.yaml").write_text(map_yaml(ex.stem.name + ".png"))


def main() -> int:
    try:
        examples = all_examples()
        reports = [(m, check_manifest(ex, m)) for ex in examples for m in ex.manifests]
    except GeometryError as err:
        print(f"draw_maps: geometry check failed: {err}", file=sys.stderr)
        return 1
    for ex in examples:
        write_map(ex)
        h, w = ex.walls.shape
        print(f"wrote {ex.stem.relative_to(HERE.parent)}.png ({w} x {h} px) and .map.yaml")
    for path, report in reports:
        print(f"  {path.relative_to(HERE.parent)}: {report}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
