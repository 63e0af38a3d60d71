"""Space-time collision checks of 2D bodies moving at once: contacts found when they happen,
never missed between samples, and far-apart motions checked without a shapely call."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import shapely

from tampddl.manifest.model import Geometry
from tampddl.motion import spacetime
from tampddl.motion.bodies import carrying_body
from tampddl.motion.collision2d import overlaps, rotation
from tampddl.motion.spacetime import TimedBody, contact_with_static, first_contact

ROBOT = ((-0.5, -0.3), (0.5, -0.3), (0.5, 0.3), (-0.5, 0.3))  # 1 x 0.6 m
BOX = ((-0.2, -0.2), (0.2, -0.2), (0.2, 0.2), (-0.2, 0.2))


def straight(name: str, start: tuple, goal: tuple, t0: float, t1: float,
             footprint=ROBOT) -> TimedBody:
    return TimedBody(name, footprint, [start, goal], [t0, t1])


def naive_contact(a: TimedBody, b: TimedBody, times) -> float | None:
    """A check at a fixed grid of times only: what `first_contact` must not be."""
    hits = np.flatnonzero(overlaps(placed_at(a, times), placed_at(b, times)))
    return float(times[hits[0]]) if len(hits) else None


def placed_at(body: TimedBody, times) -> np.ndarray:
    """The body's polygons at `times`, placed by `pose_at` and rotation matrices."""
    outline = np.asarray(body.footprint, dtype=float)
    rings = [outline @ rotation(yaw).T + (x, y)
             for x, y, yaw in (body.pose_at(t) for t in times)]
    return shapely.polygons(np.array(rings))


def test_pose_at_interpolates_along_the_shorter_arc_and_holds_the_ends() -> None:
    body = TimedBody("r1", ROBOT, [(0, 0, 3.0), (2, 4, -3.0)], [1.0, 3.0])
    assert body.pose_at(0.0) == (0, 0, 3.0) and body.pose_at(9.0) == pytest.approx((2, 4, -3.0))
    x, y, yaw = body.pose_at(2.0)
    assert (x, y) == pytest.approx((1, 2)) and abs(yaw) == pytest.approx(math.pi)


def test_robots_crossing_a_corridor_at_once_collide_a_second_apart_do_not() -> None:
    across = straight("r1", (-5, 0, 0), (5, 0, 0), 0.0, 5.0)  # at x = 0 at t = 2.5
    down = straight("r2", (0, 5, -math.pi / 2), (0, -5, -math.pi / 2), 0.0, 5.0)
    contact = first_contact(across, down)
    assert contact is not None and 2.0 < contact < 2.5
    later = straight("r2", (0, 5, -math.pi / 2), (0, -5, -math.pi / 2), 1.0, 6.0)
    assert first_contact(across, later) is None


def test_head_on_on_one_line_collides() -> None:
    east = straight("r1", (-5, 0, 0), (5, 0, 0), 0.0, 10.0)
    west = straight("r2", (5, 0, math.pi), (-5, 0, math.pi), 0.0, 10.0)
    contact = first_contact(east, west)  # the bodies touch at 4.5 s, 2 x 0.02 m apart at 4.48
    assert contact is not None and 4.47 < contact <= 4.5


def test_a_contact_between_two_naive_samples_is_found() -> None:
    # fast and small: at 20 m/s the boxes pass through each other within 0.04 s, between
    # samples 0.1 s apart (each 2 m from the crossing at every sample)
    a = straight("a", (-5, 0, 0), (5, 0, 0), 0.0, 0.5, BOX)
    b = straight("b", (0, -5, 0), (0, 5, 0), 0.0, 0.5, BOX)
    assert naive_contact(a, b, np.linspace(0.0, 0.5, 6)) is None
    contact = first_contact(a, b)
    assert contact is not None and 0.22 < contact <= 0.23  # overlapping from 0.23 s
    assert naive_contact(a, b, [0.25]) == 0.25  # they do overlap there


def test_a_spinning_body_is_sampled_by_its_turn_rate() -> None:
    # a long bar spinning on the spot sweeps the box beside its tip between naive samples
    bar = ((-2, -0.05), (2, -0.05), (2, 0.05), (-2, 0.05))
    spinning = TimedBody("bar", bar, [(0, 0, 0), (0, 0, 3.0)], [0.0, 1.0])
    box = ((1.6, 0.6), (1.8, 0.6), (1.8, 0.8), (1.6, 0.8))  # at angle ≈ 0.37 rad
    assert naive_contact(spinning, straight("box", (0, 0, 0), (0, 0, 0), 0, 1, box),
                         [0.0, 0.5, 1.0]) is None
    contact = contact_with_static(spinning, box, (0, 0, 0), 0.0, 1.0)
    assert contact is not None and 0.08 < contact < 0.15


def test_no_contact_a_dense_check_sees_comes_before_the_first_contact() -> None:
    rng = np.random.default_rng(0)
    found = 0
    for _ in range(30):
        a, b = (TimedBody(name, ROBOT, [tuple(p) for p in rng.uniform(-3, 3, (4, 3))],
                          sorted(rng.uniform(0, 4, 4))) for name in "ab")
        lo, hi = max(a.start, b.start), min(a.end, b.end)
        seen = naive_contact(a, b, np.linspace(lo, hi, 400)) if lo <= hi else None
        contact = first_contact(a, b)
        if seen is not None:
            found += 1
            assert contact is not None and contact <= seen
    assert found > 5  # the draws do collide, often


def test_parallel_paths_a_tenth_apart_never_collide() -> None:
    lower = straight("r1", (0, 0, 0), (10, 0, 0), 0.0, 4.0)
    upper = straight("r2", (0, 0.7, 0), (10, 0.7, 0), 0.0, 4.0)  # 0.1 m between the bodies
    assert first_contact(lower, upper, margin=0.02) is None
    assert first_contact(lower, upper, margin=0.06) == 0.0  # grown by 0.06 each they meet


def test_only_the_common_time_span_counts() -> None:
    a = straight("a", (0, 0, 0), (5, 0, 0), 0.0, 2.0)
    b = straight("b", (0, 0, 0), (-5, 0, 0), 3.0, 5.0)  # starts where a started, later
    assert first_contact(a, b) is None
    c = straight("c", (5, 0, 0), (5, 5, 0), 2.0, 4.0)  # starts at a's end pose, at its end
    assert first_contact(a, c) == 2.0


def test_a_door_closed_during_part_of_a_motion() -> None:
    robot = straight("r1", (-5, 0, 0), (5, 0, 0), 0.0, 10.0)  # at the door (x = 0) at 5 s
    door = ((-0.1, -1.0), (0.1, -1.0), (0.1, 1.0), (-0.1, 1.0))
    assert contact_with_static(robot, door, (0, 0, 0), 0.0, 4.0) is None  # open by then
    closed_at = contact_with_static(robot, door, (0, 0, 0), 4.0, 10.0)
    assert closed_at is not None and 4.3 < closed_at < 4.5
    with pytest.raises(ValueError, match="end is before the start"):
        contact_with_static(robot, door, (0, 0, 0), 3.0, 2.0)


def test_a_carried_box_collides_where_its_carrier_does_not() -> None:
    carried = Geometry(footprint=BOX, grasp=(0.7, 0.0, 0.0))
    body = carrying_body(Geometry(footprint=ROBOT), (carried,)).footprint
    carrier = straight("r1", (0, 0, 0), (4, 0, 0), 0.0, 4.0, body)
    alone = straight("r1", (0, 0, 0), (4, 0, 0), 0.0, 4.0)
    wall = ((-0.1, -1.0), (0.1, -1.0), (0.1, 1.0), (-0.1, 1.0))
    # the robot's front ends at x = 4.5, the box's at 4.9
    assert contact_with_static(alone, wall, (5.2, 0, 0), 0.0, 4.0) is None
    assert contact_with_static(carrier, wall, (5.2, 0, 0), 0.0, 4.0) is None
    assert contact_with_static(carrier, wall, (4.8, 0, 0), 0.0, 4.0) is not None
    assert contact_with_static(alone, wall, (4.8, 0, 0), 0.0, 4.0) is None


def test_far_apart_motions_make_no_shapely_call(monkeypatch: pytest.MonkeyPatch) -> None:
    a = straight("a", (0, 0, 0), (10, 0, 3.0), 0.0, 5.0)
    b = straight("b", (0, 20, 0), (10, 20, -3.0), 0.0, 5.0)
    near = straight("c", (0, 1.0, 0), (10, 1.0, 0), 0.0, 5.0)
    calls = count_calls(monkeypatch, a, b, near)
    assert first_contact(a, b) is None and calls == []
    first_contact(a, near)
    assert calls  # the counting sees the calls a close motion makes


def count_calls(monkeypatch: pytest.MonkeyPatch, *bodies: TimedBody) -> list[str]:
    """Every shapely function `spacetime` calls from now on (the bodies' outlines, made
    once, are made first)."""
    for body in bodies:
        assert body.radius > 0
    calls: list[str] = []

    class Counting:
        def __getattr__(self, name: str):
            calls.append(name)
            return getattr(shapely, name)

    monkeypatch.setattr(spacetime, "shapely", Counting())
    return calls


@pytest.mark.parametrize("poses, times, message", [
    ([(0, 0, 0)], [0.0, 1.0], "2 times for 1 poses"),
    ([], [], "at least one pose"),
    ([(0, 0), (1, 1)], [0.0, 1.0], "2D poses"),
    ([(0, 0, 0), (1, 0, 0)], [1.0, 0.0], "non-decreasing"),
    ([(0, 0, 0), (1, 0, 0)], [1.0, 1.0], "cannot jump"),
])
def test_bad_timed_paths_are_refused(poses, times, message) -> None:
    with pytest.raises(ValueError, match=message):
        TimedBody("r1", ROBOT, poses, times)


def test_the_margin_must_be_positive() -> None:
    a = straight("a", (0, 0, 0), (1, 0, 0), 0.0, 1.0)
    with pytest.raises(ValueError, match="margin must be positive"):
        first_contact(a, a, margin=0.0)
