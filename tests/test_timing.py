"""Motion time from speed limits: per segment, along a path, the lower bounds that hold for
every path, and stretching a motion to a longer action."""

from __future__ import annotations

import math
import random

import pytest

from tampddl.motion.timing import (
    SpeedLimits, lower_bound, path_time, pose_times, retime, route_lower_bound,
)

TURNING = SpeedLimits(max_speed=2.0, max_turn_rate=0.5, turns_in_place=True)
CAR = SpeedLimits.for_model("reeds-shepp", max_speed=2.0, max_turn_rate=0.5)


def yaw_quaternion(yaw: float) -> tuple[float, float, float, float]:
    return (0.0, 0.0, math.sin(yaw / 2), math.cos(yaw / 2))


def test_a_movable_that_turns_in_place_takes_the_longer_of_moving_and_turning() -> None:
    assert path_time([(0, 0, 0), (4, 0, 0)], TURNING) == pytest.approx(2.0)  # moving
    assert path_time([(0, 0, 0), (1, 0, 2.0)], TURNING) == pytest.approx(4.0)  # turning
    free_turns = SpeedLimits(2.0, None, True)
    assert path_time([(0, 0, 0), (1, 0, 2.0)], free_turns) == pytest.approx(0.5)


def test_yaw_differences_go_the_short_way_round() -> None:
    # from 3.0 to -3.0 rad is 0.283 rad across π, not 6 rad
    assert path_time([(0, 0, 3.0), (0, 0, -3.0)], TURNING) == pytest.approx(
        (2 * math.pi - 6.0) / 0.5)


def test_a_car_drives_its_path_length_and_turns_along_it() -> None:
    arc = [(2 * math.sin(a), 2 - 2 * math.cos(a), a) for a in
           [i * math.pi / 200 for i in range(101)]]  # a quarter circle of radius 2
    assert path_time(arc, CAR) == pytest.approx(math.pi / 2, rel=1e-4)  # π m at 2 m/s
    assert not CAR.turns_in_place and SpeedLimits.for_model("se2", 1.0).turns_in_place


def test_3d_poses_use_the_distance_in_space_and_the_quaternion_angle() -> None:
    a = (0, 0, 0, *yaw_quaternion(0.0))
    b = (0, 0, 1, *yaw_quaternion(1.5))
    assert path_time([a, b], SpeedLimits(2.0, 0.5)) == pytest.approx(3.0)
    flipped = (0, 0, 1, *(-q for q in yaw_quaternion(1.5)))  # the same orientation
    assert path_time([a, flipped], SpeedLimits(2.0, 0.5)) == pytest.approx(3.0)
    assert path_time([a, b], SpeedLimits(2.0, None)) == pytest.approx(0.5)


def test_pose_times_are_cumulative_from_zero() -> None:
    path = [(0, 0, 0), (2, 0, 0), (2, 0, 1.0), (2, 0, 1.0)]
    assert pose_times(path, TURNING) == pytest.approx([0.0, 1.0, 3.0, 3.0])
    assert pose_times([], TURNING) == [] and path_time([(1, 2, 3)], TURNING) == 0.0


@pytest.mark.parametrize("limits", [TURNING, CAR, SpeedLimits(1.0, 2.0, True)])
def test_the_lower_bound_never_exceeds_the_time_of_a_path(limits: SpeedLimits) -> None:
    rng = random.Random(0)
    for _ in range(200):
        path = [(rng.uniform(-5, 5), rng.uniform(-5, 5), rng.uniform(-4, 4))
                for _ in range(rng.randint(2, 8))]
        bound = lower_bound(path[0], path[-1], limits)
        assert bound <= path_time(path, limits) + 1e-9
        length = sum(math.dist(a[:2], b[:2]) for a, b in zip(path, path[1:]))
        assert route_lower_bound(length, path[0], path[-1], limits) <= \
            path_time(path, limits) + 1e-9


def test_the_lower_bound_of_3d_poses_holds_for_paths_through_other_orientations() -> None:
    rng = random.Random(1)
    limits = SpeedLimits(1.0, 0.3)
    for _ in range(100):
        path = [(rng.uniform(-2, 2), rng.uniform(-2, 2), rng.uniform(0, 2),
                 *(rng.gauss(0, 1) for _ in range(4))) for _ in range(rng.randint(2, 6))]
        assert lower_bound(path[0], path[-1], limits) <= path_time(path, limits) + 1e-9


def test_a_known_route_raises_the_bound_and_turning_still_counts() -> None:
    assert route_lower_bound(10.0, (0, 0, 0), (4, 0, 0), TURNING) == pytest.approx(5.0)
    assert route_lower_bound(1.0, (0, 0, 0), (1, 0, 3.0), TURNING) == pytest.approx(6.0)


def test_retime_stretches_uniformly_and_never_speeds_up() -> None:
    path = [(0, 0, 0), (2, 0, 0), (2, 0, 1.0)]
    times = [10.0, 11.0, 13.0]
    assert retime(path, times, 6.0) == pytest.approx([10.0, 12.0, 16.0])
    assert retime(path, times, 3.0) == pytest.approx(times)
    with pytest.raises(ValueError, match="does not fit"):
        retime(path, times, 2.9)
    assert retime([(0, 0, 0), (0, 0, 0)], [4.0, 4.0], 5.0) == [4.0, 4.0]  # standing still
    with pytest.raises(ValueError, match="2 times for 3 poses"):
        retime(path, times[:2], 5.0)


@pytest.mark.parametrize("speed, turn", [(0.0, None), (-1.0, None), (math.inf, None),
                                         (1.0, 0.0), (1.0, math.nan)])
def test_limits_must_be_positive(speed: float, turn) -> None:
    with pytest.raises(ValueError, match="must be a positive number"):
        SpeedLimits(speed, turn)


def test_poses_of_other_sizes_are_refused() -> None:
    with pytest.raises(ValueError, match="poses of 3"):
        path_time([(0, 0), (1, 1)], TURNING)


def test_a_turn_that_takes_no_time_still_moves_the_clock() -> None:
    """A car's path may start with a tiny turn on the spot (OMPL's interpolation): the
    timed body must not see two poses at one time."""
    from tampddl.motion.spacetime import TimedBody
    from tampddl.motion.timing import TICK

    car = SpeedLimits.for_model("reeds-shepp", 1.0)
    path = [(143.1, 45.0, 0.0), (143.1, 45.0, 0.0071), (144.1, 45.0, 0.0071)]
    times = pose_times(path, car)
    assert times[1] == TICK and abs(times[2] - (TICK + 1.0)) < 1e-9
    assert path_time(path, car) == times[-1]
    TimedBody("r1", ((-1, -1), (1, -1), (1, 1), (-1, 1)), path, times)  # no ValueError
