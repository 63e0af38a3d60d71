"""How long the language server takes to answer references and rename: each request parses
the domain, its problems and their manifests again and indexes every name
(`tampddl.lsp.occurrences.build_index`). Timed on the examples (a domain with all its
problems and manifests, as the server sees them) and on each pair of the PDDL corpus.

Usage: python benchmarks/lsp_index.py [--corpus DIR] [--repeat N]
"""

from __future__ import annotations

import argparse
import statistics
import time
from pathlib import Path

from tampddl.lsp.analysis import file_group
from tampddl.lsp.occurrences import build_index

ROOT = Path(__file__).resolve().parents[1]
DEFAULT_CORPUS = ROOT / ".." / "shared" / "reference-data" / "pddl-corpus"


def best_time(domain: Path, problems: list[Path], repeat: int) -> tuple[float, int]:
    """The fastest of `repeat` index builds, in seconds, and the number of occurrences."""
    times, size = [], 0
    for _ in range(repeat):
        start = time.perf_counter()
        size = len(build_index(domain, problems, {}).occurrences)
        times.append(time.perf_counter() - start)
    return min(times), size


def examples(repeat: int) -> None:
    for domain in sorted((ROOT / "examples").glob("*/domain.pddl")):
        group = file_group(domain, {})
        if group is None:
            continue
        seconds, size = best_time(*group, repeat)
        print(f"examples/{domain.parent.name}: domain + {len(group[1])} problems, "
              f"{size} occurrences: {seconds * 1000:.1f} ms")


def corpus(folder: Path, repeat: int) -> None:
    rows = (folder / "index.tsv").read_text().splitlines()[1:]
    timed = []
    for row in rows:
        source, group = row.split("\t")[:2]
        pair = folder / source / group
        problem = pair / "problem.pddl"
        size = (pair / "domain.pddl").stat().st_size + problem.stat().st_size
        seconds, _ = best_time((pair / "domain.pddl").resolve(), [problem], repeat)
        timed.append((seconds, size, f"{source}/{group}"))
    times = [t for t, _, _ in timed]
    slowest = max(timed)
    print(f"corpus, {len(timed)} pairs: median {statistics.median(times) * 1000:.1f} ms, "
          f"slowest {slowest[0] * 1000:.0f} ms ({slowest[2]}, {slowest[1] // 1000} kB)")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--corpus", type=Path, default=DEFAULT_CORPUS)
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    examples(args.repeat)
    if (args.corpus / "index.tsv").is_file():
        corpus(args.corpus, args.repeat)
    else:
        print(f"no corpus at {args.corpus}: skipped")


if __name__ == "__main__":
    main()
