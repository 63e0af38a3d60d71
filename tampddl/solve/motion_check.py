"""The paper's Algorithm 2, once for every engine: check a task plan's motions.

    ground the plan's motions in the states where their actions start; for each, in order:
      ask the motion oracle, within the motion time limit (never past the run's budget);
      a path → keep it for its step; no path → keep the explanation when it is new;
    every motion has a path → solved; else the new explanations, for the engine to refine.

Every motion is checked, also after one has failed, so that one task plan teaches every
failure it holds. The motion time limit starts at `--motion-timeout` and doubles when the
engine finds no plan under its refinements (Algorithm 1's restart, and TAMPEST's new round):
`MotionChecker.double_time_limit`. The meta-engine and TAMPEST differ only in what they do
with the new explanations (refinements for the next task planner call, or lemmas).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import unified_planning.model as upm
from unified_planning.plans import SequentialPlan

from tampddl.abstraction.problem import Refinements
from tampddl.abstraction.refinements import GroundExplanation
from tampddl.abstraction.simulate import GroundMotion, ground_motions
from tampddl.motion.types import Pose
from tampddl.solve.result import (TIME_RAN_OUT, Budget, MotionOracle, MotionOutcome, Outcome,
                                  SolveResult, Statistics, timed)


@dataclass
class PlanCheck:
    """What checking one plan's motions found: `result` is the solved (or timed-out) run, or
    None when a motion has no path; `new` holds the explanations that `refinements` lacked."""

    result: SolveResult | None
    new: list[GroundExplanation] = field(default_factory=list)


class MotionChecker:
    """Algorithm 2 over one motion oracle, within one run's budget, counted in `stats`."""

    def __init__(self, problem: upm.Problem, oracle: MotionOracle, budget: Budget,
                 stats: Statistics, time_limit: float):
        self.problem, self.oracle, self.budget = problem, oracle, budget
        self.stats, self.time_limit = stats, time_limit

    def check(self, abstract: upm.Problem, plan: SequentialPlan,
              refinements: Refinements) -> PlanCheck:
        """Every motion of `plan` (over `abstract`'s actions), in order; each new explanation
        is added to `refinements` and returned in `PlanCheck.new`."""
        with timed(self.stats, "simulation_time"):
            motions = ground_motions(self.problem, abstract, plan)
        self.stats.last_plan = [f"({a.action.name}{''.join(f' {p}' for p in a.actual_parameters)})"
                                for a in plan.actions]
        return self.check_motions(motions, refinements, plan)

    def check_motions(self, motions: list[GroundMotion], refinements: Refinements,
                      plan=None) -> PlanCheck:
        """The ground motions of one plan, in order (see `check`); the result when every
        one has a path holds `plan` and the paths by step."""
        paths: dict[int, list[list[Pose]]] = {}
        failed, new = False, []
        self.stats.last_failure = ""
        self.stats.last_motions = [motion_names(m) for m in motions]
        for k, motion in enumerate(motions):
            if self.budget.expired:
                return PlanCheck(SolveResult(Outcome.TIMEOUT, message=TIME_RAN_OUT))
            outcome = self.oracle.check(motion, self.query_limit())
            self.stats.record(outcome)
            self.answered(k, outcome.path is not None)
            if outcome.path is not None:
                paths.setdefault(motion.step, []).append(outcome.path)
                continue
            if not failed:
                self.stats.last_failure = failure_words(motion, outcome)
            failed = True
            if outcome.explanation is not None and refinements.add(outcome.explanation):
                new.append(outcome.explanation)
                self.stats.refinements_learned += 1
                self.stats.learned.append(outcome.explanation.words())
        if failed:
            return PlanCheck(None, new)
        return PlanCheck(SolveResult(Outcome.SOLVED, plan, paths))

    def answered(self, k: int, found: bool) -> None:
        """Motion `k` of the last plan has its answer; the list is replaced, not changed in
        place, since the statistics are streamed from another thread meanwhile."""
        motions = list(self.stats.last_motions)
        motions[k] = {**motions[k], "answer": "path" if found else "no path"}
        self.stats.last_motions = motions

    def query_limit(self) -> float:
        """The motion time limit, cut to what is left of the run's budget."""
        left = self.budget.left()
        return self.time_limit if left is None else min(self.time_limit, left)

    def double_time_limit(self) -> None:
        """No plan under the refinements: perhaps a motion needed more time (Algorithm 1)."""
        self.time_limit *= 2
        self.stats.motion_time_limit_doublings += 1


def motion_names(motion: GroundMotion) -> dict:
    """A ground motion by name (`Statistics.last_motions`), not yet answered."""
    return {"step": motion.step + 1, "movable": motion.movable.name,
            "through": [motion.start.name, *(w.name for w in motion.waypoints)], "answer": ""}


def failure_words(motion, outcome: MotionOutcome) -> str:
    """The motion that broke a plan, in one line."""
    via = "".join(f" to {w.name}" for w in motion.waypoints)
    how = {"proof": "proven impossible", "failed": "no path found in time"}.get(
        outcome.how, "no path" + (" (from the cache)" if outcome.cached else ""))
    return f"step {motion.step + 1} ({motion.action}): {motion.movable.name} from " \
           f"{motion.start.name}{via}: {how}"
