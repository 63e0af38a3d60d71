"""One way into every engine that runs inside this process: the meta-engine over a task
planner (a UP engine or an IPC binary) and TAMPEST. A caller (`solve`'s child process, a
benchmark) builds the motion oracle and hands over the planner `planners.make_planner` chose;
it need not know which engine that is. PDDLStream runs in a process of its own
(`pddlstream_run`)."""

from __future__ import annotations

from typing import Callable

import unified_planning.model as upm

from tampddl.solve.result import MotionOracle, SolveResult, Statistics


def run_engine(problem: upm.Problem, planner, oracle: MotionOracle, timeout: float | None,
               motion_timeout: float,
               watch: Callable[[Statistics], None] | None = None) -> SolveResult:
    """Solve with the engine `planner` belongs to; `watch`, when given, is handed the
    statistics the engine updates as it goes, before it starts."""
    from tampddl.abstraction.temporal import is_temporal
    from tampddl.solve.tampest import TampestPlanner

    if is_temporal(problem):
        from tampddl.solve.temporal import temporal_meta_solve

        statistics = Statistics()
        if watch is not None:
            watch(statistics)
        return temporal_meta_solve(problem, planner, oracle, timeout, motion_timeout,
                                   statistics)
    if isinstance(planner, TampestPlanner):
        from tampddl.solve.tampest.search import TampestStatistics, tampest_solve

        statistics = TampestStatistics()
        if watch is not None:
            watch(statistics)
        return tampest_solve(problem, oracle, timeout, motion_timeout, planner.horizon,
                             statistics, planner.solver)
    from tampddl.solve.meta import meta_solve

    statistics = Statistics()
    if watch is not None:
        watch(statistics)
    return meta_solve(problem, planner, oracle, timeout, motion_timeout, statistics)
