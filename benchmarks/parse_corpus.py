"""Parse, check and lower the whole PDDL corpus; compare with UP 1.3's PDDLReader.

Prints the time of each side over the same pairs, measured in this run, and the ratio.
Usage: python benchmarks/parse_corpus.py [--corpus DIR] [--repeat N]
"""

from __future__ import annotations

import argparse
import gc
import statistics
import sys
import time
from pathlib import Path

from unified_planning.environment import get_environment
from unified_planning.io import PDDLReader

from tampddl.frontend import load
from tampddl.lower.up import lower_to_up
from tampddl.syntax.parser import pddl_parser

DEFAULT_CORPUS = Path(__file__).resolve().parents[1] / ".." / "shared" / "reference-data" / \
    "pddl-corpus"


def pairs(corpus: Path) -> list[tuple[str, Path, Path]]:
    rows = (corpus / "index.tsv").read_text().splitlines()[1:]
    result = []
    for row in rows:
        source, group, _original = row.split("\t")
        folder = corpus / source / group
        result.append((group, folder / "domain.pddl", folder / "problem.pddl"))
    return result


def ours(domain: Path, problem: Path) -> None:
    result = load(domain, [problem])
    if result.has_errors:
        raise RuntimeError(f"{problem}: {result.diagnostics[0]}")
    lower_to_up(result.tasks[0])


def theirs(domain: Path, problem: Path) -> None:
    PDDLReader().parse_problem(str(domain), str(problem))


def timed(function, items) -> tuple[float, dict[str, float]]:
    """Total wall time and per-pair times; garbage collection is left on, as users run."""
    per_pair: dict[str, float] = {}
    for name, domain, problem in items:
        start = time.perf_counter()
        function(domain, problem)
        per_pair[name] = time.perf_counter() - start
    return sum(per_pair.values()), per_pair


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--corpus", type=Path, default=DEFAULT_CORPUS)
    parser.add_argument("--repeat", type=int, default=1, help="runs of each side (median)")
    args = parser.parse_args()
    if not (args.corpus / "index.tsv").exists():
        print(f"corpus not found at {args.corpus}", file=sys.stderr)
        return 2
    items = pairs(args.corpus)
    # one-time costs that a long-running process pays once: not part of a file's time
    pddl_parser()
    get_environment()
    our_runs, their_runs = [], []
    for _ in range(args.repeat):
        gc.collect()
        our_total, our_pairs = timed(ours, items)
        gc.collect()
        their_total, their_pairs = timed(theirs, items)
        our_runs.append(our_total)
        their_runs.append(their_total)
    our_time, their_time = statistics.median(our_runs), statistics.median(their_runs)
    print(f"pairs: {len(items)}")
    print(f"tampddl parse+check+lower: {our_time:8.2f} s")
    print(f"UP 1.3 PDDLReader:         {their_time:8.2f} s")
    print(f"ratio (PDDLReader / tampddl): {their_time / our_time:.1f}x")
    slowest = sorted(our_pairs, key=our_pairs.get, reverse=True)[:5]
    print("slowest pairs for tampddl: " + ", ".join(
        f"{name} {our_pairs[name]:.2f} s (UP {their_pairs[name]:.2f} s)" for name in slowest))
    return 0


if __name__ == "__main__":
    sys.exit(main())
