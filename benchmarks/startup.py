"""How long a command takes as a whole process, start-up included: each command run N times,
min/median/max wall time, median CPU time (user + system, the process and
its children: it moves less with the machine's load than the wall time) and peak memory against
its target, and the ratio to two baselines
measured in the same run (`python -c pass`, `python -c "import unified_planning"`).
Prints a Markdown table and the load average (the machine is shared: read the times with it).
Commands run as an installed package does: with Python's bytecode cache (a
PYTHONDONTWRITEBYTECODE in the environment is dropped for them, else every run would compile
tampddl's own modules again, about 0.1-0.2 s), after one warm-up run each that is not counted.

Usage: python benchmarks/startup.py [--runs 5]
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
DOORS = ROOT / "examples" / "doors"
TAMPDDL = [sys.executable, "-m", "tampddl"]
BASELINES = [("python -c pass", [sys.executable, "-c", "pass"]),
             ("python -c 'import unified_planning'",
              [sys.executable, "-c", "import unified_planning"])]
COMMANDS = [  # (what, argv, target in seconds)
    ("tampddl --help", [*TAMPDDL, "--help"], 0.3),
    ("tampddl lint --help", [*TAMPDDL, "lint", "--help"], 0.3),
    ("tampddl lint doors-2", [*TAMPDDL, "lint", str(DOORS / "domain.pddl"),
                              str(DOORS / "doors-2.pddl")], 0.6),
    ("tampddl lint doors-2 --no-proofs", [*TAMPDDL, "lint", str(DOORS / "domain.pddl"),
                                          str(DOORS / "doors-2.pddl"), "--no-proofs"], 0.6),
    ("tampddl solve doors-1", [*TAMPDDL, "solve", str(DOORS / "domain.pddl"),
                               str(DOORS / "doors-1.pddl")], 1.5),
]


ENVIRONMENT = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}


def run_once(argv: list[str]) -> tuple[float, float, int]:
    """Wall seconds, CPU seconds and peak resident memory (KB) of one run of `argv` and its
    children."""
    started = time.monotonic()
    pid = subprocess.Popen(argv, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                           cwd=ROOT, env=ENVIRONMENT).pid
    _, status, usage = os.wait4(pid, 0)
    wall = time.monotonic() - started
    if os.waitstatus_to_exitcode(status) != 0:
        sys.exit(f"{' '.join(argv)} failed (exit status {os.waitstatus_to_exitcode(status)})")
    # wait4's usage counts the process and the children it waited for (solve's child)
    return wall, usage.ru_utime + usage.ru_stime, usage.ru_maxrss


def measure(argv: list[str], runs: int) -> tuple[list[float], list[float], int]:
    walls, cpus, peak = [], [], 0
    run_once(argv)  # warm-up: writes the bytecode cache, fills the page cache
    for _ in range(runs):
        wall, cpu, memory = run_once(argv)
        walls.append(wall)
        cpus.append(cpu)
        peak = max(peak, memory)
    return walls, cpus, peak


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=5, help="runs of each command (default: 5)")
    runs = parser.parse_args().runs
    print(f"load average before: {' '.join(f'{x:.2f}' for x in os.getloadavg())}; "
          f"{runs} runs each\n")
    baselines = {name: statistics.median(measure(argv, runs)[0]) for name, argv in BASELINES}
    names = list(baselines)
    print("| command | min s | median s | max s | CPU s | peak MB | target s | within | "
          + " | ".join(f"x {name}" for name in names) + " |")
    print("| --- " * (8 + len(names)) + "|")
    for name, argv in BASELINES:
        print_row(name, *measure(argv, runs), None, baselines)
    for name, argv, target in COMMANDS:
        print_row(name, *measure(argv, runs), target, baselines)
    print(f"\nload average after: {' '.join(f'{x:.2f}' for x in os.getloadavg())}")


def print_row(name: str, walls: list[float], cpus: list[float], peak_kb: int,
              target: float | None, baselines: dict[str, float]) -> None:
    median = statistics.median(walls)
    within = "" if target is None else ("yes" if median <= target else "no")
    ratios = " | ".join(f"{median / base:.1f}" for base in baselines.values())
    print(f"| {name} | {min(walls):.2f} | {median:.2f} | {max(walls):.2f} | "
          f"{statistics.median(cpus):.2f} | "
          f"{peak_kb / 1024:.0f} | {'' if target is None else f'{target:g}'} | {within} | "
          f"{ratios} |")


if __name__ == "__main__":
    main()
