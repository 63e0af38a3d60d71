"""Occupancy-map drawing shared by the examples (`examples/draw_maps.py`) and the benchmark
generators: boxes in metres rasterised at 0.1 m per pixel, row 0 the top of the image, pocket
doors, and the ROS map_server YAML written beside each PNG."""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

RES = 0.1                     # metres per pixel
WALL = 1.0                    # thickness of inner walls (m)
BORDER = 0.5                  # thickness of the outer wall (m)
SKIN = 0.5                    # thickness of the wall around a door pocket (m)

Pose = tuple[float, float, float]
Grid = np.ndarray             # bool, True = wall; row 0 is the top row of the image


@dataclass(frozen=True)
class Box:
    """An axis-aligned rectangle in metres."""

    x0: float
    y0: float
    x1: float
    y1: float

    def grow(self, d: float) -> Box:
        return Box(self.x0 - d, self.y0 - d, self.x1 + d, self.y1 + d)

    def hull(self, other: Box) -> Box:
        return Box(min(self.x0, other.x0), min(self.y0, other.y0),
                   max(self.x1, other.x1), max(self.y1, other.y1))


@dataclass(frozen=True)
class Door:
    """A door that slides along its long axis from its closed pose into a pocket."""

    name: str
    shut_conf: str        # configuration names in the manifest
    open_conf: str
    closed: Pose
    opened: Pose
    width: float          # across the wall (body x)
    length: float         # along the wall (body y)
    clearance: float      # gap between the door and its slot, every side

    def box(self, pose: Pose) -> Box:
        """The door's footprint at `pose`; its yaw is 0 or pi/2."""
        x, y, yaw = pose
        hx, hy = self.width / 2, self.length / 2
        if abs(math.cos(yaw)) < 0.5:
            hx, hy = hy, hx
        return Box(x - hx, y - hy, x + hx, y + hy)


def new_grid(width: float, height: float) -> Grid:
    return np.zeros((round(height / RES), round(width / RES)), dtype=bool)


def span(lo: float, hi: float, n: int) -> slice:
    """Indices of the pixels whose centres lie in [lo, hi] (metres, one axis)."""
    first = max(0, math.ceil(lo / RES - 0.5))
    last = min(n, math.floor(hi / RES - 0.5) + 1)
    return slice(first, max(first, last))


def fill(grid: Grid, box: Box, wall: bool) -> None:
    h, w = grid.shape
    rows = span(box.y0, box.y1, h)
    grid[h - rows.stop:h - rows.start, span(box.x0, box.x1, w)] = wall


def draw_border(grid: Grid, thickness: float = BORDER) -> None:
    h, w = grid.shape[0] * RES, grid.shape[1] * RES
    for box in (Box(0, 0, w, thickness), Box(0, h - thickness, w, h),
                Box(0, 0, thickness, h), Box(w - thickness, 0, w, h)):
        fill(grid, box, True)


def pocket_skin(shut: Box, pocket: Box) -> Box:
    """The solid block around a pocket: from the passage's edge to SKIN past the pocket."""
    hull = shut.hull(pocket)
    if abs(pocket.x0 - shut.x0) > abs(pocket.y0 - shut.y0):      # slides along x
        lo, hi = ((shut.x1, pocket.x1 + SKIN) if pocket.x0 > shut.x0
                  else (pocket.x0 - SKIN, shut.x0))
        return Box(lo, hull.y0 - SKIN, hi, hull.y1 + SKIN)
    lo, hi = ((shut.y1, pocket.y1 + SKIN) if pocket.y0 > shut.y0
              else (pocket.y0 - SKIN, shut.y0))
    return Box(hull.x0 - SKIN, lo, hull.x1 + SKIN, hi)


def draw_pocket_door(grid: Grid, door: Door) -> None:
    """Cut the door's slot through its wall and wall in the pocket it opens into."""
    shut = door.box(door.closed).grow(door.clearance)
    pocket = door.box(door.opened).grow(door.clearance)
    fill(grid, pocket_skin(shut, pocket), True)
    fill(grid, shut.hull(pocket), False)


def doors_door(i: int) -> Door:
    """Door i of the Doors domain (the paper's poses): closed at (16.3 + 10i, 15)."""
    x = 16.3 + 10 * i
    return Door(f"d{i}", f"c{i}", f"o{i}", (x, 15, 0), (x, 21, 0),
                width=1.0, length=6.0, clearance=0.1)


def doors_walls(doors: list[Door]) -> Grid:
    """Rooms side by side, one door in each wall between them (n_d doors)."""
    grid = new_grid(30 + 10 * (len(doors) - 1), 30)
    draw_border(grid)
    for door in doors:
        x = door.closed[0]
        fill(grid, Box(x - WALL / 2, 0, x + WALL / 2, 30), True)
        draw_pocket_door(grid, door)
    return grid


def map_yaml(image: str) -> str:
    return (f"image: {image}\nresolution: {RES}\norigin: [0.0, 0.0, 0.0]\n"
            "negate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n")


def write_png(grid: Grid, path: Path) -> None:
    """Black walls on white, the bytes the same for the same grid."""
    from PIL import Image

    Image.fromarray(np.where(grid, 0, 255).astype(np.uint8)).save(path, optimize=False)


def write_map(grid: Grid, folder: Path, stem: str) -> Path:
    """STEM.png and STEM.map.yaml in `folder`; the YAML's path."""
    write_png(grid, folder / f"{stem}.png")
    target = folder / f"{stem}.map.yaml"
    target.write_text(map_yaml(f"{stem}.png"))
    return target
