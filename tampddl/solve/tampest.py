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
import z3
from unified_planning.plans import ActionInstance, SequentialPlan

from tampddl.motion.types import Pose
from tampddl.solve.abstraction import Abstraction, Refinements
from tampddl.solve.meta import Budget, MotionOracle, Outcome, SolveResult, Statistics, timed
from tampddl.solve.refinements import GroundExplanation
from tampddl.solve.simulate import PlanInvalid, ground_motions
from tampddl.solve.tampest_cnf import CnfSteps
from tampddl.solve.tampest_encoding import Encoding, EncodingUnsupported

# steps: ten doors with ten extra places need 31, eight Delivery parcels 32; with the SAT
# solver, horizons past what a plan needs cost little (steps may be empty)
DEFAULT_HORIZON = 100
# SAT conflicts a check below the largest horizon may take at first, not seconds: z3's
# work does not depend on the machine's load, and a wall-clock limit also stopped z3 while
# it was still taking in a step's new formulas (seconds on six rovers), before any search
FIRST_PATIENCE = 1000
PATIENCE_FACTOR = 3  # ... and then at most this times the slowest plan found
MAX_STRIDE = 4  # horizons checked after some are given up: every 2nd, then every 4th
UNLIMITED = 4294967295  # z3's "no limit" for timeout and max_conflicts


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


@dataclass(frozen=True)
class TampestPlanner:
    """`--planner tampest`: tells `solve_in_child` to run TAMPEST, not the meta-engine."""

    horizon: int = DEFAULT_HORIZON
    solver: str = "auto"
    name: str = "tampest"


class Unknown(Exception):
    """z3 gave up (the time budget ran out)."""


def tampest_solve(problem: upm.Problem, oracle: MotionOracle, timeout: float | None = None,
                  motion_timeout: float = 1.0, horizon: int = DEFAULT_HORIZON,
                  statistics: TampestStatistics | None = None,
                  sat_solver: str = "auto") -> SolveResult:
    """`statistics`, when given, is the object updated as the search goes (for a watcher);
    `sat_solver` "auto" (Glucose where the encoding is finite, z3 else), "sat" or "z3"."""
    started = time.monotonic()
    solver = Tampest(problem, oracle, Budget(timeout), motion_timeout, horizon, sat_solver)
    solver.stats = statistics if statistics is not None else solver.stats
    try:
        result = solver.run()
    except EncodingUnsupported as error:
        result = SolveResult(Outcome.UNSUPPORTED, message=f"tampest: {error}")
    except Unknown as error:
        result = SolveResult(Outcome.TIMEOUT, message=f"the time limit ran out (z3: {error})")
    except PlanInvalid as error:
        result = SolveResult(Outcome.ERROR, message=f"tampest found an invalid plan: {error}")
    result.statistics = solver.stats
    solver.stats.total_time = time.monotonic() - started
    return result


class Tampest:
    def __init__(self, problem: upm.Problem, oracle: MotionOracle, budget: Budget,
                 motion_timeout: float, h_max: int, sat_solver: str = "auto"):
        self.problem, self.oracle, self.budget = problem, oracle, budget
        self.motion_timeout, self.h_max = motion_timeout, h_max
        self.sat_solver = sat_solver
        self.patience = FIRST_PATIENCE  # SAT conflicts a check below h_max may take
        self.stats = TampestStatistics()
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

    # ------------------------------------------------------------------ Algorithm 3
    def run(self) -> SolveResult:
        self.stats.grounding_time = self.grounding_time
        while not self.budget.expired:
            result = self.round()
            if result is not None:
                return result
            self.motion_timeout *= 2
            self.stats.motion_time_limit_doublings += 1
        return SolveResult(Outcome.TIMEOUT, message="the time limit ran out")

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
                result, new = self.check_motions(plan, learned)
                if result is not None:
                    return result
                if not new:
                    return None  # nothing new to learn: motions need more time
                for explanation in new:
                    for step in range(1, h + 1):
                        self.add_lemmas(steps, explanation, step)
            if self.stats.horizons_skipped > skipped:
                # each check given up costs its whole patience, and a plan at a larger
                # horizon is as good: after each, leave more horizons unchecked, and give
                # the next check twice the work (on Rovers, after a plan's lemmas, checks
                # with a fixed allowance were given up one after the other to the limit)
                stride = min(2 * stride, MAX_STRIDE)
                self.patience *= 2
            if self.budget.expired:
                return SolveResult(Outcome.TIMEOUT, message="the time limit ran out")
        if not learned.explanations:
            return SolveResult(Outcome.UNSOLVED, message=f"no plan of at most {self.h_max} "
                               "steps exists, even ignoring motion (raise --horizon)")
        if learned.all_proven:  # more motion time would change nothing: not a proof either
            return SolveResult(Outcome.UNSOLVED, message=f"no plan of at most {self.h_max} "
                               "steps exists under the motion refinements proven from the "
                               "map (raise --horizon)")
        return None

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

    def check_motions(self, plan: SequentialPlan, learned: Refinements):
        """Algorithm 2 on one plan: (the result, []) when every motion is realisable, else
        (None, the explanations new to `learned`)."""
        paths: dict[int, list[list[Pose]]] = {}
        failed, new = False, []
        with timed(self.stats, "simulation_time"):
            motions = ground_motions(self.problem, self.abstraction.lifted, plan)
        for motion in motions:
            if self.budget.expired:
                return SolveResult(Outcome.TIMEOUT, message="the time limit ran out"), []
            outcome = self.oracle.check(motion, self.motion_limit())
            self.stats.record(outcome)
            if outcome.path is not None:
                paths.setdefault(motion.step, []).append(outcome.path)
                continue
            failed = True
            if outcome.explanation is not None and learned.add(outcome.explanation):
                new.append(outcome.explanation)
                self.stats.refinements_learned += 1
                if outcome.explanation.proven:
                    self.proven.add(outcome.explanation)
        if not failed:
            return SolveResult(Outcome.SOLVED, plan, paths), []
        return None, new

    def motion_limit(self) -> float:
        left = self.budget.left()
        return self.motion_timeout if left is None else min(self.motion_timeout, left)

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
        poses): a step's other actions must not write them."""
        fve = self.problem.environment.free_vars_extractor
        reads: set[upm.FNode] = set()
        for constraint in self.abstraction.ground_constraints(ground_action):
            for expression in [constraint.movable, constraint.starting, *constraint.waypoints,
                               *constraint.obstacles.values()]:
                reads |= fve.get(expression)
        return reads


class Z3Steps:
    """Steps, lemmas, goals and checks over one incremental z3 solver (`Encoding`'s terms):
    the SMT solver where a number is not a counter, or on request."""

    def __init__(self, encoding: Encoding):
        self.encoding = encoding
        self.solver = z3.SolverFor("QF_FD") if encoding.finite else z3.Solver()
        self.solver.add(*encoding.initial())
        self.goals: dict[int, z3.BoolRef] = {}

    def add_step(self) -> None:
        self.solver.add(*self.encoding.step())

    def lemma(self, conditions: dict[str, upm.FNode]) -> z3.BoolRef:
        return self.encoding.refinement(conditions)

    def add_lemma(self, lemma: z3.BoolRef, t: int) -> None:
        self.solver.add(self.encoding.at_step(lemma, t))

    def add_goal(self, h: int) -> None:
        goal = self.goals[h] = z3.Bool(f"goal_{h}")
        self.solver.add(z3.Implies(goal, self.encoding.goal(h)))

    def check(self, h: int, max_conflicts: int | None, timeout: float | None) -> bool | None:
        self.solver.set("timeout", UNLIMITED if timeout is None
                        else max(1, int(timeout * 1000)))
        self.solver.set("max_conflicts", UNLIMITED if max_conflicts is None else max_conflicts)
        answer = self.solver.check(self.goals[h])
        return None if answer == z3.unknown else answer == z3.sat

    def reason_unknown(self) -> str:
        return self.solver.reason_unknown()

    def conflicts(self) -> int:
        return conflicts(self.solver)

    def plan_names(self, h: int) -> list[list[str]]:
        return self.encoding.plan_names(self.solver.model(), h)

    def close(self) -> None:
        pass  # z3 frees the solver with its last reference


def conflicts(solver: z3.Solver) -> int:
    """The solver's SAT conflicts so far (z3 counts them over all its checks)."""
    statistics = solver.statistics()
    return sum(statistics.get_key_value(key) for key in statistics.keys()
               if key in ("sat conflicts", "conflicts"))
