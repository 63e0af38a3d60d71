"""Collisions in space and time between 2D bodies that move at once.

In a temporal plan several movables move during the same interval, each along a timed path
(poses with the times it reaches them, as the timed paths file stores them). Two such motions
are compatible when the bodies never overlap at the same time; a body standing still during
part of a motion (a door closed for a while) is a motion that holds one pose.

A body's footprint is the one the motion layer checks (`bodies.carrying_body` makes the one of
a movable that carries others). Poses are (x, y, yaw) in metres and radians.
"""

from __future__ import annotations

import math
from bisect import bisect_right
from dataclasses import dataclass
from functools import cached_property
from typing import Sequence

import numpy as np
import shapely

from tampddl.manifest.model import Footprint
from tampddl.motion.raster import footprint_polygon, footprint_radius
from tampddl.motion.timing import wrap_angle
from tampddl.motion.types import Pose

DEFAULT_MARGIN = 0.02  # metres: how far apart two bodies must stay to be shown apart
CHUNK = 256  # samples placed at once


@dataclass(frozen=True)
class TimedBody:
    """A body moving along a timed path: at `times[i]` it is at `poses[i]`, in between it
    moves linearly (the yaw along the shorter arc); it holds its first pose before
    `times[0]` and its last after `times[-1]`."""

    name: str
    footprint: Footprint
    poses: Sequence[Pose]
    times: Sequence[float]

    def __post_init__(self) -> None:
        if not self.poses or len(self.poses) != len(self.times):
            raise ValueError(f"{self.name}: {len(self.times)} times for {len(self.poses)} "
                             "poses (one time per pose, at least one pose)")
        if any(len(pose) != 3 for pose in self.poses):
            raise ValueError(f"{self.name}: space-time checks take 2D poses (x, y, yaw)")
        times = self._times
        if not np.all(np.isfinite(times)) or np.any(np.diff(times) < 0):
            raise ValueError(f"{self.name}: times must be finite and non-decreasing")
        for i in np.flatnonzero(np.diff(times) == 0):
            if tuple(self.poses[i]) != tuple(self.poses[i + 1]):
                raise ValueError(f"{self.name}: poses {i} and {i + 1} differ at the same time "
                                 f"{times[i]} (a body cannot jump)")

    @property
    def start(self) -> float:
        return float(self.times[0])

    @property
    def end(self) -> float:
        return float(self.times[-1])

    @cached_property
    def _times(self) -> np.ndarray:
        return np.asarray(self.times, dtype=float)

    @cached_property
    def _track(self) -> np.ndarray:
        """x, y and the yaw unwrapped (each step its shorter arc) as rows: linear
        interpolation of these rows is the body's motion."""
        poses = np.asarray(self.poses, dtype=float)
        turns = [wrap_angle(b - a) for a, b in zip(poses[:-1, 2], poses[1:, 2])]
        yaw = poses[0, 2] + np.concatenate([[0.0], np.cumsum(turns)])
        return np.vstack([poses[:, 0], poses[:, 1], yaw])

    @cached_property
    def outline(self) -> np.ndarray:
        """The footprint's vertices; a footprint that repairs into several parts or with a
        hole is replaced by its convex hull, which covers it (sound for contacts)."""
        shape = footprint_polygon(self.footprint)
        if not isinstance(shape, shapely.Polygon) or len(shape.interiors):
            shape = shape.convex_hull
        return np.asarray(shape.exterior.coords[:-1], dtype=float)

    @cached_property
    def radius(self) -> float:
        """The farthest point of the body from its pose's origin."""
        return footprint_radius(tuple(map(tuple, self.outline)))

    @cached_property
    def _point_speeds(self) -> np.ndarray:
        """Per segment, a bound of the speed of every point of the body: the speed of its
        origin plus its turn rate times its radius (0 for a segment of no duration, which
        holds one pose)."""
        spans = np.diff(self._times)
        steps = np.abs(np.diff(self._track, axis=1))
        moved = np.hypot(steps[0], steps[1]) + steps[2] * self.radius
        return np.divide(moved, spans, out=np.zeros_like(moved), where=spans > 0)

    def pose_at(self, t: float) -> Pose:
        """The pose at time `t` (one at a time; `track_at` places many at once)."""
        after = bisect_right(self.times, t)
        if after == 0:
            return tuple(map(float, self.poses[0]))
        if after == len(self.times):
            return tuple(map(float, self.poses[-1]))
        (x0, y0, yaw0), (x1, y1, yaw1) = self.poses[after - 1], self.poses[after]
        t0, t1 = self.times[after - 1], self.times[after]
        s = (t - t0) / (t1 - t0)  # t0 < t1: equal times give `after` past both
        turn = wrap_angle(yaw1 - yaw0)
        return (x0 + s * (x1 - x0), y0 + s * (y1 - y0), wrap_angle(yaw0 + s * turn))

    def track_at(self, ts: np.ndarray) -> np.ndarray:
        """x, y and unwrapped yaw (rows) at each time of `ts`."""
        return np.vstack([np.interp(ts, self._times, row) for row in self._track])

    def point_speed(self, t: float) -> float:
        """The point speed bound of the segment that holds `t` (0 outside the timed path)."""
        segment = int(np.searchsorted(self._times, t, side="right")) - 1
        inside = 0 <= segment < len(self._point_speeds)
        return float(self._point_speeds[segment]) if inside else 0.0

    def box(self, lo: float, hi: float, grow: float) -> tuple[float, float, float, float]:
        """A box holding the body all through [lo, hi], grown by `grow`: its origin's box
        (the track is linear between poses) grown by its radius."""
        inside = self._times[(self._times > lo) & (self._times < hi)]
        x, y, _ = self.track_at(np.concatenate([[lo, hi], inside]))
        reach = self.radius + grow
        return (x.min() - reach, y.min() - reach, x.max() + reach, y.max() + reach)

    def piece_box(self, lo: float, hi: float, grow: float) -> tuple[float, float, float, float]:
        """`box` for an interval in which the body reaches no pose (its origin moves on a
        line between its places at `lo` and `hi`)."""
        (x0, y0, _), (x1, y1, _) = self.pose_at(lo), self.pose_at(hi)
        reach = self.radius + grow
        return (min(x0, x1) - reach, min(y0, y1) - reach, max(x0, x1) + reach,
                max(y0, y1) + reach)

    def polygons_at(self, ts: np.ndarray) -> np.ndarray:
        """The body placed at each time of `ts`, as shapely polygons."""
        x, y, yaw = self.track_at(ts)
        cos, sin = np.cos(yaw)[:, None], np.sin(yaw)[:, None]
        px, py = self.outline[:, 0], self.outline[:, 1]
        rings = np.stack([x[:, None] + px * cos - py * sin,
                          y[:, None] + px * sin + py * cos], axis=-1)
        return shapely.polygons(rings)


def first_contact(a: TimedBody, b: TimedBody, margin: float = DEFAULT_MARGIN) -> float | None:
    """The first time, within the overlap of the two bodies' time spans, at which they may
    touch, or None when they provably never do then (nor when the spans do not overlap).

    Why it is sound: the common interval is cut at every time either body reaches a pose, so
    in each piece both move linearly and every point of a body moves no faster than its
    origin's speed plus its turn rate times its radius. Samples are spaced so that no point
    of either body moves more than `margin` from one sample to the next. If the bodies
    overlap at some time t, the sample s at or before t (in t's piece) has each body within
    `margin` of where it is at t, so both bodies grown by `margin` meet at s: the bodies are
    within 2 x `margin` of each other there, which shapely's exact `dwithin` finds. So no
    contact happens before the time returned, and None means none happens at all. Cheap
    tests first, each covering the body: a box around each body's sweep over the whole
    interval and over each piece, and a disc around each body at each sample; a shapely
    test runs only where these meet.
    """
    if not margin > 0:
        raise ValueError(f"the margin must be positive, not {margin}")
    lo, hi = max(a.start, b.start), min(a.end, b.end)
    if lo > hi or not _boxes_meet(a.box(lo, hi, margin), b.box(lo, hi, margin)):
        return None
    for ts in _samples(a, b, lo, hi, margin):
        hit = _first_hit(a, b, ts, margin)
        if hit is not None:
            return hit
    return None


def contact_with_static(body: TimedBody, footprint: Footprint, pose: Pose, start: float,
                        end: float, margin: float = DEFAULT_MARGIN) -> float | None:
    """`first_contact` of a moving body with one that stands at `pose` during [start, end]
    (a door closed for part of a motion): the first time they may touch, or None."""
    if start > end:
        raise ValueError(f"a body stands still from {start} to {end}: the end is before the "
                         "start")
    still = TimedBody("standing", footprint, (tuple(pose), tuple(pose)), (start, end))
    return first_contact(body, still, margin)


def _samples(a: TimedBody, b: TimedBody, lo: float, hi: float, margin: float):
    """Chunks of about `CHUNK` sample times over [lo, hi], in order (few shapely calls, few
    placements wasted past a first contact)."""
    pending: list[np.ndarray] = []
    for times in _piece_samples(a, b, lo, hi, margin):
        pending.append(times)
        if sum(map(len, pending)) >= CHUNK:
            yield np.concatenate(pending)
            pending = []
    yield np.concatenate(pending)


def _piece_samples(a: TimedBody, b: TimedBody, lo: float, hi: float, margin: float):
    """Sample times per piece between the times either body reaches a pose, spaced so no
    point of either moves more than `margin` between two, then `hi`; pieces where the boxes
    of the two bodies' sweeps are apart are left out (no contact there)."""
    knots = np.unique(np.concatenate([[lo, hi], a._times, b._times]))
    knots = knots[(knots >= lo) & (knots <= hi)]
    for u, w in zip(knots[:-1], knots[1:]):
        if not _boxes_meet(a.piece_box(u, w, margin), b.piece_box(u, w, margin)):
            continue
        middle = (u + w) / 2
        speed = max(a.point_speed(middle), b.point_speed(middle))
        count = max(1, math.ceil((w - u) * speed / margin))
        yield u + (w - u) * np.arange(count) / count  # w starts the next piece
    yield np.array([hi])


def _first_hit(a: TimedBody, b: TimedBody, ts: np.ndarray, margin: float) -> float | None:
    """The first of `ts` at which the two bodies are within 2 x `margin`, or None."""
    track_a, track_b = a.track_at(ts), b.track_at(ts)
    apart = np.hypot(track_a[0] - track_b[0], track_a[1] - track_b[1])
    near = np.flatnonzero(apart <= a.radius + b.radius + 2 * margin)
    if not len(near):
        return None
    meet = shapely.dwithin(a.polygons_at(ts[near]), b.polygons_at(ts[near]), 2 * margin)
    hits = near[meet]
    return float(ts[hits[0]]) if len(hits) else None


def _boxes_meet(p: tuple[float, ...], q: tuple[float, ...]) -> bool:
    return p[0] <= q[2] and q[0] <= p[2] and p[1] <= q[3] and q[1] <= p[3]
