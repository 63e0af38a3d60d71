"""TAMPEST's CNF encoding (Glucose) against its z3 encoding: the same answers per horizon,
with and without lemmas, and plans that run; the solver chosen where each applies."""

from __future__ import annotations

from pathlib import Path

import pytest
from unified_planning.shortcuts import (BoolType, Equals, Fluent, InstantaneousAction, Not,
                                        Object, Or, Problem, UserType)

from tampddl.solve.result import Budget, Outcome
from tampddl.solve.tampest.search import Tampest, tampest_solve
from tampddl.solve.tampest.smt import Z3Steps
from tampddl.solve.tampest.cnf import CnfSteps
from tampddl.solve.tampest.encoding import Encoding, EncodingUnsupported
from test_tampest import NoMotions, delivery, lights, tour

HORIZON = 8


def both(problem: Problem) -> tuple[Tampest, CnfSteps, Z3Steps]:
    tampest = Tampest(problem, NoMotions(), Budget(60), 1.0, HORIZON)
    cnf = CnfSteps(Encoding(tampest.ground, tampest.motion_reads), HORIZON)
    z3 = Z3Steps(Encoding(tampest.ground, tampest.motion_reads))
    return tampest, cnf, z3


def answers(steps, conditions: dict | None = None) -> list[bool]:
    """Per horizon 1..HORIZON, whether the goal is reachable (no limit), with the lemma of
    `conditions` at every step (built over step 1, as TAMPEST does)."""
    result, lemma = [], None
    for h in range(1, HORIZON + 1):
        steps.add_step()
        if conditions:
            lemma = steps.lemma(conditions) if lemma is None else lemma
            steps.add_lemma(lemma, h)
        steps.add_goal(h)
        result.append(steps.check(h, None, 60))
    return result


def runs(tampest: Tampest, steps, h: int) -> bool:
    """The model's plan at horizon h runs from the initial state to the goal (UP's
    sequential simulator)."""
    from unified_planning.engines.sequential_simulator import UPSequentialSimulator

    plan = tampest.extract(steps, h)
    simulator = UPSequentialSimulator(tampest.problem)
    state = simulator.get_initial_state()
    for action in plan.actions:
        state = simulator.apply(state, action)
        if state is None:
            return False
    return simulator.is_goal(state)


PROBLEMS = {
    "lights": lambda: lights(3),
    "tour": lambda: tour(6),
    "delivery": lambda: delivery(3, 2),
    "delivery-real": lambda: delivery(3, 1, real=True),
}


@pytest.mark.parametrize("name", PROBLEMS)
def test_the_two_encodings_agree_at_every_horizon(name: str) -> None:
    tampest, cnf, z3 = both(PROBLEMS[name]())
    expected = answers(z3)
    assert answers(cnf) == expected
    assert True in expected and (name == "lights" or expected[0] is False)
    assert runs(tampest, cnf, HORIZON)  # the last check's model, at the largest horizon


def test_lemmas_mean_the_same_in_both() -> None:
    """A lemma forbidding the tour's direct moves from p0 to p3..p5 (as a refinement
    would): both encodings then need the same longer plans."""
    problem = tour(6)
    tampest, cnf, z3 = both(problem)
    at = problem.fluent("at")
    place = {str(o): o for o in problem.all_objects}
    em = problem.environment.expression_manager
    conditions = {a.name: em.Not(em.Equals(at(), place["p0"]))
                  for a in tampest.ground.actions
                  if any(a.name.endswith(f"_p{i}") for i in (3, 4, 5))}
    assert conditions
    with_lemma = answers(z3, conditions)
    assert answers(cnf, conditions) == with_lemma
    assert runs(tampest, cnf, HORIZON)


def test_a_lemma_can_make_a_horizon_impossible() -> None:
    """Forbidding every move while at p0 leaves no plan: both say so at every horizon."""
    problem = tour(4)
    tampest, cnf, z3 = both(problem)
    at = problem.fluent("at")
    p0 = next(o for o in problem.all_objects if str(o) == "p0")
    em = problem.environment.expression_manager
    conditions = {a.name: em.Not(em.Equals(at(), p0)) for a in tampest.ground.actions}
    assert answers(cnf, conditions) == [False] * HORIZON
    assert answers(z3, conditions) == [False] * HORIZON


def test_counter_values_stay_within_the_type_bounds() -> None:
    """`carried` is an Int in [0, 10]: its one-hot values are cut there, not at the
    horizon's reach."""
    tampest, cnf, _ = both(delivery(3, 2))
    carried = next(f for f in cnf.domains if str(f) == "carried")
    assert [int(v) for v in cnf.domains[carried]] == list(range(0, 9))  # 8 steps of +1


def test_auto_picks_the_sat_solver_where_it_applies_and_z3_else() -> None:
    finite = Tampest(delivery(3, 2), NoMotions(), Budget(60), 1.0, HORIZON)
    assert isinstance(finite.new_steps(), CnfSteps)
    halves = Tampest(delivery(3, 1, real=True, size=0.5), NoMotions(), Budget(60), 1.0,
                     HORIZON)
    assert isinstance(halves.new_steps(), Z3Steps)
    asked = Tampest(delivery(3, 1, real=True, size=0.5), NoMotions(), Budget(60), 1.0,
                    HORIZON, "sat")
    with pytest.raises(EncodingUnsupported):
        asked.new_steps()
    chosen = Tampest(delivery(3, 2), NoMotions(), Budget(60), 1.0, HORIZON, "z3")
    assert isinstance(chosen.new_steps(), Z3Steps)


@pytest.mark.parametrize("solver", ["sat", "z3"])
def test_both_solvers_solve_the_capacity_problem(solver: str) -> None:
    result = tampest_solve(delivery(3, 2), NoMotions(), timeout=30, sat_solver=solver)
    assert result.outcome is Outcome.SOLVED and len(result.plan.actions) == 6


def test_a_disjunctive_precondition_and_object_equality() -> None:
    """`(or (= (at) p1) (= (at) p2))`-style conditions and equality between two changing
    object fluents (Tseitin literals) mean the same in both encodings."""
    place = UserType("place")
    at, other = Fluent("at", place), Fluent("other", place)
    met = Fluent("met", BoolType())
    places = [Object(f"p{i}", place) for i in range(4)]
    move = InstantaneousAction("move", a=place, b=place)
    move.add_precondition(Equals(at, move.a))
    move.add_effect(at, move.b)
    shift = InstantaneousAction("shift", a=place)
    shift.add_precondition(Or(Equals(at, places[1]), Equals(at, places[2])))
    shift.add_effect(other, shift.a)
    meet = InstantaneousAction("meet")
    meet.add_precondition(Equals(at, other))
    meet.add_precondition(Not(Equals(at, places[0])))
    meet.add_effect(met, True)
    problem = Problem("meeting")
    problem.add_objects(places)
    problem.add_fluent(at, default_initial_value=places[0])
    problem.add_fluent(other, default_initial_value=places[3])
    problem.add_fluent(met, default_initial_value=False)
    problem.add_actions([move, shift, meet])
    problem.add_goal(met)
    problem.add_goal(Equals(other, places[2]))
    tampest, cnf, z3 = both(problem)
    expected = answers(z3)
    assert answers(cnf) == expected and True in expected and expected[0] is False
    assert runs(tampest, cnf, HORIZON)


def marking(mark_first: bool) -> Problem:
    """Mark each of three places, moving along p0 → p1 → p2: `mark` reads where the robot
    is, `move` changes it."""
    place = UserType("place")
    at = Fluent("at", place)
    marked = Fluent("marked", BoolType(), p=place)
    next_to = Fluent("next", BoolType(), a=place, b=place)
    mark = InstantaneousAction("mark", p=place)
    mark.add_precondition(Equals(at, mark.p))
    mark.add_effect(marked(mark.p), True)
    move = InstantaneousAction("move", a=place, b=place)
    move.add_precondition(Equals(at, move.a))
    move.add_precondition(next_to(move.a, move.b))
    move.add_effect(at, move.b)
    problem = Problem("marking")
    places = [Object(f"p{i}", place) for i in range(3)]
    problem.add_objects(places)
    problem.add_fluent(at, default_initial_value=places[0])
    problem.add_fluent(marked, default_initial_value=False)
    problem.add_fluent(next_to, default_initial_value=False)
    for a, b in zip(places, places[1:]):
        problem.set_initial_value(next_to(a, b), True)
    problem.add_actions([mark, move] if mark_first else [move, mark])
    for item in places:
        problem.add_goal(marked(item))
    return problem


@pytest.mark.parametrize("solver", ["sat", "z3"])
def test_a_reader_shares_a_step_with_a_later_writer_only(solver: str) -> None:
    """∃-step: with `mark` before `move` in the step order, marking a place and leaving it
    share a step (3 steps for 5 actions); with `move` first, they cannot (5 steps). The plan
    lists each step's actions in that order, so it runs."""
    for mark_first, steps in [(True, 3), (False, 5)]:
        result = tampest_solve(marking(mark_first), NoMotions(), timeout=30, sat_solver=solver)
        assert result.outcome is Outcome.SOLVED and result.statistics.horizon == steps
        assert [a.action.name for a in result.plan.actions] == [
            "mark", "move", "mark", "move", "mark"]


def test_constants_inside_disjunctions_and_implications() -> None:
    """A static fluent inside `or`, `implies` and `iff` is a constant for the CNF (true
    here, and false under a negation): both encodings agree, and the plan runs."""
    from unified_planning.shortcuts import Iff, Implies

    flag, ready, done = (Fluent(n, BoolType()) for n in ("flag", "ready", "done"))
    prepare = InstantaneousAction("prepare")
    prepare.add_effect(ready, True)
    finish = InstantaneousAction("finish")
    finish.add_precondition(Or(flag, done))  # flag is static and true
    finish.add_precondition(Or(Not(flag), ready))  # so this needs ready
    finish.add_precondition(Implies(flag, ready))
    finish.add_precondition(Iff(flag, ready))
    finish.add_effect(done, True)
    problem = Problem("constants")
    for fluent in (flag, ready, done):
        problem.add_fluent(fluent, default_initial_value=False)
    problem.set_initial_value(flag, True)
    problem.add_actions([prepare, finish])
    problem.add_goal(done)
    tampest, cnf, z3 = both(problem)
    expected = answers(z3)
    assert answers(cnf) == expected and expected[:2] == [False, True]
    assert runs(tampest, cnf, HORIZON)
