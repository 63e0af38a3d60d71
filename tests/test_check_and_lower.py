"""The checked Task and its UP lowering for the TAMP examples and for plain PDDL."""

from __future__ import annotations

from pathlib import Path

import pytest
from unified_planning.model import tamp

from tampddl.check import task as t
from tampddl.frontend import load
from tampddl.lower.up import CheckingEnvironment, checking_environment, describe_motion, lower_to_up

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
EXAMPLE_PAIRS = [
    ("doors/domain.pddl", "doors/doors-1.pddl"),
    ("doors/domain.pddl", "doors/doors-2.pddl"),
    ("doors/domain.pddl", "doors/doors-4.pddl"),
    ("maze/domain.pddl", "maze/problem.pddl"),
    ("design/doors-2.pddl", None),
]


def load_example(domain: str, problem: str | None):
    return load(EXAMPLES / domain, [EXAMPLES / problem] if problem else [])


@pytest.mark.parametrize("domain,problem", EXAMPLE_PAIRS)
def test_examples_check_clean(domain: str, problem: str | None) -> None:
    result = load_example(domain, problem)
    assert result.diagnostics == []
    assert len(result.tasks) == 1 and result.tasks[0].manifest is not None


def test_doors_task_has_motion_constraints_with_lifted_obstacles() -> None:
    task = load_example("doors/domain.pddl", "doors/doors-2.pddl").tasks[0]
    move, open_ = task.actions["move"], task.actions["open"]
    (constraint,) = move.motion
    assert constraint.movable.name == "?r" and constraint.start.name == "?from"
    assert [w.name for w in constraint.waypoints] == ["?to"]
    (obstacle,) = constraint.obstacles
    assert [v.name for v in obstacle.variables] == ["?d"]
    assert isinstance(obstacle.configuration, t.FluentTerm)
    assert open_.motion == ()
    # the path conjunct is taken out of the ordinary precondition
    assert isinstance(move.precondition, t.AndF) and len(move.precondition.parts) == 1


def test_doors_lowers_to_up_tamp_classes() -> None:
    task = load_example("doors/domain.pddl", "doors/doors-2.pddl").tasks[0]
    lowered = lower_to_up(task)
    types = lowered.types
    assert types["robot"].is_movable_type() and types["door"].is_movable_type()
    conf = types["robot-conf"]
    assert conf.is_configuration_type() and conf.size == 3
    assert conf.occupancy_map.filename.endswith("doors-2.map.yaml")
    r1 = lowered.objects["r1"]
    assert isinstance(r1, tamp.MovableObject)
    assert r1.motion_model == tamp.MotionModels.REEDSSHEPP
    assert r1.parameters["turning_radius"] == 2.0
    assert r1.footprint == [(-1, -0.5), (1, -0.5), (1, 0.5), (-1, 0.5)]
    assert lowered.objects["d0"].footprint[0] == (-0.5, -3)  # from the type's entry
    g = lowered.objects["g"]
    assert isinstance(g, tamp.ConfigurationObject) and g.configuration == (36, 26, 1.5708)
    move = lowered.actions["move"]
    assert isinstance(move, tamp.InstantaneousMotionAction)
    (waypoints,) = move.motion_constraints
    assert {o.name: str(pose) for o, pose in waypoints.obstacles.items()} == {
        "d0": "door-pose(d0)", "d1": "door-pose(d1)"}


def test_maze_door_motion_lists_every_other_movable() -> None:
    task = load_example("maze/domain.pddl", "maze/problem.pddl").tasks[0]
    lowered = lower_to_up(task)
    (waypoints,) = lowered.actions["open"].motion_constraints
    # the moving door is a parameter: UP keys obstacles by object, so every door is listed
    # and the solver skips the moving one (a movable is never an obstacle to itself)
    assert {o.name for o in waypoints.obstacles} == {"r1", "d0", "d1", "d2"}
    assert "avoiding [r1 at pose(r1)" in describe_motion(lowered.problem)


def write(folder: Path, name: str, text: str) -> Path:
    path = folder / name
    path.write_text(text)
    return path


def copy_doors_map(folder: Path) -> None:
    for name in ("doors-2.yaml", "doors-2.map.yaml", "doors-2.png"):
        (folder / name).write_bytes((EXAMPLES / "doors" / name).read_bytes())


def test_a_constant_movable_is_not_its_own_obstacle(tmp_path: Path) -> None:
    copy_doors_map(tmp_path)
    domain = write(tmp_path, "d.pddl", """(define (domain solo)
      (:requirements :typing :object-fluents :motion-constraints)
      (:types robot door - movable robot-conf - configuration)
      (:constants r1 - robot)
      (:functions (pose-of ?m - movable) - robot-conf)
      (:action move :parameters (?from ?to - robot-conf)
        :precondition (and (= (pose-of r1) ?from)
                           (path r1 ?from ?to :avoid (forall (?m - movable) (?m (pose-of ?m)))))
        :effect (assign (pose-of r1) ?to)))""")
    problem = write(tmp_path, "p.pddl", """(define (problem p) (:domain solo)
      (:map "doors-2.yaml") (:objects d0 d1 - door s g b0 b1 c0 o0 c1 o1 - robot-conf)
      (:init (= (pose-of r1) s) (= (pose-of d0) c0) (= (pose-of d1) c1))
      (:goal (= (pose-of r1) g)))""")
    result = load(domain, [problem])
    assert [d.code for d in result.diagnostics if d.is_error] == []
    lowered = lower_to_up(result.tasks[0])
    (waypoints,) = lowered.actions["move"].motion_constraints
    assert {o.name for o in waypoints.obstacles} == {"d0", "d1"}
    assert lowered.types["robot"].father == lowered.types["movable"]


def test_path_is_an_ordinary_predicate_without_motion_constraints(tmp_path: Path) -> None:
    domain = write(tmp_path, "d.pddl", """(define (domain roads) (:requirements :typing)
      (:types place) (:predicates (path ?a ?b - place) (at ?p - place))
      (:action go :parameters (?a ?b - place) :precondition (and (at ?a) (path ?a ?b))
       :effect (and (not (at ?a)) (at ?b))))""")
    problem = write(tmp_path, "p.pddl", """(define (problem r) (:domain roads)
      (:objects x y - place) (:init (at x) (path x y)) (:goal (at y)))""")
    result = load(domain, [problem])
    assert result.diagnostics == []
    task = result.tasks[0]
    assert task.actions["go"].motion == () and not task.has_motion
    lowered = lower_to_up(task)
    assert type(lowered.actions["go"]).__name__ == "InstantaneousAction"


def test_same_input_same_output() -> None:
    first = load_example("maze/domain.pddl", "maze/problem.pddl")
    second = load_example("maze/domain.pddl", "maze/problem.pddl")
    assert str(lower_to_up(first.tasks[0]).problem) == str(lower_to_up(second.tasks[0]).problem)


COSTS_DOMAIN = """(define (domain costs) (:requirements :strips :action-costs)
  (:predicates (p) (q)) (:functions (total-cost) - number (fuel) - number)
  (:action a :parameters () :precondition (p)
    :effect (and (q) (increase (total-cost) 2))))"""


@pytest.mark.parametrize("metric", ["(:metric minimize (total-cost))",
                                    "(:metric maximize (+ (fuel) 1))"])
def test_lowering_into_a_private_environment(tmp_path: Path, metric: str) -> None:
    """Action costs and metric expressions are built in the environment given, not the
    default one (UP asserts when the two are mixed)."""
    from unified_planning.environment import Environment, get_environment

    (tmp_path / "domain.pddl").write_text(COSTS_DOMAIN)
    (tmp_path / "problem.pddl").write_text(
        "(define (problem c1) (:domain costs) (:init (p) (= (total-cost) 0) (= (fuel) 3))"
        f" (:goal (q)) {metric})")
    result = load(tmp_path / "domain.pddl", [tmp_path / "problem.pddl"])
    assert result.diagnostics == []
    private = Environment()
    problem = lower_to_up(result.tasks[0], private).problem
    (quality,) = problem.quality_metrics
    assert problem.environment is private and quality.environment is private
    assert private is not get_environment()


def test_checking_environment_holds_the_fields_of_ups_environment() -> None:
    """It builds UP's fields itself (to build the factory later): a UP release that adds
    one must show here."""
    from unified_planning.engines import Factory
    from unified_planning.environment import Environment

    checking = CheckingEnvironment()
    assert set(vars(checking)) - {"_lazy_factory"} == set(vars(Environment())) - {"_factory"}
    assert isinstance(checking.factory, Factory) and checking.factory is checking.factory


@pytest.mark.parametrize("domain,problem", EXAMPLE_PAIRS)
def test_examples_lower_alike_into_the_checking_environment(domain: str,
                                                            problem: str | None) -> None:
    task = load_example(domain, problem).tasks[0]
    checked = lower_to_up(task, checking_environment()).problem
    assert checked.environment is checking_environment()
    assert str(checked) == str(lower_to_up(task).problem)
    assert checked.kind == lower_to_up(task).problem.kind
