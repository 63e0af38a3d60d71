"""How long a motion takes, from a movable's speed limits.

A path is a list of poses, (x, y, yaw) in 2D or (x, y, z, qx, qy, qz, qw) in 3D. A movable
that turns in place (`se2`, and `se3` in 3D) rotates and translates at once, each within its
own limit, so a segment between two poses takes the longer of the two times; a car-like
movable (`reeds-shepp`, `dubins`) turns only by driving along its path, so its time is the
dense path's length over its top speed. Temporal plans take these times as the least
duration of a motion, and the timed paths file stores them per pose (`pose_times`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Sequence

from tampddl.manifest.model import CAR_MODELS
from tampddl.motion.types import Pose

PLANAR, SPATIAL = 3, 7  # values in a 2D and a 3D pose
TOLERANCE = 1e-9  # seconds: a duration this much shorter than the motion still fits it
# seconds between two different poses that the limits would reach at once: a timed body
# never jumps (motion/spacetime.py refuses that), and a path's time grows by a microsecond
TICK = 1e-6


@dataclass(frozen=True)
class SpeedLimits:
    """A movable's top speed (m/s), its top turn rate (rad/s; None: turning takes no time)
    and whether it turns in place. A movable that does not (a car) turns only along its
    path, at a rate its speed and turning radius bound: its turn rate is not used."""

    max_speed: float
    max_turn_rate: float | None = None
    turns_in_place: bool = True

    def __post_init__(self) -> None:
        if not (math.isfinite(self.max_speed) and self.max_speed > 0):
            raise ValueError(f"max_speed must be a positive number, not {self.max_speed}")
        if self.max_turn_rate is not None and not (
                math.isfinite(self.max_turn_rate) and self.max_turn_rate > 0):
            raise ValueError(f"max_turn_rate must be a positive number, not "
                             f"{self.max_turn_rate}")

    @classmethod
    def for_model(cls, model: str, max_speed: float,
                  max_turn_rate: float | None = None) -> "SpeedLimits":
        """The limits of a movable of a manifest motion model (car-like ones do not turn in
        place)."""
        return cls(max_speed, max_turn_rate, turns_in_place=model not in CAR_MODELS)


def wrap_angle(angle: float) -> float:
    """`angle` wrapped into [-π, π)."""
    return (angle + math.pi) % (2 * math.pi) - math.pi


def distance(a: Pose, b: Pose) -> float:
    """Straight-line distance between the positions of two poses (2D or 3D)."""
    if len(a) != len(b) or len(a) not in (PLANAR, SPATIAL):
        raise ValueError(f"poses of 3 (x, y, yaw) or 7 (x, y, z, qx, qy, qz, qw) values "
                         f"expected, got {len(a)} and {len(b)}")
    return math.dist(a[:2], b[:2]) if len(a) == PLANAR else math.dist(a[:3], b[:3])


def rotation_angle(a: Pose, b: Pose) -> float:
    """The smallest rotation between two poses' orientations: the wrapped yaw difference in
    2D, the angle between the two unit quaternions in 3D (both metrics: a path's rotations
    add up to at least this)."""
    if len(a) == PLANAR:
        return abs(wrap_angle(float(b[2]) - float(a[2])))
    p, q = _unit(a[3:]), _unit(b[3:])
    dot = min(1.0, abs(sum(x * y for x, y in zip(p, q))))
    return 2.0 * math.acos(dot)


def _unit(q: Sequence[float]) -> tuple[float, ...]:
    norm = math.sqrt(sum(v * v for v in q))
    if norm == 0:
        raise ValueError("a pose has a zero quaternion")
    return tuple(v / norm for v in q)


def segment_time(a: Pose, b: Pose, limits: SpeedLimits) -> float:
    """Seconds from pose `a` to pose `b` along the segment between them."""
    moving = distance(a, b) / limits.max_speed
    if not limits.turns_in_place or limits.max_turn_rate is None:
        return moving
    return max(moving, rotation_angle(a, b) / limits.max_turn_rate)


def pose_times(path: Sequence[Pose], limits: SpeedLimits) -> list[float]:
    """When the movable reaches each pose of `path` at its limits, from 0 at the first pose
    (what the timed paths file stores, offset by the step's start)."""
    times = [0.0] if path else []
    for a, b in zip(path, path[1:]):
        step = segment_time(a, b, limits)
        if step == 0.0 and tuple(a) != tuple(b):
            step = TICK  # a turn that takes no time (a car's, or without max_turn_rate)
        times.append(times[-1] + step)
    return times


def path_time(path: Sequence[Pose], limits: SpeedLimits) -> float:
    """Seconds the whole path takes at the movable's limits (0 for fewer than two poses). For
    a car-like movable the path should be dense (OMPL's interpolated path): its segments'
    lengths then add up to the length of the curve it follows."""
    times = pose_times(path, limits)
    return times[-1] if times else 0.0


def lower_bound(start: Pose, goal: Pose, limits: SpeedLimits) -> float:
    """Seconds that any path from `start` to `goal` takes at least: the straight line at top
    speed and, for a movable that turns in place, the smallest rotation at the top turn rate
    (a path's lengths and rotations add up to at least these). Never more than
    `path_time` of such a path."""
    return segment_time(start, goal, limits)


def route_lower_bound(length: float, start: Pose, goal: Pose, limits: SpeedLimits) -> float:
    """`lower_bound`, given that any path between the two poses is at least `length` metres
    long (a route around the fixed obstacles that the caller knows to be shortest)."""
    return max(length / limits.max_speed, lower_bound(start, goal, limits))


def retime(path: Sequence[Pose], times: Sequence[float], duration: float) -> list[float]:
    """`times` of `path`'s poses stretched uniformly from the first, so the motion lasts
    `duration`: an action that lasts longer than its motion needs moves the movable slower,
    never faster. ValueError when `duration` is shorter than the motion."""
    if len(times) != len(path):
        raise ValueError(f"{len(times)} times for {len(path)} poses")
    if not times:
        return []
    needed = times[-1] - times[0]
    if duration < needed - TOLERANCE:
        raise ValueError(f"a motion of {needed:.3f} s does not fit in {duration:.3f} s "
                         "(a movable never moves faster than its limits)")
    if needed <= 0:  # the movable stands still: it holds its pose the whole time
        return list(times)
    factor = duration / needed
    return [times[0] + (t - times[0]) * factor for t in times]
