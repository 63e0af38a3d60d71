"""`tampddl lint` on a valid Blocksworld problem of a given size: seconds and peak memory.

The problem is written here (towers of blocks, goal: the towers reversed), so nothing is
copied from elsewhere. Each size runs `python -m tampddl lint` as a child process and reads
its peak resident memory from the kernel (getrusage of children).
Usage: python benchmarks/large_problem.py [MEGABYTES ...] (default: 1 5 10)
"""

from __future__ import annotations

import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

DOMAIN = """(define (domain blocks)
  (:requirements :strips :typing)
  (:types block)
  (:predicates (on ?x ?y - block) (ontable ?x - block) (clear ?x - block)
               (handempty) (holding ?x - block))
  (:action pick-up :parameters (?x - block)
    :precondition (and (clear ?x) (ontable ?x) (handempty))
    :effect (and (not (ontable ?x)) (not (clear ?x)) (not (handempty)) (holding ?x)))
  (:action put-down :parameters (?x - block)
    :precondition (holding ?x)
    :effect (and (not (holding ?x)) (clear ?x) (handempty) (ontable ?x)))
  (:action stack :parameters (?x ?y - block)
    :precondition (and (holding ?x) (clear ?y))
    :effect (and (not (holding ?x)) (not (clear ?y)) (clear ?x) (handempty) (on ?x ?y)))
  (:action unstack :parameters (?x ?y - block)
    :precondition (and (on ?x ?y) (clear ?x) (handempty))
    :effect (and (holding ?x) (clear ?y) (not (clear ?x)) (not (handempty))
                 (not (on ?x ?y)))))
"""
TOWER = 10  # blocks per tower


def write_problem(path: Path, megabytes: float) -> int:
    """A problem of about `megabytes` MB; returns the number of blocks."""
    per_block = 60  # bytes of objects, init and goal per block, about
    blocks = max(TOWER, int(megabytes * 1e6 / per_block) // TOWER * TOWER)
    with path.open("w", encoding="ascii") as out:
        out.write("(define (problem big) (:domain blocks)\n  (:objects\n")
        for start in range(0, blocks, TOWER):
            out.write("   " + " ".join(f"b{k}" for k in range(start, start + TOWER)) + "\n")
        out.write("   - block)\n  (:init (handempty)\n")
        for start in range(0, blocks, TOWER):
            out.write(f"   (ontable b{start}) (clear b{start + TOWER - 1})\n")
            out.write("   " + " ".join(f"(on b{k + 1} b{k})"
                                       for k in range(start, start + TOWER - 1)) + "\n")
        out.write("  )\n  (:goal (and\n")
        for start in range(0, blocks, TOWER):
            out.write("   " + " ".join(f"(on b{k} b{k + 1})"
                                       for k in range(start, start + TOWER - 1)) + "\n")
        out.write("  )))\n")
    return blocks


def lint(domain: Path, problem: Path) -> tuple[int, float, float, str]:
    """Exit status, seconds, peak memory of the child in MB, and the last line it printed."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
    started = time.monotonic()
    run = subprocess.run([sys.executable, "-m", "tampddl", "lint", str(domain), str(problem)],
                         capture_output=True, text=True)
    seconds = time.monotonic() - started
    peak = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
    lines = (run.stdout + run.stderr).strip().splitlines() or [""]
    return run.returncode, seconds, max(peak, before) / 1024, lines[-1][:100]


def main(sizes: list[float]) -> None:
    print(f"{'MB':>6} {'blocks':>8} {'exit':>4} {'seconds':>8} {'peak MB':>8}  last line")
    with tempfile.TemporaryDirectory() as folder:
        domain = Path(folder) / "domain.pddl"
        domain.write_text(DOMAIN)
        for size in sizes:
            problem = Path(folder) / f"p{size}.pddl"
            blocks = write_problem(problem, size)
            status, seconds, peak, last = lint(domain, problem)
            real = problem.stat().st_size / 1e6
            print(f"{real:6.1f} {blocks:8d} {status:4d} {seconds:8.1f} {peak:8.0f}  {last}")


if __name__ == "__main__":
    main([float(a) for a in sys.argv[1:]] or [1, 5, 10])
