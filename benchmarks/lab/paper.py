#!/usr/bin/env python3
"""Table 2 and Figure 3 from a Lab campaign's properties, ours beside the paper's.

    python benchmarks/lab/paper.py EVAL_DIR [EVAL_DIR ...] -o OUT_DIR [--time-limit S]

Writes OUT_DIR/table2.md and table2.csv (solved instances per domain × solver × refinement
mode) and OUT_DIR/figure3.png and figure3.svg (cactus plot: instances solved within t seconds,
one line per refinement mode, over every solver and domain). Files in OUT_DIR are replaced:
it holds only what this script writes.
"""

from __future__ import annotations

import argparse
import csv
import json
import sys
from collections import defaultdict
from pathlib import Path

# The paper's Table 2 (RRT, 1800 s): (No-Refinements, All-Refinements); None = not run.
PAPER = {
    "meta-fd": {"doors": (4, 3), "maze": (52, 67), "delivery": None, "rovers": (7, 9)},
    "meta-tamer": {"doors": (4, 7), "maze": (51, 56), "delivery": (376, 376),
                   "rovers": (12, 11)},
    "meta-enhsp": {"doors": (13, 21), "maze": (121, 154), "delivery": (287, 287),
                   "rovers": (18, 27)},
    "tampest": {"doors": (17, 24), "maze": (126, 164), "delivery": (415, 422),
                "rovers": (12, 14)},
    "pddlstream": {"doors": (1, 1), "maze": (65, 65), "delivery": None, "rovers": (1, 1)},
}
PAPER_TOTALS = {"doors": 24, "maze": 220, "delivery": 525, "rovers": 50}  # 2D and 3D together
MODES = ("none", "obstacles", "reachable", "all")


def load_runs(eval_dirs: list[Path]) -> list[dict]:
    """Every run of the campaigns' evaluation folders (several campaigns add up)."""
    runs = []
    for eval_dir in eval_dirs:
        path = eval_dir / "properties"
        if not path.is_file():
            sys.exit(f"paper.py: no {path}; run the experiment's fetch step first")
        runs += json.loads(path.read_text()).values()
    return runs


def split(algorithm: str) -> tuple[str, str]:
    """`meta-tamer-all` -> (`meta-tamer`, `all`); `-noproofs` stays with the mode."""
    for mode in MODES:
        for suffix in ("", "-noproofs"):
            if algorithm.endswith(f"-{mode}{suffix}"):
                return algorithm[: -len(f"-{mode}{suffix}")], mode + suffix
    return algorithm, "-"


def paper_domain(domain: str) -> tuple[str, str]:
    """`maze3d` -> (`maze`, `3D`): the paper counts each domain over its 2D and 3D worlds."""
    return (domain.removesuffix("3d"), "3D") if domain.endswith("3d") else (domain, "2D")


def table(runs: list[dict]) -> tuple[list[str], list[list[str]]]:
    solved: dict[tuple[str, str, str], int] = defaultdict(int)
    total: dict[tuple[str, str, str], int] = defaultdict(int)
    worlds: dict[tuple[str, str, str], set[str]] = defaultdict(set)
    for run in runs:
        solver, mode = split(run["algorithm"])
        domain, dim = paper_domain(run["domain"])
        key = (domain, solver, mode)
        total[key] += 1
        solved[key] += run.get("coverage", 0)
        worlds[key].add(dim)
    header = ["domain", "worlds", "solver", "refinements", "solved (ours)", "instances (ours)",
              "paper, 1800 s (of its total)"]
    rows = []
    for domain, solver, mode in sorted(total):
        paper = PAPER.get(solver.split("-adaptive")[0], {}).get(domain)
        column = {"none": 0, "all": 1, "-": 1}.get(mode.removesuffix("-noproofs"))
        cell = (f"{paper[column]} (of {PAPER_TOTALS[domain]})"
                if paper and column is not None else "-")
        key = (domain, solver, mode)
        rows.append([domain, "+".join(sorted(worlds[key])), solver, mode, str(solved[key]),
                     str(total[key]), cell])
    return header, rows


def write_table(out: Path, header: list[str], rows: list[list[str]], limit: float) -> None:
    with (out / "table2.csv").open("w", newline="") as handle:
        csv.writer(handle).writerows([header, *rows])
    lines = [f"Solved within {limit:g} s per run (ours); the paper's Table 2 at 1800 s (RRT) "
             "has only No-Refinements (`none`) and All-Refinements (`all`).", "",
             "| " + " | ".join(header) + " |", "|" + " --- |" * len(header)]
    lines += ["| " + " | ".join(row) + " |" for row in rows]
    (out / "table2.md").write_text("\n".join(lines) + "\n")


def cactus(out: Path, runs: list[dict], limit: float) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    times: dict[str, list[float]] = defaultdict(list)
    for run in runs:
        if run.get("coverage"):
            times[split(run["algorithm"])[1]].append(float(run.get("total_time", limit)))
    figure, axes = plt.subplots(figsize=(6, 4))
    for mode, values in sorted(times.items()):
        values.sort()
        axes.step(values, range(1, len(values) + 1), where="post", label=mode)
    axes.set_xlabel("time (s)")
    axes.set_ylabel("instances solved (all solvers, all domains)")
    axes.set_xlim(0, limit)
    axes.set_title("Figure 3: solved against time, per refinement mode")
    axes.legend(title="refinements")
    figure.tight_layout()
    for suffix in ("png", "svg"):
        figure.savefig(out / f"figure3.{suffix}", metadata={"Date": None} if suffix == "svg"
                       else None)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("eval_dirs", type=Path, nargs="+", metavar="EVAL_DIR")
    parser.add_argument("-o", "--out-dir", type=Path, required=True)
    parser.add_argument("--time-limit", type=float, default=60)
    args = parser.parse_args()
    runs = load_runs(args.eval_dirs)
    args.out_dir.mkdir(parents=True, exist_ok=True)
    header, rows = table(runs)
    write_table(args.out_dir, header, rows, args.time_limit)
    cactus(args.out_dir, runs, args.time_limit)
    print(f"wrote {args.out_dir}/table2.md, table2.csv, figure3.png, figure3.svg "
          f"({len(runs)} runs)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
