"""Which task planner should `solve` use by default? Every shipped example with each
installed planner under the meta-engine: outcome, calls and time. Prints a Markdown table.

Usage: python benchmarks/planners.py [--timeout 300] [--seed 0]
"""

from __future__ import annotations

import argparse
import sys
import time
import warnings
from pathlib import Path

from unified_planning.environment import get_environment

from tampddl.frontend import load
from tampddl.lower.up import lower_to_up
from tampddl.solve.meta import meta_solve
from tampddl.solve.motion_oracle import UpMotionOracle
from tampddl.solve.task_planner import TaskPlanner

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
INSTANCES = [("doors-1", "doors/domain.pddl", "doors/doors-1.pddl"),
             ("doors-2", "doors/domain.pddl", "doors/doors-2.pddl"),
             ("doors-4", "doors/domain.pddl", "doors/doors-4.pddl"),
             ("maze", "maze/domain.pddl", "maze/problem.pddl")]
PLANNERS = ("tamer", "enhsp", "fast-downward")


def run(domain: Path, problem: Path, planner: str, timeout: float, seed: int) -> str:
    task = load(domain, [problem]).tasks[0]
    up_problem = lower_to_up(task).problem
    oracle = UpMotionOracle(up_problem, None, "all", seed, given_workspace=task.manifest.workspace)
    started = time.perf_counter()
    result = meta_solve(up_problem, TaskPlanner(planner), oracle, timeout, 1.0)
    stats = result.statistics
    return (f"{result.outcome.value}, {stats.task_planner_calls} calls, "
            f"{time.perf_counter() - started:.1f} s (task {stats.task_planning_time:.1f} s)")


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--timeout", type=float, default=300.0)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    get_environment().credits_stream = None
    warnings.filterwarnings("ignore", category=UserWarning)  # Tamer: "does not support timeout"
    print(f"meta-engine, refinements `all`, seed {args.seed}, limit {args.timeout:.0f} s\n")
    print("| instance | " + " | ".join(PLANNERS) + " |")
    print("| --- |" + " --- |" * len(PLANNERS))
    for name, domain, problem in INSTANCES:
        cells = [run(EXAMPLES / domain, EXAMPLES / problem, planner, args.timeout, args.seed)
                 for planner in PLANNERS]
        print(f"| {name} | " + " | ".join(cells) + " |", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
