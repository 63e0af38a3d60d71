"""The vocabulary of a run, shared by every engine, the outputs and the commands (the role
`unified_planning/engines/results.py` plays for UP): how a run ended (`Outcome`, with its exit
code), where its time went (`Statistics`, `timed`), its wall-clock `Budget`, the motion
oracle's protocol and answers (`MotionOracle`, `MotionOutcome`), an engine's `SolveResult`,
why no plan exists when that is proven (`abstraction.no_plan.NoPlanProof`), and the
`RunReport` that crosses a process boundary in names only (no UP objects): the
meta-engine and TAMPEST in a forked child, PDDLStream in a process of its own."""

from __future__ import annotations

import enum
import time
from contextlib import contextmanager
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Iterator, Protocol

from tampddl.exit_codes import (EXIT_INPUT_ERROR, EXIT_INTERNAL_ERROR, EXIT_OUT_OF_TIME,
                                EXIT_SUCCESS, EXIT_UNSOLVABLE, EXIT_UNSOLVED_INCOMPLETE)

if TYPE_CHECKING:  # for the annotations only: a command reads a report without loading UP
    from unified_planning.plans import SequentialPlan

    from tampddl.abstraction.no_plan import NoPlanProof
    from tampddl.abstraction.refinements import GroundExplanation
    from tampddl.abstraction.simulate import GroundMotion
    from tampddl.motion.types import Pose


class Outcome(enum.Enum):
    """How a run ended; what each one promises is in its comment."""

    SOLVED = "solved"  # a plan whose every motion has a path
    UNSOLVABLE = "unsolvable"  # proven, with only refinements proven from the map in force
    UNSOLVED = "unsolved"  # none within a bound (TAMPEST's horizon): not a proof
    TIMEOUT = "time-out"
    UNSUPPORTED = "unsupported"
    ERROR = "error"

    @property
    def exit_code(self) -> int:
        return OUTCOME_CODES[self]


OUTCOME_CODES = {Outcome.SOLVED: EXIT_SUCCESS, Outcome.UNSOLVABLE: EXIT_UNSOLVABLE,
              Outcome.UNSOLVED: EXIT_UNSOLVED_INCOMPLETE, Outcome.TIMEOUT: EXIT_OUT_OF_TIME,
              Outcome.UNSUPPORTED: EXIT_INPUT_ERROR, Outcome.ERROR: EXIT_INTERNAL_ERROR}
TIME_RAN_OUT = "the time limit ran out"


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

    # Optional (`no_plan.py` looks for it): the component of the fixed map's free space a
    # movable (with the movables it carries, if given) is in at a configuration, 0 in
    # collision, None when nothing is proven.
    # def fixed_map_part(self, movable, configuration, carried=()) -> int | None: ...


@dataclass
class Statistics:
    iterations: int = 0
    task_planner_calls: int = 0
    last_call: str = ""  # how the last task-planner call (TAMPEST: check) ended, in words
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
    # proofs that no plan exists, whatever the planner (`no_plan.py`): before the search
    # and when new proven refinements arrive
    no_plan_checks: int = 0
    no_plan_check_time: float = 0.0
    # temporal plans (`temporal.py`): durations learned from planned paths, pairs of
    # motions kept apart in time, the space-time checks and their time, the plan's makespan
    durations_learned: int = 0
    exclusions_learned: int = 0
    schedule_repairs: int = 0  # plans re-timed so that motions at once keep apart
    spacetime_checks: int = 0
    spacetime_time: float = 0.0
    makespan: float | None = None
    total_time: float = 0.0
    # every query answered by the motion layer (not the cache), in order: [how, seconds]
    motion_answers: list[list] = field(default_factory=list)
    # what the run learned, in words (for `--explain`): the refinements in the order
    # learned, the last abstract plan checked, and the first of its motions without a path
    learned: list[str] = field(default_factory=list)
    last_plan: list[str] = field(default_factory=list)
    last_failure: str = ""
    # the last plan's motions by name, for the picture: {"step" (1-based), "movable",
    # "through" (start, then each waypoint), "answer" ("path", "no path", "" unchecked)}
    last_motions: list[dict] = field(default_factory=list)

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
    """An engine's answer, over the UP problem's own actions (in the solving process)."""

    outcome: Outcome
    plan: SequentialPlan | None = None
    paths: dict[int, list[list[Pose]]] = field(default_factory=dict)  # step → paths
    statistics: Statistics = field(default_factory=Statistics)
    message: str = ""
    proof: NoPlanProof | None = None  # why no plan exists, when that is proven
    # a temporal plan: (start, duration) of each step, and each path's time at each pose
    schedule: list[tuple[float, float]] = field(default_factory=list)
    times: dict[int, list[list[float]]] = field(default_factory=dict)


class Budget:
    """One wall-clock limit for a whole run, counted down across every inner call."""

    def __init__(self, seconds: float | None):
        self.deadline = None if seconds is None else time.monotonic() + seconds

    def left(self) -> float | None:
        return None if self.deadline is None else max(0.0, self.deadline - time.monotonic())

    @property
    def expired(self) -> bool:
        left = self.left()
        return left is not None and left <= 0


@dataclass
class RunReport:
    """What crosses the process boundary: names only, no UP objects."""

    outcome: Outcome
    steps: list[tuple[str, tuple[str, ...]]] = field(default_factory=list)
    paths: dict[int, list[list[tuple[float, ...]]]] = field(default_factory=dict)
    statistics: Statistics = field(default_factory=Statistics)
    message: str = ""
    solver_pid: int | None = None  # the child, whose process group was killed at the end
    metric: float | None = None  # the plan's value of the problem's metric, if it has one
    proof: NoPlanProof | None = None  # why no plan exists, when that is proven
    schedule: list[tuple[float, float]] = field(default_factory=list)  # temporal plans
    times: dict[int, list[list[float]]] = field(default_factory=dict)
