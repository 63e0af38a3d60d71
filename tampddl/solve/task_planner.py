"""Calling an off-the-shelf UP oneshot planner on the abstract problem.

Object fluents are compiled away (UP's UsertypeFluentsRemover) for planners that lack them,
and the plan is mapped back; the planner's status is kept as it is, so a time-out stays a
time-out and only a proof makes a problem unsolvable.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import unified_planning.model as upm
from unified_planning.engines import CompilationKind, PlanGenerationResultStatus as Status
from unified_planning.plans import SequentialPlan
from unified_planning.shortcuts import Compiler, OneshotPlanner

SOLVED = frozenset({Status.SOLVED_SATISFICING, Status.SOLVED_OPTIMALLY})


@dataclass
class TaskPlanResult:
    status: Status
    plan: SequentialPlan | None
    time: float


@dataclass
class TaskPlanner:
    """One UP engine by name; `solve` is called once per meta-engine iteration."""

    name: str
    engine: object | None = None  # an engine instance (inside a UP meta-engine), else by name
    # plan a grounded problem: for planners that multiply out disjunctive preconditions
    grounded: bool | None = None
    calls: int = 0
    compiled: bool = False  # whether object fluents had to be compiled away

    def __post_init__(self) -> None:
        if self.grounded is None:
            self.grounded = self.name.startswith("fast-downward") or "Fast Downward" in self.name

    def solve(self, problem: upm.Problem, timeout: float | None) -> TaskPlanResult:
        start = time.perf_counter()
        self.calls += 1
        if self.engine is not None:
            result, map_back = self.run(self.engine, problem, timeout)
        else:
            with OneshotPlanner(name=self.name) as planner:
                result, map_back = self.run(planner, problem, timeout)
        plan = result.plan
        if plan is not None and map_back is not None:
            plan = plan.replace_action_instances(map_back)
        status = result.status if plan is not None or result.status not in SOLVED \
            else Status.INTERNAL_ERROR
        return TaskPlanResult(status, plan, time.perf_counter() - start)

    def run(self, planner, problem: upm.Problem, timeout: float | None):
        """One engine both decides whether it takes the problem as it is and plans it."""
        target, map_back = problem, None
        if not planner.supports(problem.kind):
            target, map_back = self.compile(problem)
        return planner.solve(target, timeout=timeout), map_back

    def compile(self, problem: upm.Problem):
        """Object fluents compiled away, and the map back for the plans."""
        kind = CompilationKind.USERTYPE_FLUENTS_REMOVING
        with Compiler(problem_kind=problem.kind, compilation_kind=kind) as compiler:
            compiled = compiler.compile(problem, kind)
        self.compiled = True
        return compiled.problem, compiled.map_back_action_instance
