"""Solved counts and times on a generated grid of the paper's domains, per solver.

Generates the instances with `tampddl bench generate DOMAIN --grid GRID`, then solves each
one with each solver, one `tampddl solve` process at a time (seed 0), and prints per
instance the outcome, the solve's own time and task-planner calls (and an error's last line
on standard error), then the solved count and the median time per solver. `--tree` runs
another source tree's `tampddl` (e.g. the main checkout) on the same instances, for a
before/after comparison: `--tree A --tree B` prints both side by side.

Usage: python benchmarks/paper_grids.py maze,delivery,maze3d [--grid small|paper]
           [--solvers tampest,tamp[tamer]] [--timeout 60] [--tree DIR ...] [--limit N]
           [--every N] [--only NAME,...] [--keep DIR]

`--keep DIR` keeps each solve's statistics file there (DIR/TREE-SOLVER-INSTANCE.json), for
looking into the failures afterwards. A solver written `tampest/z3` or `tampest/sat` is
TAMPEST with that `--tampest-solver`. With two columns, the last line is the time ratio
(first over second, geometric mean) on the instances both solved.
"""

from __future__ import annotations

import argparse
import math
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

HERE = Path(__file__).resolve().parents[1]


@dataclass
class Run:
    outcome: str
    seconds: float  # the solve's own total time (wall clock when there are no statistics)
    calls: int
    message: str = ""  # an error's last line on standard error

    @property
    def solved(self) -> bool:
        return self.outcome == "solved"


def generate(domain: str, grid: str, folder: Path) -> list[tuple[str, Path, Path]]:
    """The grid's instances as (name, domain file, problem file); `maze3d` and the like are
    the 3D worlds (`--dim 3d`)."""
    target = folder / domain
    base, dim = (domain[:-2], "3d") if domain.endswith("3d") else (domain, "2d")
    subprocess.run([sys.executable, "-m", "tampddl", "bench", "generate", base, "--dim", dim,
                    "--grid", grid, "-o", str(target)], check=True, stdout=subprocess.DEVNULL,
                   env=environment(HERE))
    problems = sorted(p for p in target.glob(f"{domain}-*.pddl"))
    return [(p.stem, target / "domain.pddl", p) for p in problems]


def environment(tree: Path) -> dict[str, str]:
    return {**os.environ, "PYTHONPATH": str(tree)}


def solve(tree: Path, domain: Path, problem: Path, solver: str, timeout: float,
          folder: Path, keep: Path | None = None) -> Run:
    stats = (keep / f"{tree.name}-{solver.replace('/', '-')}-{problem.stem}.json" if keep
             else folder / f"stats-{time.monotonic_ns()}.json")
    planner, _, sat_solver = solver.partition("/")
    options = ["--tampest-solver", sat_solver] if sat_solver else []
    began = time.monotonic()
    finished = subprocess.run([sys.executable, "-m", "tampddl", "solve", str(domain),
                               str(problem), "--planner", planner, *options,
                               "--timeout", str(timeout),
                               "--seed", "0", "--stats-file", str(stats)],
                              cwd=problem.parent, env=environment(tree), text=True,
                              stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, check=False)
    said = [line for line in finished.stderr.splitlines() if line.strip()]
    last = said[-1] if said else ""
    if not stats.exists():
        return Run("no statistics", time.monotonic() - began, 0, last)
    document = json.loads(stats.read_text())
    return Run(document["outcome"], document["total_time"], document["task_planner_calls"],
               last if document["outcome"] == "error" else "")


def chosen(instances: list[tuple[str, Path, Path]], args: argparse.Namespace) -> list:
    """Every N-th of the instances (or those named by --only), at most --limit."""
    if args.only:
        names = set(args.only.split(","))
        instances = [i for i in instances if i[0] in names]
    return instances[:: args.every][: args.limit]


def cell(run: Run) -> str:
    if run.solved:
        return f"solved, {run.seconds:.1f} s, {run.calls} calls"
    said = f" ({run.message})" if run.message else ""
    return f"{run.outcome}, {run.seconds:.0f} s{said}"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("domains", help="comma-separated: doors, maze, delivery, rovers, "
                        "maze3d, delivery3d, rovers3d")
    parser.add_argument("--grid", default="small", choices=("small", "paper"))
    parser.add_argument("--solvers", default="tampest,tamp[tamer]")
    parser.add_argument("--timeout", type=float, default=60.0)
    parser.add_argument("--tree", action="append", type=Path,
                        help="source tree to run (repeat for a comparison; default: this one)")
    parser.add_argument("--limit", type=int, help="only the first N instances per domain")
    parser.add_argument("--every", type=int, default=1,
                        help="every N-th instance of each domain's grid (a spread sample)")
    parser.add_argument("--only", help="comma-separated instance names (e.g. a sample's "
                        "failures to rerun)")
    parser.add_argument("--keep", type=Path, help="keep the statistics files in this folder")
    args = parser.parse_args()
    trees = [t.resolve() for t in (args.tree or [HERE])]
    solvers = args.solvers.split(",")
    columns = [(tree, solver) for solver in solvers for tree in trees]
    names = {tree: tree.name for tree in trees}
    runs: dict[tuple[Path, str], list[Run]] = {column: [] for column in columns}
    if args.keep:
        args.keep.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory() as scratch:
        folder = Path(scratch)
        print(f"load average at start: {os.getloadavg()[0]:.1f}; limit {args.timeout:.0f} s")
        print("| instance | " + " | ".join(f"{s} ({names[t]})" for t, s in columns) + " |")
        print("| --- " * (len(columns) + 1) + "|")
        for domain in args.domains.split(","):
            for name, domain_file, problem in chosen(generate(domain, args.grid, folder), args):
                found = []
                for column in columns:
                    run = solve(column[0], domain_file, problem, column[1], args.timeout,
                                folder, args.keep)
                    runs[column].append(run)
                    found.append(cell(run))
                print(f"| {name} | " + " | ".join(found) + " |", flush=True)
        print("| solved | " + " | ".join(
            f"{sum(r.solved for r in runs[c])}/{len(runs[c])}" for c in columns) + " |")
        print("| median time, solved | " + " | ".join(
            f"{statistics.median([r.seconds for r in runs[c] if r.solved]):.1f} s"
            if any(r.solved for r in runs[c]) else "-" for c in columns) + " |")
        if len(columns) == 2:
            print(time_ratio(*(runs[c] for c in columns)))
        print(f"load average at end: {os.getloadavg()[0]:.1f}")


def time_ratio(first: list[Run], second: list[Run]) -> str:
    both = [(a.seconds, b.seconds) for a, b in zip(first, second) if a.solved and b.solved]
    if not both:
        return "time ratio: no instance solved by both"
    mean = math.exp(statistics.mean(math.log(max(a, 0.01) / max(b, 0.01)) for a, b in both))
    return f"time ratio, first / second column, on the {len(both)} solved by both: {mean:.2f}x"


if __name__ == "__main__":
    main()
