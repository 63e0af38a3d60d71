"""The meta-engine (the paper's Algorithms 1 and 2): interleave any task planner with motion
planning, learning topological refinements from failed motions.

    loop: plan the abstract problem; check every motion of the plan (through the cache);
          all realisable → done; else add the explanations as refinements and plan again;
          no plan → double the motion time limit, drop the refinements, keep the cache.

One wall-clock budget covers every inner call.
"""

from __future__ import annotations

import enum
import time
from contextlib import contextmanager
from dataclasses import dataclass, field
from typing import Iterator, Protocol

import unified_planning.model as upm
from unified_planning.engines import PlanGenerationResultStatus as Status
from unified_planning.plans import SequentialPlan

from tampddl.motion.types import Pose
from tampddl.solve.abstraction import Abstraction, Refinements
from tampddl.solve.refinements import GroundExplanation
from tampddl.solve.simulate import GroundMotion, ground_motions
from tampddl.solve.task_planner import SOLVED, TaskPlanner


class Outcome(enum.Enum):
    SOLVED = "solved"
    UNSOLVABLE = "unsolvable"  # proven by the task planner, with no refinement in force
    UNSOLVED = "unsolved"  # none within a bound (TAMPEST's horizon): not a proof
    TIMEOUT = "time-out"
    UNSUPPORTED = "unsupported"
    ERROR = "error"


@dataclass
class MotionOutcome:
    path: list[Pose] | None
    explanation: GroundExplanation | None
    planning_time: float = 0.0
    cached: bool = False
    how: str = ""  # how the motion layer answered (`motion.answer`: proof, search, ...)


class MotionOracle(Protocol):
    """Answers ground motion constraints; owns the motion cache and the refinement mode."""

    def check(self, motion: GroundMotion, time_limit: float) -> MotionOutcome: ...


@dataclass
class Statistics:
    iterations: int = 0
    task_planner_calls: int = 0
    refinements_learned: int = 0
    motion_queries: int = 0
    cache_hits: int = 0
    motion_time_limit_doublings: int = 0
    task_planning_time: float = 0.0
    motion_planning_time: float = 0.0
    # motion queries by how they were answered (cache hits are `cache_hits`), and the
    # time each kind took: a disconnection proof, a path found before, a path planned
    # against the fixed map, OMPL's search solving it, OMPL's search failing (its time-out)
    motion_proofs: int = 0
    motion_proof_time: float = 0.0
    motion_reused: int = 0
    motion_reuse_time: float = 0.0
    motion_fixed_map: int = 0
    motion_fixed_map_time: float = 0.0
    motion_searches: int = 0
    motion_search_time: float = 0.0
    motion_failed_searches: int = 0
    motion_failed_search_time: float = 0.0
    # where the rest goes: grounding the abstract problem (once), building each
    # iteration's abstract problem with its refinements, simulating plans to ground motions
    grounding_time: float = 0.0
    abstraction_time: float = 0.0
    simulation_time: float = 0.0
    total_time: float = 0.0
    # every query answered by the motion layer (not the cache), in order: [how, seconds]
    motion_answers: list[list] = field(default_factory=list)

    def record(self, outcome: MotionOutcome) -> None:
        """One motion query's answer."""
        self.motion_queries += 1
        self.cache_hits += outcome.cached
        self.motion_planning_time += outcome.planning_time
        fields = MOTION_FIELDS.get(outcome.how)
        if fields is not None:
            self.motion_answers.append([outcome.how, round(outcome.planning_time, 6)])
            count, seconds = fields
            setattr(self, count, getattr(self, count) + 1)
            setattr(self, seconds, getattr(self, seconds) + outcome.planning_time)


@contextmanager
def timed(statistics: Statistics, name: str) -> Iterator[None]:
    """Add the time the block takes to `statistics.<name>`."""
    began = time.monotonic()
    try:
        yield
    finally:
        setattr(statistics, name, getattr(statistics, name) + time.monotonic() - began)


MOTION_FIELDS = {"proof": ("motion_proofs", "motion_proof_time"),
                 "reuse": ("motion_reused", "motion_reuse_time"),
                 "fixed-map": ("motion_fixed_map", "motion_fixed_map_time"),
                 "search": ("motion_searches", "motion_search_time"),
                 "failed": ("motion_failed_searches", "motion_failed_search_time")}


@dataclass
class SolveResult:
    outcome: Outcome
    plan: SequentialPlan | None = None
    paths: dict[int, list[list[Pose]]] = field(default_factory=dict)  # step → paths
    statistics: Statistics = field(default_factory=Statistics)
    message: str = ""


def unsolvable_message(refinements: Refinements) -> str:
    if not refinements.explanations:
        return "the task planner proved that no plan exists, even ignoring motion"
    return (f"unsolvable (proven): the task planner proved that no plan exists under the "
            f"{len(refinements.explanations)} motion refinement(s) proven from the map")


class Budget:
    def __init__(self, seconds: float | None):
        self.deadline = None if seconds is None else time.monotonic() + seconds

    def left(self) -> float | None:
        return None if self.deadline is None else max(0.0, self.deadline - time.monotonic())

    @property
    def expired(self) -> bool:
        left = self.left()
        return left is not None and left <= 0


def meta_solve(problem: upm.Problem, planner: TaskPlanner, motion: MotionOracle,
               timeout: float | None = None, motion_timeout: float = 1.0,
               statistics: Statistics | None = None) -> SolveResult:
    """`statistics`, when given, is the object updated as the search goes (for a watcher)."""
    started = time.monotonic()
    solver = MetaSolver(problem, planner, motion, Budget(timeout), motion_timeout)
    solver.stats = statistics if statistics is not None else solver.stats
    result = solver.run()
    result.statistics = solver.stats
    solver.stats.total_time = time.monotonic() - started
    return result


class MetaSolver:
    def __init__(self, problem, planner, motion, budget: Budget, motion_timeout: float):
        self.problem, self.planner, self.motion = problem, planner, motion
        self.budget, self.motion_timeout = budget, motion_timeout
        self.refinements = Refinements()
        self.stats = Statistics()
        began = time.monotonic()
        self.abstraction = Abstraction(problem, getattr(planner, "grounded", False))
        self.grounding_time = time.monotonic() - began

    def run(self) -> SolveResult:
        self.stats.grounding_time = self.grounding_time
        while not self.budget.expired:
            self.stats.iterations += 1
            with timed(self.stats, "abstraction_time"):
                abstract, map_back = self.abstraction.for_planner(self.refinements)
            planned = self.planner.solve(abstract, self.budget.left())
            self.stats.task_planner_calls += 1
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
                return SolveResult(Outcome.UNSOLVED, message=f"{self.planner.name} found no "
                                   "plan under the motion refinements proven from the map, "
                                   "and it does not prove that none exists")
            elif planned.status == Status.TIMEOUT:
                break
            elif planned.status == Status.UNSUPPORTED_PROBLEM:
                return SolveResult(Outcome.UNSUPPORTED, message=f"{self.planner.name} does not "
                                   "support this problem")
            elif planned.status in (Status.INTERNAL_ERROR, Status.MEMOUT):
                return SolveResult(Outcome.ERROR, message=f"{self.planner.name}: "
                                   f"{getattr(planned, 'message', '') or planned.status.name}")
            else:
                self.restart()
        return SolveResult(Outcome.TIMEOUT, message="the time limit ran out")

    def restart(self) -> None:
        """No plan under the refinements: perhaps a motion needed more time (Algorithm 1)."""
        self.motion_timeout *= 2
        self.refinements.clear()
        self.stats.motion_time_limit_doublings += 1

    def check(self, abstract: upm.Problem, plan: SequentialPlan) -> SolveResult | None:
        """Algorithm 2: check every motion (all of them, to learn from every failure); the
        result when each one is realisable, else None after refining."""
        paths: dict[int, list[list[Pose]]] = {}
        failed = learned = False
        with timed(self.stats, "simulation_time"):
            motions = ground_motions(self.problem, abstract, plan)
        for motion in motions:
            if self.budget.expired:
                return SolveResult(Outcome.TIMEOUT, message="the time limit ran out")
            outcome = self.motion.check(motion, self.motion_limit())
            self.stats.record(outcome)
            if outcome.path is not None:
                paths.setdefault(motion.step, []).append(outcome.path)
                continue
            failed = True
            if outcome.explanation is not None and self.refinements.add(outcome.explanation):
                learned = True
                self.stats.refinements_learned += 1
        if not failed:
            return SolveResult(Outcome.SOLVED, plan, paths)
        if not learned:
            self.restart()  # nothing new to tell the task planner: give motions more time
        return None

    def motion_limit(self) -> float:
        left = self.budget.left()
        return self.motion_timeout if left is None else min(self.motion_timeout, left)
