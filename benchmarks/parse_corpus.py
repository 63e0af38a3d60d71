"""The front end's speed on the PDDL corpus, against two baselines measured in this run.

1. parse + check + lower to UP (every pair) against UP 1.3's `PDDLReader`;
2. parse + check (`frontend.load`, no map, no lowering) against Fast Downward's translator
   parser (`pddl_parser.open`, from the up-fast-downward wheel), on the pairs FD parses
   (it rejects numeric fluents and a few other constructs);
3. the language server's re-check of each example after an edit (`tampddl.lsp.analysis`).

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

import up_fast_downward

from tampddl.frontend import load
from tampddl.lower.up import lower_to_up
from tampddl.lsp.analysis import analyse
from tampddl.syntax.lark_tree import pddl_parser

DEFAULT_CORPUS = Path(__file__).resolve().parents[1] / ".." / "shared" / "reference-data" / \
    "pddl-corpus"


def pairs(corpus: Path) -> list[tuple[str, Path, Path]]:
    rows = (corpus / "index.tsv").read_text().splitlines()[1:]
    result = []
    for row in rows:
        source, group, _original = row.split("\t")
        folder = corpus / source / group
        result.append((f"{source}/{group}", folder / "domain.pddl", folder / "problem.pddl"))
    return result


def ours(domain: Path, problem: Path) -> None:
    result = load(domain, [problem])
    if result.has_errors:
        raise RuntimeError(f"{problem}: {result.diagnostics[0]}")
    lower_to_up(result.tasks[0])


def theirs(domain: Path, problem: Path) -> None:
    PDDLReader().parse_problem(str(domain), str(problem))


def front_end(domain: Path, problem: Path) -> None:
    load(domain, [problem], bind_maps=False)


def fast_downward_parser():
    """FD's `pddl_parser.open`, from inside the up-fast-downward wheel."""
    sys.path.insert(0, str(Path(up_fast_downward.__file__).parent / "downward" / "builds" /
                           "release" / "bin"))
    from fast_downward.translate.pddl_parser import open as fd_open

    def parse(domain: Path, problem: Path) -> None:
        fd_open(str(domain), str(problem))
    return parse


def parsed_by(parse, items) -> list[tuple[str, Path, Path]]:
    """The pairs `parse` accepts (FD exits on constructs it does not support)."""
    accepted = []
    for item in items:
        try:
            parse(item[1], item[2])
        except BaseException:  # SystemExit or a parse error
            continue
        accepted.append(item)
    return accepted


EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
EDITED = [("doors", "domain.pddl"), ("doors", "doors-1.pddl"), ("doors", "doors-4.pddl"),
          ("maze", "problem.pddl"), ("maze", "maze.yaml")]


def recheck_times(rounds: int = 5) -> dict[str, float]:
    """Median seconds of the language server's check of each example file."""
    times = {}
    for folder, name in EDITED:
        path = EXAMPLES / folder / name
        buffers = {path.resolve(): path.read_text()}
        runs = []
        for _ in range(rounds):
            start = time.perf_counter()
            analyse(path, buffers)
            runs.append(time.perf_counter() - start)
        times[f"{folder}/{name}"] = statistics.median(runs)
    return times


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
    fd_parse = fast_downward_parser()
    classical = parsed_by(fd_parse, items)
    runs: dict[str, list[float]] = {"ours": [], "up": [], "front": [], "fd": []}
    for _ in range(args.repeat):
        for key, function, subset in (("ours", ours, items), ("up", theirs, items),
                                      ("front", front_end, classical),
                                      ("fd", fd_parse, classical)):
            gc.collect()
            total, per_pair = timed(function, subset)
            runs[key].append(total)
            if key == "front":
                front_pairs, front_fd = per_pair, None
            if key == "fd":
                front_fd = per_pair
    times = {key: statistics.median(values) for key, values in runs.items()}
    print(f"pairs: {len(items)} ({len(classical)} that Fast Downward's parser reads)")
    print(f"tampddl parse+check+lower:     {times['ours']:8.2f} s")
    print(f"UP 1.3 PDDLReader:             {times['up']:8.2f} s")
    print(f"ratio against UP's reader (PDDLReader / tampddl): {times['up'] / times['ours']:.2f}x")
    print(f"tampddl parse+check, {len(classical)} pairs: {times['front']:8.2f} s "
          f"(median {statistics.median(front_pairs.values()):.4f} s a pair)")
    print(f"FD pddl_parser.open, same pairs: {times['fd']:8.2f} s "
          f"(median {statistics.median(front_fd.values()):.4f} s a pair)")
    print(f"ratio against FD's parser (FD / tampddl): {times['fd'] / times['front']:.2f}x")
    slowest = sorted(front_pairs, key=front_pairs.get, reverse=True)[:5]
    print("slowest pairs for tampddl parse+check: " + ", ".join(
        f"{name} {front_pairs[name]:.2f} s (FD {front_fd[name]:.2f} s)" for name in slowest))
    print("re-check after an edit (tampddl lsp): " + ", ".join(
        f"{name} {seconds * 1000:.0f} ms" for name, seconds in recheck_times().items()))
    return 0


if __name__ == "__main__":
    sys.exit(main())
