"""Timed Doors and timed Delivery (tampddl/bench/timed.py: the paper's Doors map with 1-2
doors and its Delivery map with 2-3 parcels, 1-3 robots that move at once; not in the paper):
each instance solved by `tampddl solve` (the temporal meta-engine over the domain's task
planner in PLANNERS) as a fresh process with a wall-clock limit; `solve` validates every
plan before it reports it solved. Prints a Markdown table per instance: outcome, wall-clock
time, makespan, the sequential total (the sum of the plan's durations: its steps one after
another), makespan / sequential total, and the share of the solve's total time spent in the
space-time checks of motions at once; then a line per domain and robot count against the
target (3 robots: makespan at most TARGET of the sequential total).

Usage: python benchmarks/temporal.py [--timeout 120] [--domains timed-doors,timed-delivery]
       [--only timed-doors-1d-2r,...]
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
from dataclasses import dataclass
from pathlib import Path

from pddlstream_vs_tampddl import ROOT, run

sys.path.insert(0, str(ROOT))  # run from a checkout
from tampddl.bench.generate import write_grid  # noqa: E402
from tampddl.bench.generate import generate_grid  # noqa: E402
from tampddl.plan_files import makespan, read_timed_plan  # noqa: E402

TARGET = 0.6  # with 3 robots, makespan / sequential total at most this
# Tamer finds no first plan for timed Delivery (not in 60 s on its 1-robot instance, with the
# numeric capacity or without it); Kairos does
PLANNERS = {"timed-doors": "tamer", "timed-delivery": "kairos"}


@dataclass
class Row:
    domain: str
    name: str
    robots: int
    outcome: str
    seconds: float
    makespan: float | None = None
    sequential: float | None = None
    spacetime_share: float | None = None

    @property
    def ratio(self) -> float | None:
        return self.makespan / self.sequential if self.makespan and self.sequential else None

    def cells(self) -> list[str]:
        def num(value: float | None, form: str) -> str:
            return "-" if value is None else format(value, form)
        return [self.name, self.outcome, f"{self.seconds:.1f}", num(self.makespan, ".1f"),
                num(self.sequential, ".1f"), num(self.ratio, ".2f"),
                num(self.spacetime_share and 100 * self.spacetime_share, ".1f")]


def solve(folder: Path, domain: str, name: str, robots: int, timeout: float) -> Row:
    """One fresh `tampddl solve`; the makespan and durations read back from its plan file."""
    stats, plan = folder / f"{name}.stats.json", folder / f"{name}.plan"
    outcome, seconds = run(folder / "domain.pddl", folder / f"{name}.pddl",
                           ["--stats-file", str(stats), "--plan-file", str(plan),
                            "--planner", PLANNERS[domain]], timeout, 0)
    row = Row(domain, name, robots, outcome, seconds)
    if outcome == "solved":
        steps = read_timed_plan(plan)
        numbers = json.loads(stats.read_text())
        row.makespan = makespan(steps)
        row.sequential = sum(step.duration for step in steps)
        row.spacetime_share = numbers["spacetime_time"] / numbers["total_time"]
    return row


def summary(rows: list[Row], domain: str, robots: int) -> str:
    """One domain's instances with `robots` robots: solved, ratios, the target for 3."""
    ours = [r for r in rows if r.domain == domain and r.robots == robots]
    ratios = [r.ratio for r in ours if r.ratio is not None]
    tried = len(ours)
    line = f"{domain}, {robots} robot(s): {len(ratios)}/{tried} solved"
    if ratios:
        line += f", makespan / sequential total {min(ratios):.2f} .. {max(ratios):.2f}"
    if robots == 3:
        met = bool(ratios) and len(ratios) == tried and max(ratios) <= TARGET
        line += f"; target ≤ {TARGET:g} on every instance: {'met' if met else 'missed'}"
    return line


def load_average() -> str:
    return " ".join(f"{x:.2f}" for x in os.getloadavg())


def solve_domain(folder: Path, domain: str, only: str | None, timeout: float) -> list[Row]:
    """The domain's paper grid in a folder of its own (each domain has its domain.pddl),
    one instance at a time, each row printed as soon as it is known."""
    instances = generate_grid(domain, "paper", 0)
    write_grid(folder, instances)
    rows = []
    for inst, _ in instances:
        if only and inst.name not in only.split(","):
            continue
        print(f"{inst.name}: load average {load_average()} at its start", file=sys.stderr)
        rows.append(solve(folder, domain, inst.name, int(inst.params["robots"]), timeout))
        print("| " + " | ".join(rows[-1].cells()) + " |", flush=True)
    return rows


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--timeout", type=float, default=120.0)
    parser.add_argument("--domains", default=",".join(PLANNERS),
                        help="comma-separated, of " + ", ".join(PLANNERS))
    parser.add_argument("--only", help="comma-separated instance names")
    args = parser.parse_args()
    commit = subprocess.run(["git", "-C", str(ROOT), "rev-parse", "--short", "HEAD"],
                            capture_output=True, text=True).stdout.strip() or "unknown"
    load = load_average()
    print(f"commit {commit}, limit {args.timeout:g} s per run, wall clock of the whole "
          f"`tampddl solve` process, task planners {PLANNERS}, load average at the start "
          f"{load}\n")
    print("| instance | outcome | wall s | makespan s | sequential total s | ratio "
          "| space-time % of solve |")
    print("| --- | --- | ---: | ---: | ---: | ---: | ---: |")
    rows: list[Row] = []
    with tempfile.TemporaryDirectory(prefix="temporal-bench-") as scratch:
        for domain in args.domains.split(","):
            rows += solve_domain(Path(scratch) / domain, domain, args.only, args.timeout)
    print()
    for domain, robots in sorted({(r.domain, r.robots) for r in rows}):
        print(summary(rows, domain, robots))
    print(f"\nload average at the end {load_average()}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
