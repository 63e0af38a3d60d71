"""PDDLStream against tampddl's own solvers on the same instances, each run a fresh process with
the same wall-clock limit: `tampddl solve` with the meta-engine (default task planner, Tamer)
and with TAMPEST, and `tampddl solve --planner pddlstream:adaptive|incremental` (the problem
converted with the derived encoding, docs/pddlstream.md). Every plan is validated by `solve`
before it counts. Prints a Markdown table: outcome and wall-clock time per run, solved
counts, and the median ratio of each solver's time to the meta-engine's on the instances
both solved.

Usage: PDDLSTREAM_HOME=... python benchmarks/pddlstream_vs_tampddl.py [--timeout 300]
       [--seed 0] [--only doors-1,maze]
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "examples"
INSTANCES = [("doors-1", "doors/domain.pddl", "doors/doors-1.pddl"),
             ("doors-2", "doors/domain.pddl", "doors/doors-2.pddl"),
             ("doors-4", "doors/domain.pddl", "doors/doors-4.pddl"),
             ("maze", "maze/domain.pddl", "maze/problem.pddl")]
SOLVERS = {"meta-engine (tamer)": [], "tampest": ["--planner", "tampest"],
           "pddlstream adaptive": ["--planner", "pddlstream:adaptive"],
           "pddlstream incremental": ["--planner", "pddlstream:incremental"]}
BASELINE = "meta-engine (tamer)"
OUTCOMES = {0: "solved", 11: "unsolvable", 12: "unsolved", 23: "time-out"}


def run(domain: Path, problem: Path, options: list[str], timeout: float,
        seed: int) -> tuple[str, float]:
    """(outcome, wall-clock seconds of the whole process, start-up included)."""
    command = [sys.executable, "-m", "tampddl", "solve", str(domain), str(problem),
               "--timeout", f"{timeout:g}", "--seed", str(seed), *options]
    started = time.monotonic()
    try:  # `solve` enforces the limit itself; this is only a safety net
        done = subprocess.run(command, capture_output=True, text=True, timeout=timeout + 30)
        outcome = OUTCOMES.get(done.returncode, f"error {done.returncode}")
    except subprocess.TimeoutExpired:
        outcome = "time-out"
    return outcome, time.monotonic() - started


def median_ratio(times: dict, solver: str) -> str:
    ratios = [times[solver][i] / times[BASELINE][i] for i in times[solver]
              if i in times[BASELINE]]
    return f"{statistics.median(ratios):.2f}" if ratios else "-"


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--timeout", type=float, default=300.0)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--only", help="comma-separated instance names")
    args = parser.parse_args()
    chosen = [i for i in INSTANCES if not args.only or i[0] in args.only.split(",")]
    commit = subprocess.run(["git", "-C", str(ROOT), "rev-parse", "--short", "HEAD"],
                            capture_output=True, text=True).stdout.strip() or "unknown"
    print(f"commit {commit}, seed {args.seed}, limit {args.timeout:g} s per run, "
          "wall clock of the whole `tampddl solve` process\n")
    print("| instance | " + " | ".join(SOLVERS) + " |")
    print("| --- |" + " --- |" * len(SOLVERS))
    times: dict[str, dict[str, float]] = {s: {} for s in SOLVERS}
    for name, domain, problem in chosen:
        cells = []
        for solver, options in SOLVERS.items():
            outcome, seconds = run(EXAMPLES / domain, EXAMPLES / problem, options,
                                   args.timeout, args.seed)
            if outcome == "solved":
                times[solver][name] = seconds
            cells.append(f"{outcome}, {seconds:.1f} s")
        print(f"| {name} | " + " | ".join(cells) + " |", flush=True)
    print("| solved | " + " | ".join(f"{len(times[s])}/{len(chosen)}" for s in SOLVERS) + " |")
    print(f"| median time ratio to {BASELINE} | "
          + " | ".join(median_ratio(times, s) for s in SOLVERS) + " |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
