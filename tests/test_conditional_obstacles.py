"""Conditional obstacles: `(when CONDITION OBSTACLE)` inside `:avoid`, through every stage.

The example is examples/carry: a robot picks b1, carries it through the place where b1
stood (its geometry does not move with the robot) and puts it down; carry's `:avoid` leaves
the held box out. An unconditional `:avoid` makes the same problem unsolvable.
"""

from __future__ import annotations

from pathlib import Path

import pytest
from unified_planning.model.walkers import StateEvaluator
from unified_planning.plans import ActionInstance, SequentialPlan
from unified_planning.shortcuts import SequentialSimulator, get_environment

from tampddl.abstraction.obstacle_conditions import conditions_of
from tampddl.abstraction.problem import Abstraction, Refinements, abstract_problem
from tampddl.abstraction.refinements import GroundExplanation, refinement
from tampddl.abstraction.simulate import ground_motions
from tampddl.check import task as t
from tampddl.cli import main
from tampddl.frontend import load
from tampddl.lower.up import lower_to_up
from tampddl.syntax import ast

CARRY = Path(__file__).resolve().parents[1] / "examples" / "carry"
FAST = ("--motion-timeout", "0.25", "--timeout", "60")  # failing motions cost their limit
# carry's obstacle as the example writes it, and without its condition
CONDITIONAL_LAYOUT = """(forall (?b - box)
                                                         (when (not (holding ?r ?b))
                                                               (?b (box-pose ?b)))))"""
UNCONDITIONAL = "(forall (?b - box) (?b (box-pose ?b))))"


def carry_obstacle(result) -> t.ObstacleSpec:
    (constraint,) = result.tasks[0].actions["carry"].motion if result.tasks else \
        result.domain.actions["carry"].motion
    (spec,) = constraint.obstacles
    return spec


# ------------------------------------------------------------------ syntax and checker


def test_the_condition_reaches_the_task(workspace) -> None:
    result = workspace.copy("carry").load("domain.pddl", "carry.pddl")
    assert [d.code for d in result.diagnostics] == []
    spec = carry_obstacle(result)
    assert [v.name for v in spec.variables] == ["?b"]
    assert isinstance(spec.condition, t.NotF)
    assert isinstance(spec.condition.part, t.PredAtom)
    assert spec.condition.part.predicate.name == "holding"


def test_nested_forms_are_kept_flat_with_their_scopes() -> None:
    inner = ast.Obstacle(None, None, (), None)
    when = ast.obstacle_when("C2", inner, None)
    forall = ast.obstacle_forall(("?x",), when, None)
    outer = ast.obstacle_when("C1", forall, None)
    assert outer.variables == ("?x",)
    assert [(c.formula, c.bound) for c in outer.conditions] == [("C1", 0), ("C2", 1)]


def codes_of(workspace, *edits: tuple[str, str]) -> list[tuple[str, int, int]]:
    ws = workspace.copy("carry")
    for old, new in edits:
        ws.edit("domain.pddl", old, new)
    return [(d.code, d.span.line, d.span.column)
            for d in ws.load("domain.pddl", "carry.pddl").diagnostics]


def test_a_condition_outside_its_forall_is_p009(workspace) -> None:
    found = codes_of(workspace, ("(forall (?b - box)\n", "(when (hand-empty ?b) (forall (?b - box)\n"),
                     ("(?b (box-pose ?b))))))", "(?b (box-pose ?b)))))))"))
    assert found == [("P009", 25, 68)]


@pytest.mark.parametrize("condition, expected", [
    ("(holding ?r ?q)", ("N006", 26, 76)),         # an unbound variable
    ("(holding ?b ?r)", ("T001", 26, 73)),         # arguments of the wrong types
    ("(held ?b)", ("N001", 26, 65)),               # an unknown predicate
    ("(path ?r ?from ?to)", ("P001", 26, 64)),     # no motion constraint inside a condition
])
def test_misuse_inside_a_condition(workspace, condition: str, expected: tuple) -> None:
    assert codes_of(workspace, ("(not (holding ?r ?b))", condition))[:1] == [expected]


# ------------------------------------------------------------------ UP, refinements, simulation


@pytest.fixture(scope="module")
def carry():
    get_environment().credits_stream = None
    task = load(CARRY / "domain.pddl", [CARRY / "carry.pddl"]).tasks[0]
    return lower_to_up(task)


def test_the_conditions_sit_beside_the_obstacles(carry) -> None:
    (constraint,) = carry.problem.action("carry").motion_constraints
    conditions = conditions_of(constraint)
    assert sorted(o.name for o in conditions) == ["b0", "b1", "b2"]
    assert str(conditions[carry.objects["b1"]]) == "(not holding(r, b1))"
    (move,) = carry.problem.action("move").motion_constraints
    assert conditions_of(move) == {} and len(move.obstacles) == 3


def state_where(carry, holding: str | None):
    """r1 at k1, every box where it starts, r1 holding `holding` (or nothing)."""
    problem = abstract_problem(carry.problem, Refinements())  # the simulator takes no motion
    em = problem.environment.expression_manager
    objects, fluents = carry.objects, carry.fluents
    problem.set_initial_value(em.FluentExp(fluents["pose"], [objects["r1"]]), objects["k1"])
    if holding is not None:
        problem.set_initial_value(em.FluentExp(fluents["hand-empty"], [objects["r1"]]), False)
        problem.set_initial_value(
            em.FluentExp(fluents["holding"], [objects["r1"], objects[holding]]), True)
    with SequentialSimulator(problem=problem) as simulator:
        return problem, simulator.get_initial_state()


def evaluate(carry, holding: str | None, condition, binding: dict | None = None) -> bool:
    problem, state = state_where(carry, holding)
    expression = condition.substitute(binding) if binding else condition
    return StateEvaluator(problem).evaluate(expression, state).bool_constant_value()


# r1 could not go from k1 to kd while b1 stood at p1 as an obstacle (hand empty)
def blocked_by_b1(objects) -> GroundExplanation:
    return GroundExplanation(objects["r1"], objects["k1"], (), frozenset({objects["kd"]}),
                             frozenset({(objects["b1"], objects["p1"])}))


def test_a_refinement_learned_with_b1_an_obstacle_allows_carrying_b1(carry) -> None:
    em = carry.problem.environment.expression_manager
    (constraint,) = carry.problem.action("carry").motion_constraints
    condition = refinement(constraint, blocked_by_b1(carry.objects), em)
    action = carry.problem.action("carry")
    binding = {em.ParameterExp(p): em.ObjectExp(carry.objects[a])
               for p, a in zip(action.parameters, ("r1", "k1", "kd"))}
    assert evaluate(carry, "b1", condition, binding)        # b1 held: no obstacle
    assert not evaluate(carry, "b0", condition, binding)    # b1 an obstacle where it failed


def test_the_grounded_refinement_is_the_same(carry) -> None:
    abstraction = Abstraction(carry.problem, grounded=True)
    (action,) = [a for a in abstraction.ground[0].actions
                 if str(a.name).startswith("carry") and "k1_kd" in str(a.name)]
    condition = abstraction.ground_condition(action, blocked_by_b1(carry.objects))
    assert evaluate(carry, "b1", condition) and not evaluate(carry, "b0", condition)


def test_a_plans_motions_leave_out_the_held_box(carry) -> None:
    plan = to_up_plan(carry, [("move", ("r1", "s", "k1")), ("pick", ("r1", "b1", "k1", "p1")),
                              ("carry", ("r1", "k1", "kd")), ("place", ("r1", "b1", "kd", "d"))])
    abstract = abstract_problem(carry.problem, Refinements())
    move, carried = ground_motions(carry.problem, abstract, plan)
    assert sorted(o.name for o, _ in move.obstacles) == ["b0", "b1", "b2"]
    assert sorted((o.name, c.name) for o, c in carried.obstacles) == [("b0", "p0"), ("b2", "p2")]


def to_up_plan(carry, steps) -> SequentialPlan:
    return SequentialPlan([ActionInstance(carry.problem.action(name),
                                          [carry.objects[a] for a in args])
                           for name, args in steps])


# ------------------------------------------------------------------ solve and validate


def unconditional(workspace):
    return workspace.copy("carry").edit("domain.pddl", CONDITIONAL_LAYOUT, UNCONDITIONAL)


def solve(capsys, tmp_path: Path, domain: Path, problem: Path, planner: str) -> tuple:
    plan, paths = tmp_path / "plan", tmp_path / "paths.json"
    status = main(["solve", str(domain), str(problem), "--planner", planner, *FAST,
                   "--plan-file", str(plan), "--paths-file", str(paths)])
    return status, capsys.readouterr().out.splitlines(), plan, paths


@pytest.mark.parametrize("planner", ["tamer", "tampest"])
def test_carry_solves_and_validates(capsys, tmp_path: Path, planner: str) -> None:
    domain, problem = CARRY / "domain.pddl", CARRY / "carry.pddl"
    status, lines, plan, paths = solve(capsys, tmp_path, domain, problem, planner)
    assert status == 0, lines
    assert "(carry r1 k1 kd)" in lines and "(place r1 b1 kd d)" in lines
    assert main(["validate", str(domain), str(problem), str(plan), str(paths)]) == 0
    assert capsys.readouterr().out.startswith("valid:")


@pytest.mark.parametrize("planner", ["tamer", "tampest"])
def test_without_the_condition_the_held_box_blocks_the_way(capsys, tmp_path: Path,
                                                           workspace, planner: str) -> None:
    ws = unconditional(workspace)
    status, lines, _, _ = solve(capsys, tmp_path, ws.path("domain.pddl"), ws.path("carry.pddl"),
                                planner)
    assert status == 11, lines
    assert lines[-1] == "tampddl: unsolvable (exit code 11)"


def test_validate_checks_exactly_the_obstacles_present(capsys, tmp_path: Path,
                                                       workspace) -> None:
    """The paths of the conditional carry run through p1: the unconditional domain sees b1."""
    domain, problem = CARRY / "domain.pddl", CARRY / "carry.pddl"
    status, _, plan, paths = solve(capsys, tmp_path, domain, problem, "tamer")
    assert status == 0
    ws = unconditional(workspace)
    assert main(["validate", str(ws.path("domain.pddl")), str(ws.path("carry.pddl")), str(plan),
                 str(paths)]) == 1
    assert "collides with b1" in capsys.readouterr().out


# ------------------------------------------------------------------ PDDLStream


def test_pddlstream_blocks_only_where_the_condition_holds(tmp_path: Path, capsys) -> None:
    folder = tmp_path / "ps"
    assert main(["convert", str(CARRY / "domain.pddl"), str(CARRY / "carry.pddl"), "--to",
                 "pddlstream", "-o", str(folder)]) == 0
    domain = (folder / "domain.pddl").read_text()
    assert "(:derived (blocked-carry-1 ?t3 ?r)" in domain
    assert "(not (holding ?r ?b)) (not (cfree-carry-1-1 ?t3 ?b ?v4))" in domain
    assert "(not (blocked-carry-1 ?t3 ?r))" in domain


def test_the_fluent_encoding_says_it_reads_no_condition(tmp_path: Path, capsys) -> None:
    assert main(["convert", str(CARRY / "domain.pddl"), str(CARRY / "carry.pddl"), "--to",
                 "pddlstream", "--encoding", "fluent", "-o", str(tmp_path / "ps")]) == 2
    assert f"{CARRY / 'domain.pddl'}:25:50: L002 error" in capsys.readouterr().err
    assert not (tmp_path / "ps").exists()


# ------------------------------------------------------------------ plain PDDL


def test_injected_refinements_carry_the_condition(tmp_path: Path, capsys) -> None:
    refinements = tmp_path / "refinements.json"
    refinements.write_text('[{"movable": "r1", "start": "k1", "reached": [], "sigma": ["kd"],'
                           ' "omega": [["b1", "p1"]]}]')
    assert main(["convert", str(CARRY / "domain.pddl"), str(CARRY / "carry.pddl"), "--to", "pddl",
                 "--refinements", str(refinements), "-o", str(tmp_path / "out")]) == 0
    domain = (tmp_path / "out" / "domain.pddl").read_text()
    carry = domain[domain.index("(:action carry"):domain.index("(:action place")]
    # escaped where b1 is not at p1, or where it is held and so no obstacle
    assert "(not (box-pose b1 p1)) (holding ?r b1))" in carry
