"""Disconnection proofs on and off, side by side in one run: each instance is solved by
`tampddl solve` with `--motion-proofs on` and `off` (each in its own process, same limit),
and every motion query of both runs is read back from the statistics file.

Prints, per instance and task planner: the outcome and time of both runs (the solve's own
"Total time", without the process's start-up and front end) and their ratio,
the task-planner calls of both, the median time of a failed motion query in both, and the
share of failed queries that a proof answered. Then the totals (solved counts, median
ratio).

Instances: the examples (Doors 1, 2, 4 and the Maze) and the project's own drawing of the
paper's Doors maps with 6, 8 and 10 doors; `--grid` runs the paper's whole Doors grid
(24 instances, benchmarks/doors_grid.py) instead.

Usage: python benchmarks/motion_proofs.py [--grid] [--planners tamer,tampest]
                                          [--timeout 60] [--seed 0] [--on-only]
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from doors_grid import GRID, write_instance  # noqa: E402

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


@dataclass
class Run:
    outcome: str
    seconds: float
    calls: int
    failed: list[float]  # seconds of every failed motion query (proven or searched)
    proven: int  # how many of them a proof answered

    @property
    def solved(self) -> bool:
        return self.outcome == "solved"


def instances(grid: bool, folder: Path) -> list[tuple[str, Path, Path]]:
    found = []
    if not grid:
        for n in (1, 2, 4):
            found.append((f"doors-{n}", EXAMPLES / "doors" / "domain.pddl",
                          EXAMPLES / "doors" / f"doors-{n}.pddl"))
        found.append(("maze", EXAMPLES / "maze" / "domain.pddl", EXAMPLES / "maze" / "problem.pddl"))
        cells = [(n, 0, 0) for n in (6, 8, 10)]
    else:
        cells = GRID
    for n, reachable, unreachable in cells:
        name = f"doors-{n}-{reachable}-{unreachable}"
        found.append((name, *write_instance(folder / name, n, reachable, unreachable)))
    return found


def solve(domain: Path, problem: Path, planner: str, proofs: str, timeout: float,
          seed: int, folder: Path) -> Run:
    stats = folder / f"stats-{planner}-{proofs}-{time.monotonic_ns()}.json"
    subprocess.run([sys.executable, "-m", "tampddl", "solve", str(domain), str(problem),
                    "--planner", planner, "--motion-proofs", proofs, "--timeout", str(timeout),
                    "--seed", str(seed), "--stats-file", str(stats)],
                   stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, check=False)
    if not stats.exists():
        return Run("no statistics", timeout, 0, [], 0)
    document = json.loads(stats.read_text())
    answers = document.get("motion_answers", [])
    failed = [s for how, s in answers if how in ("proof", "failed")]
    # the solve's own time (what its "Total time" line says), not the process start-up
    return Run(document["outcome"], document["total_time"], document["task_planner_calls"],
               failed, sum(how == "proof" for how, _ in answers))


def median_ms(values: list[float]) -> str:
    return f"{statistics.median(values) * 1000:.1f}" if values else "-"


def row(name: str, planner: str, off: Run, on: Run) -> str:
    ratio = f"{off.seconds / on.seconds:.1f}x" if on.solved and off.seconds else "-"
    share = f"{on.proven}/{len(on.failed)}" if on.failed else "-"
    return (f"| {name} | {planner} | {off.outcome} | {off.seconds:.1f} | {off.calls} | "
            f"{median_ms(off.failed)} | {on.outcome} | {on.seconds:.1f} | {on.calls} | "
            f"{median_ms(on.failed)} | {share} | {ratio} |")


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--grid", action="store_true", help="the paper's 24 Doors instances")
    parser.add_argument("--planners", default="tamer,tampest")
    parser.add_argument("--timeout", type=float, default=60.0)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--on-only", action="store_true",
                        help="proofs on only (no comparison): a planner's solved count")
    args = parser.parse_args()
    print("| instance | planner | off: outcome | time (s) | calls | failed query median (ms) "
          "| on: outcome | time (s) | calls | failed query median (ms) | proven / failed "
          "| time off / on |")
    print("|" + " --- |" * 12)
    runs: list[tuple[Run, Run]] = []
    with tempfile.TemporaryDirectory() as scratch:
        folder = Path(scratch)
        for name, domain, problem in instances(args.grid, folder):
            for planner in args.planners.split(","):
                off = Run("not run", 0.0, 0, [], 0) if args.on_only else \
                    solve(domain, problem, planner, "off", args.timeout, args.seed, folder)
                on = solve(domain, problem, planner, "on", args.timeout, args.seed, folder)
                runs.append((off, on))
                print(row(name, planner, off, on), flush=True)
    solved_off = sum(off.solved for off, _ in runs)
    solved_on = sum(on.solved for _, on in runs)
    failed_off = [s for off, _ in runs for s in off.failed]
    failed_on = [s for _, on in runs for s in on.failed]
    proven = sum(on.proven for _, on in runs)
    ratios = [off.seconds / on.seconds for off, on in runs if on.solved and off.seconds]
    print()
    print(f"solved: proofs off {solved_off}/{len(runs)}, on {solved_on}/{len(runs)} "
          f"(limit {args.timeout:.0f} s)")
    print(f"failed motion queries: off {len(failed_off)}, median {median_ms(failed_off)} ms; "
          f"on {len(failed_on)}, median {median_ms(failed_on)} ms, {proven} proven "
          f"({proven / max(1, len(failed_on)):.0%})")
    if ratios:
        print(f"whole-solve time off / on: median {statistics.median(ratios):.1f}x "
              f"(a time-out counts as its limit)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
