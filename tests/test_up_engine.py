"""A TAMP problem built with UP's own classes only, solved through UP's factory by name."""

from __future__ import annotations

import math
import pathlib

import pytest
from unified_planning.model.tamp import (
    ConfigurationObject, InstantaneousMotionAction, MotionModels, MovableObject, OccupancyMap,
    Waypoints,
)
from unified_planning.shortcuts import (
    BoolType, ConfigurationType, Equals, Fluent, InstantaneousAction, MovableType, OneshotPlanner,
    Problem, get_environment,
)

import tampddl.solve  # noqa: F401  registers the `tamp` meta-engine

MAP = pathlib.Path(__file__).resolve().parents[1] / "examples" / "doors" / "doors-1.map.yaml"


def user_problem() -> Problem:
    occupancy = OccupancyMap(str(MAP), (0, 0))
    robot, door = MovableType("robot"), MovableType("door")
    robot_conf = ConfigurationType("robot_conf", occupancy, 3)
    door_conf = ConfigurationType("door_conf", occupancy, 3)
    r1 = MovableObject("r1", robot, footprint=[(-1, -0.5), (1, -0.5), (1, 0.5), (-1, 0.5)],
                       motion_model=MotionModels.REEDSSHEPP, parameters={"turning_radius": 2.0})
    d0 = MovableObject("d0", door, footprint=[(-0.5, -3), (0.5, -3), (0.5, 3), (-0.5, 3)],
                       motion_model=MotionModels.SE2, parameters={})
    s = ConfigurationObject("s", robot_conf, (3.0, 26.0, -math.pi / 2))
    g = ConfigurationObject("g", robot_conf, (26.0, 26.0, math.pi / 2))
    b0 = ConfigurationObject("b0", robot_conf, (12.2, 15.0, -math.pi / 2))
    c0 = ConfigurationObject("c0", door_conf, (16.3, 15.0, 0.0))
    o0 = ConfigurationObject("o0", door_conf, (16.3, 21.0, 0.0))
    pose, door_pose = Fluent("pose", robot_conf, r=robot), Fluent("door_pose", door_conf, d=door)
    visited = Fluent("visited", BoolType(), c=robot_conf)
    move = InstantaneousMotionAction("move", r=robot, c_from=robot_conf, c_to=robot_conf)
    r, start, target = move.parameters
    move.add_precondition(Equals(pose(r), start))
    move.add_motion_constraint(Waypoints(r, start, [target], {d0: door_pose(d0)}))
    move.add_effect(pose(r), target)
    move.add_effect(visited(target), True)
    push = InstantaneousAction("open", r=robot)
    push.add_precondition(Equals(pose(push.parameter("r")), b0))
    push.add_effect(door_pose(d0), o0)
    problem = Problem("user-doors")
    problem.add_fluent(pose)
    problem.add_fluent(door_pose)
    problem.add_fluent(visited, default_initial_value=False)
    problem.add_actions([move, push])
    problem.add_objects([r1, d0, s, g, b0, c0, o0])
    problem.set_initial_value(pose(r1), s)
    problem.set_initial_value(door_pose(d0), c0)
    problem.add_goal(visited(g))
    return problem


def test_tamp_engines_exist_for_the_installed_planners() -> None:
    engines = get_environment().factory.engines
    for name in ("tamp[enhsp]", "tamp[fast-downward]", "tamp[tamer]"):
        with OneshotPlanner(name=name) as planner:
            assert planner.name.startswith("tamp[")
    assert "enhsp" in engines


@pytest.mark.parametrize("engine", ["tamp[enhsp]", "tamp[tamer]", "tampest"])
def test_user_problem_is_solved_with_motion_paths(engine: str) -> None:
    get_environment().credits_stream = None
    with OneshotPlanner(name=engine) as planner:
        result = planner.solve(user_problem(), timeout=120)
    assert result.status.name == "SOLVED_SATISFICING"
    steps = [str(a) for a in result.plan.actions]
    assert steps == ["move(r1, s, b0)", "open(r1)", "move(r1, b0, g)"]
    for instance in result.plan.actions:
        if instance.action.name == "move":
            (path,) = instance.motion_paths.values()
            assert len(path.path) >= 2 and path.path[0][:2] == pytest.approx(
                instance.actual_parameters[1].object().configuration[:2], abs=1e-3)
        else:
            assert instance.motion_paths is None
    assert int(result.metrics["refinements_learned"]) >= 1
