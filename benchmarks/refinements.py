"""Do refinements matter? Doors with 4 doors and 10 extra robot configurations behind the
closed doors, solved once per refinement mode (the paper's section 7): task-planner calls,
refinements learned, time. Prints a Markdown table; `all` should need the fewest calls.

Usage: python benchmarks/refinements.py [--planner tamer] [--timeout 300] [--seed 0]
"""

from __future__ import annotations

import argparse
import shutil
import warnings
import sys
import tempfile
import time
from pathlib import Path

from unified_planning.environment import get_environment

from tampddl.frontend import load
from tampddl.lower.up import lower_to_up
from tampddl.solve.meta import meta_solve
from tampddl.solve.motion_oracle import UpMotionOracle
from tampddl.solve.task_planner import TaskPlanner

DOORS = Path(__file__).resolve().parents[1] / "examples" / "doors"
MODES = ("all", "reachable", "obstacles", "none")
# Two per room behind d0..d2 and four behind d3, clear of walls, pockets and buttons.
EXTRA = {f"e{n}": pose for n, pose in enumerate([
    (21.3, 6, 0), (21.3, 26, 0), (31.3, 6, 0), (31.3, 26, 0), (41.3, 6, 0), (41.3, 26, 0),
    (51.3, 6, 0), (51.3, 11, 0), (56, 6, 1.5708), (51.3, 26, 0)], start=1)}


def write_instance(folder: Path) -> tuple[Path, Path]:
    for name in ("domain.pddl", "doors-4.map.yaml", "doors-4.png"):
        shutil.copy(DOORS / name, folder / name)
    names = " ".join(EXTRA)
    problem = (DOORS / "doors-4.pddl").read_text().replace(
        "s g b0 b1 b2 b3 - robot-conf", f"s g b0 b1 b2 b3 {names} - robot-conf")
    (folder / "doors-4x.pddl").write_text(problem.replace('"doors-4.yaml"', '"doors-4x.yaml"'))
    manifest = (DOORS / "doors-4.yaml").read_text()
    lines = "".join(f"  {n}: [{x}, {y}, {yaw}]\n" for n, (x, y, yaw) in EXTRA.items())
    (folder / "doors-4x.yaml").write_text(manifest.rstrip() + "\n" + lines)
    return folder / "domain.pddl", folder / "doors-4x.pddl"


def run(domain: Path, problem: Path, mode: str, planner: str, timeout: float, seed: int):
    result = load(domain, [problem])
    if result.has_errors:
        raise SystemExit("\n".join(str(d) for d in result.diagnostics))
    task = result.tasks[0]
    up_problem = lower_to_up(task).problem
    oracle = UpMotionOracle(up_problem, None, mode, seed, given_workspace=task.manifest.workspace)
    started = time.perf_counter()
    solved = meta_solve(up_problem, TaskPlanner(planner), oracle, timeout, 1.0)
    return solved, time.perf_counter() - started


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--planner", default="tamer")
    parser.add_argument("--timeout", type=float, default=300.0)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    get_environment().credits_stream = None
    warnings.filterwarnings("ignore", category=UserWarning)  # Tamer: "does not support timeout"
    with tempfile.TemporaryDirectory() as folder:
        domain, problem = write_instance(Path(folder))
        print(f"Doors, 4 doors, {len(EXTRA)} extra configurations; task planner "
              f"{args.planner}; seed {args.seed}; limit {args.timeout:.0f} s per mode\n")
        print("| mode | outcome | plan length | task-planner calls | refinements | "
              "motion queries | task planning (s) | motion planning (s) | total (s) |")
        print("| --- | --- | --- | --- | --- | --- | --- | --- | --- |")
        for mode in MODES:
            solved, elapsed = run(domain, problem, mode, args.planner, args.timeout, args.seed)
            stats = solved.statistics
            length = len(solved.plan.actions) if solved.plan is not None else "-"
            print(f"| {mode} | {solved.outcome.value} | {length} | {stats.task_planner_calls} | "
                  f"{stats.refinements_learned} | {stats.motion_queries} | "
                  f"{stats.task_planning_time:.1f} | {stats.motion_planning_time:.1f} | "
                  f"{elapsed:.1f} |", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
