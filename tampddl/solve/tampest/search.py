"""TAMPEST (the paper's Algorithm 3): an incremental SMT planner whose refinements are lemmas.

    per motion time limit: ONE solver (Glucose on CNF, or z3), asserted the initial state;
      for h = 1..h_max: add step h, and the lemmas of every explanation so far at step h;
        push; assert goal(h); while sat: check the plan's motions;
          all realisable → done; else pop, add the new explanations' lemmas at steps 1..h,
          push, re-assert goal(h);
        unsat → pop, grow h
        (below h_max, a check may be given up after `patience` SAT conflicts, and after
        one is, only every 2nd, then every 4th horizon is checked)
      h_max exhausted → double the motion time limit, new solver, explanations dropped
      (the oracle keeps its motion cache).

The lemma of an explanation at step i: for each ground action whose motion constraints the
explanation covers, `do_i → condition(state i-1)`, the condition being the lifted
refinement instantiated with that action's parameters (`Abstraction.ground_condition`),
or `¬do_i` when it simplifies to false.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Protocol

import unified_planning.model as upm
from unified_planning.plans import ActionInstance, SequentialPlan

from tampddl.abstraction.problem import Abstraction, Refinements
from tampddl.abstraction.no_plan import NoPlanProver
from tampddl.abstraction.refinements import GroundExplanation
from tampddl.abstraction.simulate import PlanInvalid
from tampddl.solve.motion_check import MotionChecker
from tampddl.solve.no_plan import no_plan_result
from tampddl.solve.result import (TIME_RAN_OUT, Budget, MotionOracle, Outcome, SolveResult,
                                  Statistics, timed)
from tampddl.solve.tampest import DEFAULT_HORIZON
from tampddl.solve.tampest.cnf import CnfSteps
from tampddl.solve.tampest.encoding import Encoding, EncodingUnsupported
from tampddl.solve.tampest.smt import Z3Steps

# SAT conflicts a check below the largest horizon may take at first, not seconds: z3's
# work does not depend on the machine's load, and a wall-clock limit also stopped z3 while
# it was still taking in a step's new formulas (seconds on six rovers), before any search
FIRST_PATIENCE = 1000
PATIENCE_FACTOR = 3  # ... and then at most this times the slowest plan found
MAX_STRIDE = 4  # horizons checked after some are given up: every 2nd, then every 4th


@dataclass
class TampestStatistics(Statistics):
    solver_instances: int = 0  # one per motion time limit
    solver_checks: int = 0
    horizon: int = 0  # the bound of the last encoding
    lemmas: int = 0
    encoding_time: float = 0.0  # building the steps' z3 terms and asserting them
    lemma_time: float = 0.0  # instantiating refinements as lemmas and asserting them
    horizons_skipped: int = 0  # horizons given up on after `patience`, not proven impossible


class Steps(Protocol):
    """One round's incremental solver: steps, lemmas (built over step 1, added at any
    step), the goal at a horizon under an assumption, and checks (`CnfSteps`, `Z3Steps`)."""

    def add_step(self) -> None: ...
    def lemma(self, conditions: dict[str, upm.FNode]) -> object: ...
    def add_lemma(self, lemma: object, t: int) -> None: ...
    def add_goal(self, h: int) -> None: ...

    def check(self, h: int, max_conflicts: int | None, timeout: float | None) -> bool | None:
        """Sat, unsat, or None when a limit stopped it."""

    def reason_unknown(self) -> str: ...
    def conflicts(self) -> int: ...
    def plan_names(self, h: int) -> list[list[str]]: ...
    def close(self) -> None: ...


class Unknown(Exception):
    """z3 gave up (the time budget ran out)."""


def tampest_solve(problem: upm.Problem, oracle: MotionOracle, timeout: float | None = None,
                  motion_timeout: float = 1.0, horizon: int = DEFAULT_HORIZON,
                  statistics: TampestStatistics | None = None,
                  sat_solver: str = "auto") -> SolveResult:
    """`statistics`, when given, is the object updated as the search goes (for a watcher);
    `sat_solver` "auto" (Glucose where the encoding is finite, z3 else), "sat" or "z3"."""
    started = time.monotonic()
    solver = Tampest(problem, oracle, Budget(timeout), motion_timeout, horizon, sat_solver,
                     statistics if statistics is not None else TampestStatistics())
    try:
        result = solver.run()
    except EncodingUnsupported as error:
        result = SolveResult(Outcome.UNSUPPORTED, message=f"tampest: {error}")
    except Unknown as error:
        result = SolveResult(Outcome.TIMEOUT, message=f"{TIME_RAN_OUT} (z3: {error})")
    except PlanInvalid as error:
        result = SolveResult(Outcome.ERROR, message=f"tampest found an invalid plan: {error}")
    result.statistics = solver.stats
    solver.stats.total_time = time.monotonic() - started
    return result


class Tampest:
    def __init__(self, problem: upm.Problem, oracle: MotionOracle, budget: Budget,
                 motion_timeout: float, h_max: int, sat_solver: str = "auto",
                 stats: TampestStatistics | None = None):
        self.problem, self.budget, self.h_max = problem, budget, h_max
        self.sat_solver = sat_solver
        self.patience = FIRST_PATIENCE  # SAT conflicts a check below h_max may take
        self.stats = stats if stats is not None else TampestStatistics()
        self.motions = MotionChecker(problem, oracle, budget, self.stats, motion_timeout)
        self.em = problem.environment.expression_manager
        began = time.monotonic()
        self.abstraction = Abstraction(problem, grounded=True)
        self.ground = self.abstraction.ground[0]
        self.motion_reads = {a.name: self.reads_of_motions(a)
                             for a in self.ground.actions}
        self.conditions: dict[GroundExplanation, dict[str, upm.FNode]] = {}
        self.lemmas: dict[GroundExplanation, object] = {}  # at step 1 of this round's steps
        self.proven = Refinements()  # facts at every motion time limit: kept across rounds
        self.grounding_time = time.monotonic() - began
        self.started = began
        self.no_plan = NoPlanProver(problem, oracle, self.abstraction)

    # ------------------------------------------------------------------ Algorithm 3
    def run(self) -> SolveResult:
        self.stats.grounding_time = self.grounding_time
        proven = self.prove_no_plan()
        if proven is not None:
            return proven
        while not self.budget.expired:
            result = self.round()
            if result is not None:
                return result
            self.motions.double_time_limit()
        return SolveResult(Outcome.TIMEOUT, message=TIME_RAN_OUT)

    def round(self) -> SolveResult | None:
        """One motion time limit; None to retry with a longer one."""
        self.stats.iterations += 1
        self.stats.solver_instances += 1
        self.lemmas.clear()  # they name the previous round's variables
        with timed(self.stats, "encoding_time"):
            steps = self.new_steps()
        try:
            return self.search(steps)
        finally:
            steps.close()  # the SAT solver's memory, before the next round's

    def search(self, steps: Steps) -> SolveResult | None:
        """Algorithm 3's horizons over one round's solver."""
        learned = Refinements(list(self.proven.explanations))
        checked, stride = 0, 1  # the last horizon checked; the distance to the next one
        for h in range(1, self.h_max + 1):
            self.stats.horizon = h
            with timed(self.stats, "encoding_time"):
                steps.add_step()
            for explanation in learned.explanations:
                self.add_lemmas(steps, explanation, h)
            if h < min(checked + stride, self.h_max):
                continue
            checked, skipped = h, self.stats.horizons_skipped
            # the goal at h under an assumption, not push/pop: what the solver learns while
            # refuting one plan (and the lemmas) carries over to the next check
            with timed(self.stats, "encoding_time"):
                steps.add_goal(h)
            while self.check(steps, h, last=h == self.h_max):
                plan = self.extract(steps, h)
                motions = self.motions.check(self.abstraction.lifted, plan, learned)
                if motions.result is not None:
                    return motions.result
                if not motions.new:
                    return None  # nothing new to learn: motions need more time
                for explanation in motions.new:
                    if explanation.proven:  # a fact at every motion time limit
                        self.proven.add(explanation)
                    for step in range(1, h + 1):
                        self.add_lemmas(steps, explanation, step)
                if any(e.proven for e in motions.new):
                    proven = self.prove_no_plan()  # the new facts may close the last way
                    if proven is not None:
                        return proven
            if self.stats.horizons_skipped > skipped:
                # each check given up costs its whole patience, and a plan at a larger
                # horizon is as good: after each, leave more horizons unchecked, and give
                # the next check twice the work (on Rovers, after a plan's lemmas, checks
                # with a fixed allowance were given up one after the other to the limit)
                stride = min(2 * stride, MAX_STRIDE)
                self.patience *= 2
            if self.budget.expired:
                return SolveResult(Outcome.TIMEOUT, message=TIME_RAN_OUT)
        if not learned.explanations:
            return SolveResult(Outcome.UNSOLVED, message=f"no plan of at most {self.h_max} "
                               "steps exists, even ignoring motion (raise --horizon)")
        if learned.all_proven:  # more motion time would change nothing: not a proof either
            proven = self.prove_no_plan(last=True)
            if proven is not None:
                return proven
            return SolveResult(Outcome.UNSOLVED, message=f"no plan of at most {self.h_max} "
                               "steps exists under the motion refinements proven from the "
                               "map (raise --horizon)")
        return None

    def prove_no_plan(self, last: bool = False) -> SolveResult | None:
        """Unsolvable when the map and the proven refinements leave the goal unreachable
        whatever the horizon (`no_plan.py`)."""
        return no_plan_result(self.no_plan, self.stats, self.proven,
                              time.monotonic() - self.started, last)

    def check(self, steps: Steps, h: int, last: bool) -> bool:
        """Whether the goal is reachable at this horizon. Below the largest horizon, a
        check that outlasts `patience` SAT conflicts gives up on the horizon (False): a plan
        found at a larger horizon is as good (steps may be empty), and proving short
        horizons impossible can be far harder than planning at a longer one (ten places to
        visit in nine steps is a pigeonhole problem for the SAT solver)."""
        before = steps.conflicts()
        started = time.monotonic()
        answer = steps.check(h, None if last else self.patience, self.budget.left())
        self.stats.solver_checks += 1
        self.stats.task_planner_calls += 1
        self.stats.last_call = {True: f"plan at horizon {h}", False: f"no plan at horizon {h}",
                                None: f"gave up on horizon {h}"}[answer]
        self.stats.task_planning_time += time.monotonic() - started
        if answer is None:
            if last or self.budget.expired:
                raise Unknown(steps.reason_unknown())
            self.stats.horizons_skipped += 1
            return False
        if answer:
            # patience follows the slowest plan found, so that big problems, where finding
            # a plan is slow too, do not skip the horizons they can answer; proving a
            # horizon impossible gets no more than that
            self.patience = max(self.patience, PATIENCE_FACTOR * (steps.conflicts() - before))
        return answer

    def new_steps(self) -> Steps:
        """The round's solver: the SAT one (`tampest_cnf`) where every changing fluent is
        finite, unless z3 is asked for; z3 else."""
        encoding = Encoding(self.ground, self.motion_reads)
        if self.sat_solver != "z3" and encoding.finite:
            try:
                return CnfSteps(encoding, self.h_max)
            except EncodingUnsupported:
                if self.sat_solver == "sat":
                    raise
        elif self.sat_solver == "sat":
            raise EncodingUnsupported("a changing fluent is not finite: the SAT solver "
                                      "needs Booleans, objects and counters (use z3)")
        return Z3Steps(encoding)

    def extract(self, steps: Steps, h: int) -> SequentialPlan:
        """The model's actions step by step, mapped back to the lifted actions; within a
        step in the encoding's order of actions, which the step is valid in."""
        instances = [ActionInstance(self.abstraction.ground_actions[name])
                     for names in steps.plan_names(h) for name in names]
        return SequentialPlan(instances).replace_action_instances(
            self.abstraction.map_back_by_name)

    # ------------------------------------------------------------------ lemmas
    def add_lemmas(self, steps: Steps, explanation: GroundExplanation, step: int) -> None:
        """The explanation's lemmas at one step: `do → condition` for every action it
        covers, built once per round at step 1 and renamed to the others."""
        with timed(self.stats, "lemma_time"):
            lemma = self.lemmas.get(explanation)
            if lemma is None:
                conditions = self.ground_conditions(explanation)
                lemma = self.lemmas[explanation] = steps.lemma(conditions)
            steps.add_lemma(lemma, step)
            self.stats.lemmas += len(self.ground_conditions(explanation))

    def ground_conditions(self, explanation: GroundExplanation) -> dict[str, upm.FNode]:
        """Ground action name → the explanation's refinement there (only non-trivial ones)."""
        if explanation not in self.conditions:
            found = {}
            for action in self.abstraction.covered(explanation):
                condition = self.abstraction.ground_condition(action, explanation)
                if not condition.is_true():
                    found[action.name] = condition
            self.conditions[explanation] = found
        return self.conditions[explanation]

    def reads_of_motions(self, ground_action) -> set[upm.FNode]:
        """The fluents an action's motions depend on (movable, start, waypoints, obstacles'
        poses and conditions, what they carry): a step's other actions must not write them."""
        fve = self.problem.environment.free_vars_extractor
        reads: set[upm.FNode] = set()
        for constraint in self.abstraction.ground_constraints(ground_action):
            for expression in [constraint.movable, constraint.starting, *constraint.waypoints,
                               *constraint.obstacles.values(),
                               *constraint.obstacle_conditions.values(), *constraint.carried]:
                reads |= fve.get(expression)
        return reads
