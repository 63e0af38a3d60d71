"""The meta-engine (the paper's Algorithms 1 and 2): interleave any task planner with motion
planning, learning topological refinements from failed motions.

    loop: plan the abstract problem; check every motion of the plan (through the cache);
          all realisable → done; else add the explanations as refinements and plan again;
          no plan → double the motion time limit, drop the refinements, keep the cache.

One wall-clock budget covers every inner call.
"""

from __future__ import annotations

import time

import unified_planning.model as upm
from unified_planning.engines import PlanGenerationResultStatus as Status
from unified_planning.plans import SequentialPlan

from tampddl.abstraction.problem import Abstraction, Refinements
from tampddl.solve.motion_check import MotionChecker
from tampddl.abstraction.no_plan import NoPlanProver
from tampddl.solve.no_plan import no_plan_result
from tampddl.solve.result import (TIME_RAN_OUT, Budget, MotionOracle, Outcome, SolveResult,
                                  Statistics, timed)
from tampddl.solve.task_planner import SOLVED, TaskPlanner


def unsolvable_message(refinements: Refinements) -> str:
    if not refinements.explanations:
        return "the task planner proved that no plan exists, even ignoring motion"
    return (f"unsolvable (proven): the task planner proved that no plan exists under the "
            f"{len(refinements.explanations)} motion refinement(s) proven from the map")


CALL_OUTCOMES = {Status.UNSOLVABLE_PROVEN: "no plan (proven)",
                 Status.UNSOLVABLE_INCOMPLETELY: "no plan (not a proof)",
                 Status.TIMEOUT: "time-out", Status.MEMOUT: "out of memory",
                 Status.INTERNAL_ERROR: "error", Status.UNSUPPORTED_PROBLEM: "unsupported"}


def call_outcome(planned) -> str:
    """One task-planner call's answer in words, for the statistics (and `solve -v`)."""
    if planned.status in SOLVED and planned.plan is not None:
        return f"plan of {len(planned.plan.actions)} steps"
    return CALL_OUTCOMES.get(planned.status, planned.status.name.lower().replace("_", " "))


def planner_failure(name: str, planned) -> SolveResult | None:
    """How the run ends when a task-planner call failed outright (the problem unsupported,
    an error, out of memory); None for every other answer."""
    if planned.status == Status.UNSUPPORTED_PROBLEM:
        return SolveResult(Outcome.UNSUPPORTED, message=f"{name} does not support this problem")
    if planned.status in (Status.INTERNAL_ERROR, Status.MEMOUT):
        return SolveResult(Outcome.ERROR, message=f"{name}: "
                           f"{getattr(planned, 'message', '') or planned.status.name}")
    return None


def meta_solve(problem: upm.Problem, planner: TaskPlanner, motion: MotionOracle,
               timeout: float | None = None, motion_timeout: float = 1.0,
               statistics: Statistics | None = None) -> SolveResult:
    """`statistics`, when given, is the object updated as the search goes (for a watcher)."""
    started = time.monotonic()
    solver = MetaSolver(problem, planner, motion, Budget(timeout), motion_timeout,
                        statistics if statistics is not None else Statistics())
    result = solver.run()
    result.statistics = solver.stats
    solver.stats.total_time = time.monotonic() - started
    return result


class MetaSolver:
    def __init__(self, problem: upm.Problem, planner: TaskPlanner, motion: MotionOracle,
                 budget: Budget, motion_timeout: float, stats: Statistics):
        self.problem, self.planner, self.budget, self.stats = problem, planner, budget, stats
        self.motions = MotionChecker(problem, motion, budget, stats, motion_timeout)
        self.refinements = Refinements()
        self.started = time.monotonic()
        began = time.monotonic()
        self.abstraction = Abstraction(problem, getattr(planner, "grounded", False))
        self.grounding_time = time.monotonic() - began
        # the proofs of "no plan" share a grounded abstraction; a lifted one grounds its own
        self.no_plan = NoPlanProver(problem, motion, self.abstraction)

    def run(self) -> SolveResult:
        self.stats.grounding_time = self.grounding_time
        proven = self.prove_no_plan()
        if proven is not None:
            return proven
        while not self.budget.expired:
            self.stats.iterations += 1
            with timed(self.stats, "abstraction_time"):
                abstract, map_back = self.abstraction.for_planner(self.refinements)
            planned = self.planner.solve(abstract, self.budget.left())
            self.stats.task_planner_calls += 1
            self.stats.last_call = call_outcome(planned)
            self.stats.task_planning_time += planned.time
            if planned.status in SOLVED:
                plan = planned.plan.replace_action_instances(map_back) if map_back \
                    else planned.plan
                done = self.check(self.abstraction.lifted, plan)
                if done is not None:
                    return done
            elif planned.status == Status.UNSOLVABLE_PROVEN and self.refinements.all_proven:
                return SolveResult(Outcome.UNSOLVABLE, message=unsolvable_message(
                    self.refinements))
            elif planned.status == Status.UNSOLVABLE_INCOMPLETELY and self.refinements.all_proven:
                # more motion time would change nothing, but this planner proves nothing
                proven = self.prove_no_plan(last=True)
                if proven is not None:
                    return proven
                return SolveResult(Outcome.UNSOLVED, message=f"{self.planner.name} found no "
                                   "plan under the motion refinements proven from the map, "
                                   "and it does not prove that none exists")
            elif planned.status == Status.TIMEOUT:
                break
            elif (failed := planner_failure(self.planner.name, planned)) is not None:
                return failed
            else:
                self.restart()
        return SolveResult(Outcome.TIMEOUT, message=TIME_RAN_OUT)

    def restart(self) -> None:
        """No plan under the refinements: perhaps a motion needed more time (Algorithm 1)."""
        self.motions.double_time_limit()
        self.refinements.clear()

    def check(self, abstract: upm.Problem, plan: SequentialPlan) -> SolveResult | None:
        """Algorithm 2 (`motion_check`): the result when every motion is realisable (or the
        time ran out), else None after refining."""
        checked = self.motions.check(abstract, plan, self.refinements)
        if checked.result is None and not checked.new:
            self.restart()  # nothing new to tell the task planner: give motions more time
        if checked.result is None and any(e.proven for e in checked.new):
            return self.prove_no_plan()  # the new facts may close the last way
        return checked.result

    def prove_no_plan(self, last: bool = False) -> SolveResult | None:
        """Unsolvable when the map and the proven refinements leave the goal unreachable
        whatever the planner (`no_plan.py`)."""
        return no_plan_result(self.no_plan, self.stats, self.refinements,
                              time.monotonic() - self.started, last)
