"""Refinements as UP preconditions, the abstract problem, and grounding plan motions,
with real task planners."""

from __future__ import annotations

from pathlib import Path

import pytest
from unified_planning.model.walkers import StateEvaluator
from unified_planning.plans import ActionInstance
from unified_planning.shortcuts import SequentialSimulator, get_environment

from tampddl.frontend import load
from tampddl.lower.up import lower_to_up
from tampddl.abstraction.problem import Refinements, abstract_problem, is_motion_problem
from tampddl.abstraction.refinements import GroundExplanation, refinement
from tampddl.abstraction.simulate import PlanInvalid, ground_motions
from tampddl.solve.task_planner import SOLVED, TaskPlanner

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


@pytest.fixture(scope="module")
def doors():
    get_environment().credits_stream = None
    task = load(EXAMPLES / "doors" / "domain.pddl", [EXAMPLES / "doors" / "doors-2.pddl"]).tasks[0]
    return lower_to_up(task)


def blocked_by_d0(o, start: str = "s") -> GroundExplanation:
    """r1 cannot get from `start` to b1 or g while d0 is closed."""
    return GroundExplanation(o["r1"], o[start], (), frozenset({o["b1"], o["g"]}),
                             frozenset({(o["d0"], o["c0"])}))


def holds(problem, action_name: str, args: tuple[str, ...], objects, condition) -> bool:
    """Evaluate `condition` of `action_name(args)` in the initial state of `problem`."""
    action = problem.action(action_name)
    em = get_environment().expression_manager
    binding = {em.ParameterExp(p): em.ObjectExp(objects[a]) for p, a in zip(action.parameters, args)}
    with SequentialSimulator(problem=problem) as simulator:
        state = simulator.get_initial_state()
    return StateEvaluator(problem).evaluate(condition.substitute(binding), state).bool_constant_value()


def test_refinement_rules_out_exactly_the_explained_groundings(doors) -> None:
    problem, objects = doors.problem, doors.objects
    em = get_environment().expression_manager
    (constraint,) = problem.action("move").motion_constraints
    condition = refinement(constraint, blocked_by_d0(objects), em)
    abstract = abstract_problem(problem, Refinements())
    assert not holds(abstract, "move", ("r1", "s", "g"), objects, condition)
    assert not holds(abstract, "move", ("r1", "s", "b1"), objects, condition)
    assert holds(abstract, "move", ("r1", "s", "b0"), objects, condition)  # not in σ
    assert holds(abstract, "move", ("r1", "b0", "g"), objects, condition)  # another start


def test_an_obstacle_the_constraint_does_not_avoid_makes_it_true(doors) -> None:
    problem, objects = doors.problem, doors.objects
    em = get_environment().expression_manager
    (constraint,) = problem.action("move").motion_constraints
    explanation = GroundExplanation(objects["r1"], objects["s"], (), frozenset({objects["g"]}),
                                    frozenset({(objects["r1"], objects["s"])}))
    assert refinement(constraint, explanation, em).is_true()


def test_abstract_problem_has_no_motion_and_carries_the_refinements(doors) -> None:
    refinements = Refinements()
    assert refinements.add(blocked_by_d0(doors.objects))
    assert not refinements.add(blocked_by_d0(doors.objects))  # known already
    abstract = abstract_problem(doors.problem, refinements)
    assert is_motion_problem(doors.problem) and not is_motion_problem(abstract)
    assert len(abstract.action("move").preconditions) == 2
    assert len(abstract.action("open").preconditions) == 1
    assert set(map(str, abstract.fluents)) == set(map(str, doors.problem.fluents))


@pytest.mark.parametrize("planner", ["fast-downward", "enhsp", "tamer"])
def test_task_planners_respect_refinements(doors, planner: str) -> None:
    objects = doors.objects
    refinements = Refinements()
    for start in ("s", "b0"):
        refinements.add(blocked_by_d0(objects, start))
    abstract = abstract_problem(doors.problem, refinements)
    result = TaskPlanner(planner).solve(abstract, timeout=60)
    assert result.status in SOLVED
    steps = [(a.action.name, tuple(str(p) for p in a.actual_parameters)) for a in result.plan.actions]
    assert ("open", ("r1", "d0")) in steps  # d0 must be opened before r1 can go on
    motions = ground_motions(doors.problem, abstract, result.plan)
    assert all(m.movable.name == "r1" for m in motions)
    assert all(dict((o.name, c.name) for o, c in m.obstacles)["d0"] in ("c0", "o0")
               for m in motions)


def test_an_inapplicable_plan_is_reported(doors) -> None:
    abstract = abstract_problem(doors.problem, Refinements())
    from unified_planning.plans import SequentialPlan
    bad = SequentialPlan([ActionInstance(abstract.action("open"),
                                         (doors.objects["r1"], doors.objects["d0"]))])
    with pytest.raises(PlanInvalid):
        ground_motions(doors.problem, abstract, bad)


def test_grounded_refinements_reduce_to_literals_and_map_back(doors) -> None:
    from tampddl.abstraction.problem import Abstraction

    objects = doors.objects
    refinements = Refinements()
    for start in ("s", "b0"):
        refinements.add(blocked_by_d0(objects, start))
    abstraction = Abstraction(doors.problem, grounded=True)
    ground, map_back = abstraction.for_planner(refinements)
    assert all(not a.parameters for a in ground.actions)
    move_s_g = ground.action("move_r1_s_g")
    # on this ground action the refinement is one literal: d0 is not closed
    assert str(move_s_g.preconditions[-1]) == "(not (door-pose(d0) == c0))"
    result = TaskPlanner("fast-downward").solve(ground, timeout=60)
    plan = result.plan.replace_action_instances(map_back)
    steps = [(a.action.name, tuple(map(str, a.actual_parameters))) for a in plan.actions]
    assert ("open", ("r1", "d0")) in steps
    assert ground_motions(doors.problem, abstraction.lifted, plan)


def proven_blocked_by_d0(o) -> GroundExplanation:
    """Proven: from s or b0 (d0's side), r1 reaches neither b1 nor g while d0 is closed."""
    return GroundExplanation(o["r1"], o["s"], (), frozenset({o["b1"], o["g"]}),
                             frozenset({(o["d0"], o["c0"])}), frozenset({o["s"], o["b0"]}))


def test_a_proven_refinement_covers_every_start_of_its_component(doors) -> None:
    problem, objects = doors.problem, doors.objects
    em = get_environment().expression_manager
    (constraint,) = problem.action("move").motion_constraints
    condition = refinement(constraint, proven_blocked_by_d0(objects), em)
    abstract = abstract_problem(problem, Refinements())
    for start in ("s", "b0"):  # one explanation, both starts
        assert not holds(abstract, "move", ("r1", start, "g"), objects, condition)
        assert not holds(abstract, "move", ("r1", start, "b1"), objects, condition)
    assert holds(abstract, "move", ("r1", "b1", "g"), objects, condition)  # not a start
    assert holds(abstract, "move", ("r1", "s", "b0"), objects, condition)  # not in σ


def test_proven_refinements_survive_a_restart_and_sampled_ones_do_not(doors) -> None:
    refinements = Refinements()
    refinements.add(blocked_by_d0(doors.objects))
    refinements.add(proven_blocked_by_d0(doors.objects))
    assert not refinements.all_proven
    refinements.clear()
    assert refinements.explanations == [proven_blocked_by_d0(doors.objects)]
    assert refinements.all_proven


def test_grounded_and_lemma_backends_take_the_proven_form(doors) -> None:
    from tampddl.abstraction.problem import Abstraction

    objects = doors.objects
    refinements = Refinements()
    refinements.add(proven_blocked_by_d0(objects))
    abstraction = Abstraction(doors.problem, grounded=True)
    ground, _ = abstraction.for_planner(refinements)
    for start in ("s", "b0"):
        move = ground.action(f"move_r1_{start}_g")
        assert str(move.preconditions[-1]) == "(not (door-pose(d0) == c0))"
    assert len(ground.action("move_r1_b1_g").preconditions) == \
        len(abstraction.ground[0].action("move_r1_b1_g").preconditions)


def test_proven_refinements_round_trip_through_json(doors) -> None:
    from tampddl.abstraction.refinements import explanation_to_json, explanations_from_json

    explanation = proven_blocked_by_d0(doors.objects)
    document = explanation_to_json(explanation)
    assert document["starts"] == ["b0", "s"]
    assert explanations_from_json([document], doors.problem) == [explanation]
    sampled = explanation_to_json(blocked_by_d0(doors.objects))
    assert "starts" not in sampled
    assert explanations_from_json([sampled], doors.problem)[0].starts is None


def test_motions_carry_their_own_problems_objects(workspace) -> None:
    """Two problems in one process with a robot of the same name and type but another
    footprint: UP shares the object expression, and the motions of the second problem must
    still carry the second robot's footprint (the motion layer reads it from there)."""
    from unified_planning.plans import SequentialPlan

    from tampddl.solve.motion_oracle import geometry

    first = load(EXAMPLES / "doors" / "domain.pddl", [EXAMPLES / "doors" / "doors-1.pddl"])
    lower_to_up(first.tasks[0])
    workspace.copy("doors").edit("doors-1.yaml", "[[-1, -0.5], [1, -0.5], [1, 0.5], [-1, 0.5]]",
                                 "[[-0.4, -0.4], [0.4, -0.4], [0.4, 0.4], [-0.4, 0.4]]")
    second = lower_to_up(workspace.load("domain.pddl", "doors-1.pddl").tasks[0]).problem
    abstract = abstract_problem(second, Refinements())
    objects = {o.name: o for o in second.all_objects}
    plan = SequentialPlan([ActionInstance(abstract.action("move"),
                                          (objects["r1"], objects["s"], objects["b0"])),
                           ActionInstance(abstract.action("open"), (objects["r1"], objects["d0"])),
                           ActionInstance(abstract.action("move"),
                                          (objects["r1"], objects["b0"], objects["g"]))])
    motions = ground_motions(second, abstract, plan)
    assert motions and all(geometry(m.movable).footprint[0] == (-0.4, -0.4) for m in motions)
