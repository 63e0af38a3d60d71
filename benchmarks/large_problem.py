"""The front end on valid Blocksworld problems of given sizes: seconds and peak memory.

The problem is written here (towers of blocks, goal: the towers reversed), so nothing is
copied from elsewhere. Each size runs in fresh child processes, one per reader:
- `tampddl.frontend.load` without map (parse + check, what the editor and `lint` do first);
- Fast Downward's translator parser `pddl_parser.open` (from the up-fast-downward wheel);
- with `--lint`, the whole `python -m tampddl lint` (which also lowers the task to UP).
Peak memory is the child's maximum resident size above its size just before reading
(ru_maxrss against /proc/self/statm), also given in bytes per byte of the problem, and
whether parse + check stays under the target of 30 bytes a byte (issue 12).
Usage: python benchmarks/large_problem.py [--lint] [MEGABYTES ...] (default: 1 4 16)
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
TARGET = 30  # bytes of peak memory per byte of input that parse + check must stay under
HEAD = "(define (problem big) (:domain blocks)\n  (:objects\n"


def tower(start: int) -> tuple[str, str, str]:
    """The tower of blocks start.. as written in `:objects`, `:init` and the goal."""
    blocks = range(start, start + TOWER)
    objects = "   " + " ".join(f"b{k}" for k in blocks) + "\n"
    init = (f"   (ontable b{start}) (clear b{start + TOWER - 1})\n   "
            + " ".join(f"(on b{k + 1} b{k})" for k in blocks[:-1]) + "\n")
    goal = "   " + " ".join(f"(on b{k} b{k + 1})" for k in blocks[:-1]) + "\n"
    return objects, init, goal


def towers_for(megabytes: float) -> int:
    """How many towers make the problem `megabytes` MB (10^6 bytes), the first one
    reaching it (block names grow longer with their number: counted, not guessed)."""
    target, size, towers = megabytes * 1e6, len(HEAD) + 50, 0
    while size < target or towers == 0:
        size += sum(map(len, tower(towers * TOWER)))
        towers += 1
    return towers


def write_problem(path: Path, megabytes: float) -> int:
    """A problem of about `megabytes` MB; returns the number of blocks."""
    starts = range(0, towers_for(megabytes) * TOWER, TOWER)
    with path.open("w", encoding="ascii") as out:
        out.write(HEAD)
        out.writelines(tower(start)[0] for start in starts)
        out.write("   - block)\n  (:init (handempty)\n")
        out.writelines(tower(start)[1] for start in starts)
        out.write("  )\n  (:goal (and\n")
        out.writelines(tower(start)[2] for start in starts)
        out.write("  )))\n")
    return len(starts) * TOWER


# Run in the child: read the problem with one reader, print seconds and peak bytes.
CHILD = """
import resource, sys, time
from pathlib import Path
domain, problem, reader = Path(sys.argv[1]), Path(sys.argv[2]), sys.argv[3]
if reader == "fd":
    sys.path.insert(0, sys.argv[4])
    from parse_corpus import fast_downward_parser
    read = fast_downward_parser()
else:
    from tampddl.frontend import load
    def read(domain, problem):
        if load(domain, [problem], bind_maps=False).has_errors:
            sys.exit("unexpected findings")
with open("/proc/self/statm") as statm:
    before = int(statm.read().split()[1]) * resource.getpagesize()
started = time.perf_counter()
read(domain, problem)
seconds = time.perf_counter() - started
peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024
print(seconds, peak - before)
"""


def measure(reader: str, domain: Path, problem: Path) -> tuple[float, int]:
    """Seconds and peak bytes of one reader on the problem, in a fresh process."""
    run = subprocess.run([sys.executable, "-c", CHILD, str(domain), str(problem), reader,
                          str(Path(__file__).parent)], capture_output=True, text=True)
    if run.returncode != 0:
        raise RuntimeError(f"{reader} on {problem}: {run.stderr.strip()[-300:]}")
    seconds, peak = run.stdout.split()
    return float(seconds), int(peak)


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


def main(sizes: list[float], with_lint: bool) -> None:
    print(f"{'MB':>5} {'blocks':>7} | {'tampddl s':>9} {'peak MB':>8} {'B/byte':>6} "
          f"{'<' + str(TARGET):>4} | {'FD s':>6} {'peak MB':>8} {'B/byte':>6} | "
          f"{'FD/tampddl':>10}" + ("  | lint s, peak MB, B/byte" if with_lint else ""))
    verdicts: list[bool] = []
    with tempfile.TemporaryDirectory() as folder:
        domain = Path(folder) / "domain.pddl"
        domain.write_text(DOMAIN)
        for size in sizes:
            problem = Path(folder) / f"p{size}.pddl"
            blocks = write_problem(problem, size)
            real = problem.stat().st_size
            ours, ours_peak = measure("tampddl", domain, problem)
            fd, fd_peak = measure("fd", domain, problem)
            under = "yes" if ours_peak / real < TARGET else "NO"
            line = (f"{real / 1e6:5.1f} {blocks:7d} | {ours:9.2f} {ours_peak / 1e6:8.0f} "
                    f"{ours_peak / real:6.1f} {under:>4} | {fd:6.2f} {fd_peak / 1e6:8.0f} "
                    f"{fd_peak / real:6.1f} | {fd / ours:9.2f}x")
            if with_lint:
                status, seconds, peak, last = lint(domain, problem)
                line += (f"  | {seconds:.1f} s, {peak:.0f} MB, {peak * 1e6 / real:.0f} "
                         f"(exit {status}: {last[:40]})")
            print(line, flush=True)
            verdicts.append(under == "yes")
    print(f"parse + check under {TARGET} bytes of memory per input byte: "
          + ("at every size" if all(verdicts) else
             f"NOT at {verdicts.count(False)} of {len(verdicts)} sizes"))


if __name__ == "__main__":
    arguments = sys.argv[1:]
    main([float(a) for a in arguments if a != "--lint"] or [1, 4, 16], "--lint" in arguments)
