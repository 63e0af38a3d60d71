"""TAMPEST (`--planner tampest`): real z3, real OMPL, real files, every plan validated."""

from __future__ import annotations

import json
import multiprocessing
from pathlib import Path

import pytest
from unified_planning.shortcuts import (GE, LT, BoolType, Equals, Fluent, InstantaneousAction,
                                        IntType, Not, Object, Problem, RealType, UserType)

from tampddl.cli import main
from tampddl.solve.result import Outcome
from tampddl.solve.result import Budget
from tampddl.solve.tampest.search import Tampest, tampest_solve
from tampddl.solve.tampest.encoding import Counter, Encoding

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
DOORS = EXAMPLES / "doors"
FAST = ("--motion-timeout", "0.25", "--timeout", "60")  # failing motions cost their limit


def solve_and_validate(capsys, tmp_path: Path, domain: Path, problem: Path) -> dict:
    plan, paths, stats = tmp_path / "plan", tmp_path / "paths.json", tmp_path / "stats.json"
    status = main(["solve", str(domain), str(problem), "--planner", "tampest", *FAST,
                   "--plan-file", str(plan), "--paths-file", str(paths),
                   "--stats-file", str(stats)])
    lines = capsys.readouterr().out.splitlines()
    assert status == 0, lines
    assert lines[-1] == "tampddl: solved (exit code 0)"
    assert main(["validate", str(domain), str(problem), str(plan), str(paths)]) == 0
    assert capsys.readouterr().out.startswith("valid:")
    return json.loads(stats.read_text())


@pytest.mark.parametrize("domain, problem", [
    (DOORS / "domain.pddl", DOORS / "doors-1.pddl"),
    (DOORS / "domain.pddl", DOORS / "doors-2.pddl"),
    (EXAMPLES / "design" / "doors-2.pddl", EXAMPLES / "design" / "doors-2.pddl"),
    (EXAMPLES / "maze" / "domain.pddl", EXAMPLES / "maze" / "problem.pddl"),
], ids=["doors-1", "doors-2", "design-doors-2", "maze"])
def test_examples_are_solved_and_validate(capsys, tmp_path: Path, domain: Path,
                                          problem: Path) -> None:
    stats = solve_and_validate(capsys, tmp_path, domain, problem)
    assert stats["planner"] == "tampest" and stats["refinements_learned"] > 0


def test_one_solver_per_motion_round_however_many_refinements(capsys, tmp_path: Path) -> None:
    stats = solve_and_validate(capsys, tmp_path, DOORS / "domain.pddl", DOORS / "doors-2.pddl")
    assert stats["motion_time_limit_doublings"] == 0
    assert stats["solver_instances"] == 1  # refinements and horizon steps reuse it
    assert stats["refinements_learned"] >= 2 and stats["horizon"] >= 5
    assert stats["solver_checks"] > 1 and stats["solver_checks"] == stats["task_planner_calls"]


class NoMotions:
    """An oracle for problems without motion: TAMPEST is then a plain SMT planner."""

    def check(self, motion, time_limit):
        raise AssertionError("a problem without motion asked for one")


def lights(count: int) -> Problem:
    light = UserType("light")
    on = Fluent("on", BoolType(), l=light)
    switch = InstantaneousAction("switch", l=light)
    switch.add_precondition(Not(on(switch.l)))
    switch.add_effect(on(switch.l), True)
    problem = Problem("lights")
    problem.add_fluent(on, default_initial_value=False)
    problem.add_action(switch)
    for index in range(count):
        item = Object(f"l{index}", light)
        problem.add_object(item)
        problem.add_goal(on(item))
    return problem


def test_independent_actions_share_a_step() -> None:
    result = tampest_solve(lights(3), NoMotions(), timeout=30)
    assert result.outcome is Outcome.SOLVED
    assert sorted(str(a) for a in result.plan.actions) == ["switch(l0)", "switch(l1)",
                                                            "switch(l2)"]
    assert result.statistics.horizon == 1  # three actions, one step
    assert result.statistics.solver_instances == 1


def delivery(parcels: int, capacity: int, real: bool = False, size: float = 1) -> Problem:
    """Delivery-style capacity: load parcels while the count is below the capacity, unload
    them all at once; numeric preconditions, increase and assign. `real`: unbounded real
    fluents, as PDDL's `number` is lowered; `size`: what one parcel adds to the count."""
    parcel = UserType("parcel")
    loaded = Fluent("loaded", BoolType(), p=parcel)
    delivered = Fluent("delivered", BoolType(), p=parcel)
    carried = Fluent("carried", RealType() if real else IntType(0, 10))
    room = Fluent("capacity", RealType() if real else IntType(0, 10))
    load = InstantaneousAction("load", p=parcel)
    load.add_precondition(Not(loaded(load.p)))
    load.add_precondition(Not(delivered(load.p)))
    load.add_precondition(LT(carried, room))
    load.add_effect(loaded(load.p), True)
    load.add_increase_effect(carried, size)
    drop = InstantaneousAction("drop", p=parcel)
    drop.add_precondition(loaded(drop.p))
    drop.add_precondition(GE(carried, size))
    drop.add_effect(loaded(drop.p), False)
    drop.add_effect(delivered(drop.p), True)
    drop.add_decrease_effect(carried, size)
    problem = Problem("delivery")
    problem.add_fluent(loaded, default_initial_value=False)
    problem.add_fluent(delivered, default_initial_value=False)
    problem.add_fluent(carried, default_initial_value=0)
    problem.add_fluent(room, default_initial_value=capacity)
    problem.add_actions([load, drop])
    for index in range(parcels):
        item = Object(f"p{index}", parcel)
        problem.add_object(item)
        problem.add_goal(delivered(item))
    return problem


def test_numeric_capacity_is_respected() -> None:
    result = tampest_solve(delivery(3, 2), NoMotions(), timeout=30)
    assert result.outcome is Outcome.SOLVED
    carried = 0
    for action in result.plan.actions:
        carried += 1 if action.action.name == "load" else -1
        assert 0 <= carried <= 2
    assert len(result.plan.actions) == 6


def encoding(problem: Problem) -> Encoding:
    tampest = Tampest(problem, NoMotions(), Budget(30), 1.0, 30)
    return Encoding(tampest.ground, tampest.motion_reads)


def respects_capacity(result, capacity: int) -> bool:
    carried = [0]
    for action in result.plan.actions:
        carried.append(carried[-1] + (1 if action.action.name == "load" else -1))
    return min(carried) >= 0 and max(carried) <= capacity


def test_an_integral_real_count_is_a_bounded_counter_for_the_finite_solver() -> None:
    problem = delivery(3, 2, real=True)
    assert encoding(problem).finite  # z3's QF_FD, which answers unknown on unbounded Ints
    result = tampest_solve(problem, NoMotions(), timeout=30)
    assert result.outcome is Outcome.SOLVED and respects_capacity(result, 2)
    assert len(result.plan.actions) == 6


def test_a_fractional_count_keeps_the_smt_solver() -> None:
    problem = delivery(3, 1, real=True, size=0.5)  # two parcels fit at once
    assert not encoding(problem).finite
    result = tampest_solve(problem, NoMotions(), timeout=30)
    assert result.outcome is Outcome.SOLVED and respects_capacity(result, 2)


def test_counter_bounds_widen_with_the_steps() -> None:
    assert Counter(low=0, high=4, up=2, down=1).bounds(0) == (0, 4)
    assert Counter(low=0, high=4, up=2, down=1).bounds(3) == (-3, 10)


def test_a_counter_reaches_its_widest_value_at_the_last_step() -> None:
    """Three increases of 2 reach 6 in three steps: the bounds of state 3 allow it (state
    1's bounds copied to every step would not)."""
    count = Fluent("count", RealType())
    add = InstantaneousAction("add")
    add.add_increase_effect(count, 2)
    problem = Problem("counting")
    problem.add_fluent(count, default_initial_value=0)
    problem.add_action(add)
    problem.add_goal(GE(count, 6))
    assert encoding(problem).finite
    result = tampest_solve(problem, NoMotions(), timeout=30)
    assert result.outcome is Outcome.SOLVED and len(result.plan.actions) == 3
    assert result.statistics.horizon == 3


def test_too_short_a_horizon_is_reported() -> None:
    result = tampest_solve(delivery(3, 1), NoMotions(), timeout=30, horizon=3)
    assert result.outcome is Outcome.UNSOLVED and "at most 3 steps" in result.message


def tour(count: int) -> Problem:
    """Visit `count` places, one move per step: below count - 1 steps a pigeonhole problem,
    hard for the SAT solver to refute, so that short horizons are given up."""
    place = UserType("place")
    at = Fluent("at", place)
    visited = Fluent("visited", BoolType(), p=place)
    move = InstantaneousAction("move", a=place, b=place)
    move.add_precondition(Equals(at, move.a))
    move.add_precondition(Not(visited(move.b)))
    move.add_effect(at, move.b)
    move.add_effect(visited(move.b), True)
    problem = Problem("tour")
    places = [Object(f"p{index}", place) for index in range(count)]
    problem.add_objects(places)
    problem.add_fluent(at, default_initial_value=places[0])
    problem.add_fluent(visited, default_initial_value=False)
    problem.set_initial_value(visited(places[0]), True)
    problem.add_action(move)
    for item in places:
        problem.add_goal(visited(item))
    return problem


def schedule(result) -> tuple[int, int, int]:
    statistics = result.statistics
    return statistics.horizon, statistics.solver_checks, statistics.horizons_skipped


def test_given_up_horizons_leave_later_ones_unchecked_and_the_plan_is_found() -> None:
    result = tampest_solve(tour(10), NoMotions(), timeout=60)
    assert result.outcome is Outcome.SOLVED
    moves = [str(a.actual_parameters[1]) for a in result.plan.actions]
    assert len(moves) == 9 and sorted(moves) == sorted(f"p{i}" for i in range(1, 10))
    horizon, checks, skipped = schedule(result)
    assert skipped >= 1 and horizon >= 9
    assert checks < horizon  # after a horizon given up, not every one is checked


def test_the_schedule_counts_z3_work_not_seconds() -> None:
    """Horizons are given up after a number of SAT conflicts, so two runs from the same
    state give up the same ones and find their plan at the same horizon, whatever the
    machine's load. Each run is a fork of this process: z3's context, shared by a process's
    runs, has otherwise seen other terms by the second run, which changes its search."""
    with multiprocessing.get_context("fork").Pool(1, maxtasksperchild=1) as pool:
        first, second = pool.map(tour_schedule, [10, 10], chunksize=1)
    assert first == second and first[2] >= 1


def tour_schedule(count: int) -> tuple[int, int, int]:
    return schedule(tampest_solve(tour(count), NoMotions(), timeout=60))


@pytest.mark.parametrize("solver, places, horizon",
                         [("z3", 10, 7), ("z3", 10, 8), ("sat", 12, 9), ("sat", 12, 10)])
def test_the_largest_horizon_is_checked_to_the_end_even_after_skips(solver: str, places: int,
                                                                   horizon: int) -> None:
    """n places need n - 1 moves: horizons below are given up or proven impossible, and
    the largest one, checked without a conflict limit, proves that none fits (Glucose
    refutes short tours faster than z3, so it gets more places)."""
    result = tampest_solve(tour(places), NoMotions(), timeout=60, horizon=horizon,
                           sat_solver=solver)
    assert result.outcome is Outcome.UNSOLVED and f"at most {horizon} steps" in result.message
    assert result.statistics.horizons_skipped >= 1


def test_conditional_effects_are_rejected_clearly() -> None:
    problem = lights(1)
    action, on = problem.action("switch"), problem.fluent("on")
    action.add_effect(on(action.l), False, condition=on(action.l))
    result = tampest_solve(problem, NoMotions(), timeout=30)
    assert result.outcome is Outcome.UNSUPPORTED and "conditional" in result.message
