"""Algorithm 2 (`solve/motion_check.py`), the one every engine uses, against a scripted motion
oracle: the real doors-1 problem and plans over it, the motion layer replaced by a script of
answers, so that each rule of the loop is seen on its own."""

from __future__ import annotations

from pathlib import Path

import pytest

from tampddl.abstraction.problem import Abstraction, Refinements
from tampddl.abstraction.refinements import GroundExplanation
from tampddl.abstraction.simulate import GroundMotion
from tampddl.frontend import load
from tampddl.lower.plans import plan_from_steps
from tampddl.lower.up import lower_to_up
from tampddl.solve.motion_check import MotionChecker
from tampddl.solve.result import Budget, MotionOutcome, Outcome, Statistics

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
PLAN = [("move", ("r1", "s", "b0")), ("open", ("r1", "d0")), ("move", ("r1", "b0", "g"))]


class ScriptedOracle:
    """Answers each motion from a script keyed by its target configuration, and records the
    queries (which motion, which time limit) in order."""

    def __init__(self, answers: dict[str, MotionOutcome], budget: Budget | None = None):
        self.answers, self.budget = answers, budget
        self.asked: list[tuple[int, str, float]] = []

    def check(self, motion: GroundMotion, time_limit: float) -> MotionOutcome:
        target = motion.waypoints[-1].name
        self.asked.append((motion.step, target, time_limit))
        if self.budget is not None:  # the query used up the run's time
            self.budget.deadline = 0.0
        return self.answers[target]


@pytest.fixture(scope="module")
def doors():
    task = load(EXAMPLES / "doors" / "domain.pddl", [EXAMPLES / "doors" / "doors-1.pddl"]).tasks[0]
    problem = lower_to_up(task).problem
    abstraction = Abstraction(problem, grounded=False)
    return problem, abstraction.lifted, plan_from_steps(abstraction.lifted, PLAN)


def path_to(x: float) -> MotionOutcome:
    return MotionOutcome([(0.0, 0.0, 0.0), (x, 0.0, 0.0)], None, 0.01, how="search")


def failure(problem, target: str, proven: bool = False) -> MotionOutcome:
    explanation = GroundExplanation(problem.object("r1"), problem.object("b0"), (),
                                    frozenset({problem.object(target)}),
                                    frozenset({(problem.object("d0"), problem.object("c0"))}),
                                    frozenset({problem.object("b0")}) if proven else None)
    return MotionOutcome(None, explanation, 0.02, how="proof" if proven else "failed")


def checker(problem, oracle, budget=None, limit=1.0) -> MotionChecker:
    return MotionChecker(problem, oracle, budget or Budget(None), Statistics(), limit)


def test_every_motion_realisable_is_solved_with_each_steps_path(doors):
    problem, abstract, plan = doors
    oracle = ScriptedOracle({"b0": path_to(1.0), "g": path_to(2.0)})
    motions = checker(problem, oracle)
    found = motions.check(abstract, plan, Refinements())
    assert found.result.outcome is Outcome.SOLVED and found.new == []
    assert found.result.plan is plan
    assert found.result.paths == {0: [path_to(1.0).path], 2: [path_to(2.0).path]}
    assert [(step, target) for step, target, _ in oracle.asked] == [(0, "b0"), (2, "g")]
    assert motions.stats.motion_queries == 2 and motions.stats.motion_searches == 2


def test_a_failure_does_not_stop_the_check_and_its_explanation_is_new_once(doors):
    problem, abstract, plan = doors
    oracle = ScriptedOracle({"b0": failure(problem, "b0"), "g": path_to(2.0)})
    motions = checker(problem, oracle)
    refinements = Refinements()
    found = motions.check(abstract, plan, refinements)
    assert found.result is None
    assert found.new == [oracle.answers["b0"].explanation]
    assert refinements.explanations == found.new
    assert len(oracle.asked) == 2  # the motion after the failure is still checked
    assert motions.stats.refinements_learned == 1 and motions.stats.motion_failed_searches == 1
    again = motions.check(abstract, plan, refinements)  # the same failure teaches nothing
    assert again.result is None and again.new == []
    assert motions.stats.refinements_learned == 1


def test_a_failure_without_an_explanation_learns_nothing(doors):
    problem, abstract, plan = doors
    oracle = ScriptedOracle({"b0": path_to(1.0), "g": MotionOutcome(None, None, 0.5)})
    found = checker(problem, oracle).check(abstract, plan, Refinements())
    assert found.result is None and found.new == []


def test_every_query_gets_the_time_limit_until_it_doubles(doors):
    problem, abstract, plan = doors
    oracle = ScriptedOracle({"b0": failure(problem, "b0"), "g": path_to(2.0)})
    motions = checker(problem, oracle, limit=0.5)
    motions.check(abstract, plan, Refinements())
    motions.double_time_limit()
    motions.double_time_limit()
    motions.check(abstract, plan, Refinements())
    assert [limit for _, _, limit in oracle.asked] == [0.5, 0.5, 2.0, 2.0]
    assert motions.stats.motion_time_limit_doublings == 2


def test_the_time_limit_is_cut_to_the_runs_budget(doors):
    problem, abstract, plan = doors
    oracle = ScriptedOracle({"b0": path_to(1.0), "g": path_to(2.0)})
    motions = checker(problem, oracle, budget=Budget(0.25), limit=8.0)
    motions.check(abstract, plan, Refinements())
    assert all(0 < limit <= 0.25 for _, _, limit in oracle.asked), oracle.asked


def test_an_expired_budget_ends_the_check_as_a_time_out(doors):
    problem, abstract, plan = doors
    budget = Budget(60.0)
    oracle = ScriptedOracle({"b0": path_to(1.0), "g": path_to(2.0)}, budget)
    found = checker(problem, oracle, budget=budget).check(abstract, plan, Refinements())
    assert found.result.outcome is Outcome.TIMEOUT
    assert len(oracle.asked) == 1  # the budget ran out during the first query


def test_cached_and_proven_answers_are_counted_as_such(doors):
    problem, abstract, plan = doors
    cached = MotionOutcome(path_to(1.0).path, None, 0.0, cached=True)
    oracle = ScriptedOracle({"b0": cached, "g": failure(problem, "g", proven=True)})
    motions = checker(problem, oracle)
    found = motions.check(abstract, plan, Refinements())
    assert found.new[0].proven
    assert (motions.stats.cache_hits, motions.stats.motion_proofs) == (1, 1)
