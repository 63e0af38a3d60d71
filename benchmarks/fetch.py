"""Fetch (carrying, and chairs in the doorways): generated instances (`tampddl bench generate
fetch`, tampddl/bench/fetch.py) solved by the meta-engine (its default task planner), TAMPEST
and PDDLStream through the lowering (derived encoding, incremental algorithm), each run a
fresh `tampddl solve` process with the same wall-clock limit; `solve` checks every plan's
motions before it reports it solved. Prints a Markdown table: outcome and wall-clock time
per run, solved counts, and the median ratio of each solver's time to the meta-engine's on
the instances both solved.

Usage: PDDLSTREAM_HOME=... python benchmarks/fetch.py [--timeout 120] [--seed 0]
       [--grid default|full] [--only fetch-1b-2r-0c,...]
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
from pathlib import Path

from pddlstream_vs_tampddl import ROOT, run

sys.path.insert(0, str(ROOT))  # run from a checkout
from tampddl.bench.fetch import GRID_FULL, write_instance  # noqa: E402

# (boxes, rooms, chairs): every size of the ranges at least once, in 8 runs per solver
DEFAULT = [(1, 2, 0), (1, 2, 1), (2, 2, 0), (2, 3, 1), (3, 3, 0), (1, 3, 2), (4, 2, 0),
           (2, 4, 2)]
SOLVERS = {"meta-engine": [], "tampest": ["--planner", "tampest"],
           "pddlstream incremental": ["--planner", "pddlstream:incremental"]}
BASELINE = "meta-engine"


def median_ratio(times: dict, solver: str) -> str:
    ratios = sorted(times[solver][i] / times[BASELINE][i] for i in times[solver]
                    if i in times[BASELINE])
    if not ratios:
        return "-"
    middle = len(ratios) // 2
    value = ratios[middle] if len(ratios) % 2 else (ratios[middle - 1] + ratios[middle]) / 2
    return f"{value:.2f} (on {len(ratios)})"


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--timeout", type=float, default=120.0)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--grid", choices=["default", "full"], default="default")
    parser.add_argument("--only", help="comma-separated instance names")
    args = parser.parse_args()
    sizes = GRID_FULL if args.grid == "full" else DEFAULT
    commit = subprocess.run(["git", "-C", str(ROOT), "rev-parse", "--short", "HEAD"],
                            capture_output=True, text=True).stdout.strip() or "unknown"
    load = " ".join(f"{x:.2f}" for x in os.getloadavg())
    print(f"commit {commit}, seed {args.seed}, limit {args.timeout:g} s per run, wall clock "
          f"of the whole `tampddl solve` process, load average at the start {load}\n")
    print("| instance (boxes, rooms, chairs) | " + " | ".join(SOLVERS) + " |")
    print("| --- |" + " --- |" * len(SOLVERS))
    times: dict[str, dict[str, float]] = {s: {} for s in SOLVERS}
    chosen = 0
    with tempfile.TemporaryDirectory(prefix="fetch-bench-") as scratch:
        for boxes, rooms, chairs in sizes:
            name = f"fetch-{boxes}b-{rooms}r-{chairs}c"
            if args.only and name not in args.only.split(","):
                continue
            chosen += 1
            domain, problem = write_instance(Path(scratch) / name, boxes, rooms, chairs)
            cells = []
            for solver, options in SOLVERS.items():
                outcome, seconds = run(domain, problem, options, args.timeout, args.seed)
                if outcome == "solved":
                    times[solver][name] = seconds
                cells.append(f"{outcome}, {seconds:.1f} s")
            print(f"| {name} | " + " | ".join(cells) + " |", flush=True)
    print("| solved | " + " | ".join(f"{len(times[s])}/{chosen}" for s in SOLVERS) + " |")
    print(f"| median time ratio to the {BASELINE} | "
          + " | ".join(median_ratio(times, s) for s in SOLVERS) + " |")
    load = " ".join(f"{x:.2f}" for x in os.getloadavg())
    print(f"\nload average at the end {load}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
