"""Solve times of the smallest 3D benchmark instances, before and after the projection:
`tampddl bench generate DOMAIN --dim 3d --grid small`, then `tampddl solve` (meta-engine over
Tamer, and TAMPEST) with `--motion-projection off` (SE(3) search only, as before) and `on`
(proofs and routes on the 2D projection, docs/motion.md), one process each, and `tampddl
validate` on each plan. Prints a Markdown table: per setting the outcome, total time and
where it went (motion planning, failed SE(3) searches, proofs), and the ratio off / on.

Usage: python benchmarks/solve_3d.py [--timeout 600] [--seed 0] [--planners tamer,tampest]
                                    [--domains maze,delivery,rovers] [--settings off,on]
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

INSTANCES = (("maze", "maze3d-1-0"), ("delivery", "delivery3d-1-1000-1"),
             ("rovers", "rovers3d-2-1"))  # rovers-2-0 (no objective): Tamer fails, in 2D too


def tampddl(*args: str, timeout: float) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "tampddl", *args], capture_output=True,
                          text=True, timeout=timeout)


def solve(folder: Path, name: str, planner: str, setting: str, timeout: float,
          seed: int) -> tuple[str, float | None]:
    """One solve and its validation: a table cell and the total time when solved."""
    files = [str(folder / "domain.pddl"), str(folder / f"{name}.pddl")]
    out = folder / f"{name}-{planner}-{setting}"
    stats = out.with_suffix(".stats.json")
    done = tampddl("solve", *files, "--planner", planner, "--timeout", str(timeout),
                   "--seed", str(seed), "--motion-projection", setting,
                   "--plan-file", str(out.with_suffix(".plan")),
                   "--paths-file", str(out.with_suffix(".paths.json")),
                   "--stats-file", str(stats), timeout=timeout + 60)
    if not stats.is_file():
        return f"exit {done.returncode} | | | | |", None
    s = json.loads(stats.read_text())
    valid = "-"
    if done.returncode == 0:
        checked = tampddl("validate", *files, str(out.with_suffix(".plan")),
                          str(out.with_suffix(".paths.json")), timeout=600)
        valid = "yes" if checked.returncode == 0 else "NO"
    solved = s["outcome"] == "solved" and valid == "yes"
    return (f"{s['outcome']} | {valid} | {s['total_time']:.1f} | "
            f"{s['motion_planning_time']:.1f} | {s['motion_failed_searches']} "
            f"({s['motion_failed_search_time']:.1f} s) | {s['motion_proofs']}",
            s["total_time"] if solved else None)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--timeout", type=float, default=600)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--planners", default="tamer,tampest")
    parser.add_argument("--domains", default="maze,delivery,rovers")
    parser.add_argument("--settings", default="off,on",
                        help="--motion-projection settings to run, in this order")
    args = parser.parse_args()
    settings = args.settings.split(",")
    head = " | ".join(f"{s}: outcome | valid | total s | motion s | failed searches | proofs"
                      for s in settings)
    print(f"load average at start: {os.getloadavg()[0]:.1f}")
    print(f"| instance | planner | {head} |" + (" off / on |" if len(settings) == 2 else ""))
    print("| --- " * (2 + 6 * len(settings) + (len(settings) == 2)) + "|")
    with tempfile.TemporaryDirectory() as tmp:
        for domain, name in INSTANCES:
            if domain not in args.domains.split(","):
                continue
            folder = Path(tmp) / domain
            tampddl("bench", "generate", domain, "--dim", "3d", "--grid", "small",
                    "--seed", str(args.seed), "-o", str(folder), timeout=300).check_returncode()
            for planner in args.planners.split(","):
                cells = [solve(folder, name, planner, s, args.timeout, args.seed)
                         for s in settings]
                row = f"| {name} | {planner} | " + " | ".join(c for c, _ in cells) + " |"
                if len(settings) == 2:
                    (_, a), (_, b) = cells
                    row += f" {a / b:.0f}x |" if a and b else " - |"
                print(row, flush=True)
    print(f"load average at end: {os.getloadavg()[0]:.1f}")


if __name__ == "__main__":
    main()
