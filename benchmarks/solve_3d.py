"""Solve times of the smallest 3D benchmark instances: `tampddl bench generate DOMAIN --dim 3d
--grid small`, then `tampddl solve` (meta-engine over Tamer, and TAMPEST) and `tampddl
validate` on each instance chosen, one process each. Prints a Markdown table: outcome, total
time, and where it went (motion planning, failed SE(3) searches, task planning).

Usage: python benchmarks/solve_3d.py [--timeout 600] [--seed 0] [--planners tamer,tampest]
                                    [--domains maze,delivery,rovers]
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
from pathlib import Path

INSTANCES = (("maze", "maze3d-1-0"), ("delivery", "delivery3d-1-1000-1"),
             ("rovers", "rovers3d-2-1"))  # rovers-2-0 (no objective): Tamer fails, in 2D too


def tampddl(*args: str, timeout: float) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "tampddl", *args], capture_output=True,
                          text=True, timeout=timeout)


def solve(folder: Path, name: str, planner: str, timeout: float, seed: int) -> str:
    files = [str(folder / "domain.pddl"), str(folder / f"{name}.pddl")]
    out = folder / f"{name}-{planner}"
    stats = out.with_suffix(".stats.json")
    done = tampddl("solve", *files, "--planner", planner, "--timeout", str(timeout),
                   "--seed", str(seed), "--plan-file", str(out.with_suffix(".plan")),
                   "--paths-file", str(out.with_suffix(".paths.json")),
                   "--stats-file", str(stats), timeout=timeout + 60)
    if not stats.is_file():
        return f"| {name} | {planner} | exit {done.returncode} | | | | | |"
    s = json.loads(stats.read_text())
    valid = "-"
    if done.returncode == 0:
        checked = tampddl("validate", *files, str(out.with_suffix(".plan")),
                          str(out.with_suffix(".paths.json")), timeout=600)
        valid = "yes" if checked.returncode == 0 else "NO"
    return (f"| {name} | {planner} | {s['outcome']} | {valid} | {s['total_time']:.1f} | "
            f"{s['motion_planning_time']:.1f} | {s['motion_failed_searches']} "
            f"({s['motion_failed_search_time']:.1f} s) | {s['task_planning_time']:.1f} |")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--timeout", type=float, default=600)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--planners", default="tamer,tampest")
    parser.add_argument("--domains", default="maze,delivery,rovers")
    args = parser.parse_args()
    print("| instance | planner | outcome | valid | total s | motion s | failed searches "
          "| task s |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- |")
    with tempfile.TemporaryDirectory() as tmp:
        for domain, name in INSTANCES:
            if domain not in args.domains.split(","):
                continue
            folder = Path(tmp) / domain
            tampddl("bench", "generate", domain, "--dim", "3d", "--grid", "small",
                    "--seed", str(args.seed), "-o", str(folder), timeout=300).check_returncode()
            for planner in args.planners.split(","):
                print(solve(folder, name, planner, args.timeout, args.seed), flush=True)


if __name__ == "__main__":
    main()
