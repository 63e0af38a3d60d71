"""3D worlds of the benchmark generators: a 2D layout's wall rectangles placed in the 3D frame
(scaled and shifted, as the published 3D worlds are the 2D maps at about a third of their
size, centred on the origin) and extruded into boxes; the robot and the door as boxes; all
written as binary STL, which trimesh reads without extra packages.

Poses are (x, y, z, qx, qy, qz, qw); the published 3D poses are axis-angle
(x, y, z, ax, ay, az, angle), converted by `axis_angle_pose`.
"""

from __future__ import annotations

import math
import struct
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

# Planning keeps a moving body a margin from the walls (MeshChecker: half its resolution, at
# most an eighth of the body's thinnest side: 6.25 cm for a 0.5 m door), so the walls are cut
# this far around each door's slide, or a door could not start to move.
DOOR_PLAY = 0.1

Rect = tuple[float, float, float, float]                  # x0, y0, x1, y1 (metres)
Cuboid = tuple[float, float, float, float, float, float]  # x0, y0, z0, x1, y1, z1
Pose3 = tuple[float, float, float, float, float, float, float]

# The 12 triangles of a box, as corner indices (bit 0 = x high, bit 1 = y high, bit 2 = z
# high), counter-clockwise seen from outside so that the normals point out.
BOX_FACES = np.array([
    (0, 2, 1), (1, 2, 3), (4, 5, 6), (5, 7, 6),           # bottom, top
    (0, 1, 4), (1, 5, 4), (2, 6, 3), (3, 6, 7),           # y low, y high
    (0, 4, 2), (2, 4, 6), (1, 3, 5), (3, 7, 5),           # x low, x high
])


@dataclass(frozen=True)
class Placement:
    """Where a 2D layout (metres, origin bottom left) goes in 3D: p3 = scale · p2 + offset."""

    scale: float
    offset: tuple[float, float]

    def point(self, x: float, y: float) -> tuple[float, float]:
        return (round(self.scale * x + self.offset[0], 4),
                round(self.scale * y + self.offset[1], 4))

    def rect(self, rect: Rect) -> Rect:
        (x0, y0), (x1, y1) = self.point(rect[0], rect[1]), self.point(rect[2], rect[3])
        return (x0, y0, x1, y1)


def footprint(pose: Pose3, size: tuple[float, float, float]) -> Rect:
    """The (x, y) box of a body of `size` at a pose turned about z by 0 or a quarter turn."""
    x, y, _, _, _, qz, qw = pose
    yaw = 2 * math.atan2(qz, qw)
    hx, hy = size[0] / 2, size[1] / 2
    if abs(math.sin(yaw)) > 0.5:
        hx, hy = hy, hx
    return (x - hx, y - hy, x + hx, y + hy)


def slide_hole(closed: Pose3, opened: Pose3, size: tuple[float, float, float],
               clearance: float) -> Rect:
    """What a door sweeps from its closed to its open pose, `clearance` wider every side."""
    a, b = footprint(closed, size), footprint(opened, size)
    return (min(a[0], b[0]) - clearance, min(a[1], b[1]) - clearance,
            max(a[2], b[2]) + clearance, max(a[3], b[3]) + clearance)


def cut(rects: list[Rect], hole: Rect) -> list[Rect]:
    """`rects` with `hole` taken out (each rectangle split into at most four)."""
    hx0, hy0, hx1, hy1 = hole
    out: list[Rect] = []
    for x0, y0, x1, y1 in rects:
        if hx0 >= x1 or hx1 <= x0 or hy0 >= y1 or hy1 <= y0:
            out.append((x0, y0, x1, y1))
            continue
        pieces = [(x0, y0, x1, hy0), (x0, hy1, x1, y1),                  # below, above
                  (x0, max(y0, hy0), hx0, min(y1, hy1)), (hx1, max(y0, hy0), x1, min(y1, hy1))]
        out += [(a, b, c, d) for a, b, c, d in pieces if c - a > 1e-9 and d - b > 1e-9]
    return out


def extrude(rects: list[Rect], z0: float, z1: float) -> list[Cuboid]:
    return [(x0, y0, z0, x1, y1, z1) for x0, y0, x1, y1 in rects]


def centred_box(size: tuple[float, float, float]) -> Cuboid:
    hx, hy, hz = (s / 2 for s in size)
    return (-hx, -hy, -hz, hx, hy, hz)


def triangles(boxes: list[Cuboid]) -> np.ndarray:
    """(N, 3, 3) float array: every box's 12 triangles."""
    out = []
    for x0, y0, z0, x1, y1, z1 in boxes:
        corners = np.array([(x1 if i & 1 else x0, y1 if i & 2 else y0, z1 if i & 4 else z0)
                            for i in range(8)], dtype=np.float64)
        out.append(corners[BOX_FACES])
    return np.concatenate(out) if out else np.zeros((0, 3, 3))


def stl_bytes(tris: np.ndarray) -> bytes:
    """Binary STL (a fixed header, so the same boxes give the same bytes)."""
    a, b, c = tris[:, 0], tris[:, 1], tris[:, 2]
    normals = np.cross(b - a, c - a)
    lengths = np.linalg.norm(normals, axis=1, keepdims=True)
    normals = np.divide(normals, lengths, out=np.zeros_like(normals), where=lengths > 0)
    records = np.zeros(len(tris), dtype=[("n", "<f4", 3), ("v", "<f4", (3, 3)),
                                         ("attr", "<u2")])
    records["n"], records["v"] = normals, tris
    header = b"tampddl bench generate: boxes".ljust(80, b" ")
    return header + struct.pack("<I", len(tris)) + records.tobytes()


@dataclass
class World3D:
    """The meshes of one 3D map: the walls (STEM.stl) and the shared bodies (NAME.stl)."""

    walls: list[Cuboid]
    bounds: tuple[tuple[float, float, float], tuple[float, float, float]]
    bodies: dict[str, Cuboid] = field(default_factory=dict)   # file stem -> its box

    def files(self, stem: str) -> list[str]:
        return [f"{stem}.stl", *(f"{name}.stl" for name in self.bodies)]

    def write(self, folder: Path, stem: str) -> None:
        (folder / f"{stem}.stl").write_bytes(stl_bytes(triangles(self.walls)))
        for name, box in self.bodies.items():
            (folder / f"{name}.stl").write_bytes(stl_bytes(triangles([box])))

    def workspace_yaml(self, stem: str) -> str:
        (x0, y0, z0), (x1, y1, z1) = self.bounds
        return (f"workspace:\n  mesh: {stem}.stl\n  bounds: [[{_n(x0)}, {_n(y0)}, {_n(z0)}], "
                f"[{_n(x1)}, {_n(y1)}, {_n(z1)}]]\n")


def door_world(rects: list[Rect], doors: dict[str, tuple[tuple[float, ...], tuple[float, ...]]],
               door_box: tuple[float, float, float], wall_z: tuple[float, float],
               bounds_z: tuple[float, float], robot_box: tuple[float, float, float],
               top: float = 0.0) -> World3D:
    """Walls from `rects` with each door's slide cut out (DOOR_PLAY around it), the robot and
    the door as boxes; `doors` maps a door to its published (closed, open) axis-angle poses."""
    for closed, opened in doors.values():
        rects = cut(rects, slide_hole(axis_angle_pose(*closed), axis_angle_pose(*opened),
                                      door_box, DOOR_PLAY))
    boxes = extrude(rects, *wall_z)
    return World3D(boxes, bounds_of(boxes, bounds_z, top),
                   {"robot": centred_box(robot_box), "door": centred_box(door_box)})


def bounds_of(walls: list[Cuboid], z: tuple[float, float], top: float = 0.0) -> tuple[
        tuple[float, float, float], tuple[float, float, float]]:
    """The walls' box in x and y (`top` metres more at the top); `z` below and above."""
    w = np.array(walls)
    return ((float(w[:, 0].min()), float(w[:, 1].min()), z[0]),
            (float(w[:, 3].max()), float(w[:, 4].max()) + top, z[1]))


def axis_angle_pose(x: float, y: float, z: float, ax: float, ay: float, az: float,
                    angle: float) -> Pose3:
    """A published pose (axis-angle, angle last; a zero axis is no rotation) as a quaternion
    pose."""
    norm = math.sqrt(ax * ax + ay * ay + az * az)
    if norm == 0 or angle == 0:
        return (x, y, z, 0.0, 0.0, 0.0, 1.0)
    s = math.sin(angle / 2) / norm
    return (x, y, z, ax * s, ay * s, az * s, math.cos(angle / 2))


def yaw_pose(x: float, y: float, z: float, yaw: float) -> Pose3:
    return axis_angle_pose(x, y, z, 0, 0, 1, yaw)


def pose3_lines(poses: dict[str, Pose3]) -> list[str]:
    """Manifest lines `  name: [x, y, z, qx, qy, qz, qw]`."""
    return [f"  {name}: [{', '.join(_n(v) for v in pose)}]" for name, pose in poses.items()]


def _n(value: float) -> str:
    text = f"{round(value, 6):g}"
    return "0" if text == "-0" else text
