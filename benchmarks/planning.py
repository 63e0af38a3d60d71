"""Median motion-planning time of fixed Doors and Maze queries, on the project's own example
maps (`examples/doors`, `examples/maze`).

The queries are the motions of each example's intended plan: the robot to the first button
with every door closed, on to the next button once a door is open, and so on to the goal; in
the Maze also the doors' own slides into their pockets (an se2 motion avoiding the robot).
Every query runs with several seeds, each from scratch (no cache). Many motions of a plan
are one free Reeds-Shepp curve, which `plan` tries before searching, so the median of the
queries that needed a search is printed too; a failed query costs its whole time limit, so
failures are reported apart.

`median_planning_times()` prints one line per domain and returns the medians;
`benchmarks/collision.py` calls it too. Usage: python benchmarks/planning.py [--seeds N]
[--time-limit S] [--planner NAME]
"""

from __future__ import annotations

import argparse
import statistics
import sys
from dataclasses import dataclass, field
from pathlib import Path
from typing import Iterable, TextIO

from tampddl.diagnostics import DiagnosticSink
from tampddl.manifest import Manifest, load_manifest
from tampddl.motion.checkers import make_checker
from tampddl.motion.planning import DEFAULT_PLANNER, DEFAULT_TIME_LIMIT, DIRECT, plan
from tampddl.motion.types import MotionQuery, Obstacle

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


@dataclass(frozen=True)
class Motion:
    """One motion of a plan: `movable` from `start` to `goal` while the other movables stand
    at the given configurations."""

    movable: str
    start: str
    goal: str
    others: dict[str, str]


def doors_motions(doors: int) -> list[Motion]:
    """The shortest Doors plan (to b0, open d0, to b1, ..., to g), then the whole way from s
    to g and back with every door open."""
    motions, stops = [], ["s"] + [f"b{i}" for i in range(doors)] + ["g"]
    for i, (start, goal) in enumerate(zip(stops, stops[1:])):
        poses = {f"d{j}": (f"o{j}" if j < i else f"c{j}") for j in range(doors)}
        motions.append(Motion("r1", start, goal, poses))
    opened = {f"d{j}": f"o{j}" for j in range(doors)}
    return motions + [Motion("r1", "s", "g", opened), Motion("r1", "g", "s", opened)]


def maze_motions() -> list[Motion]:
    """The Maze example's plan (c0, open d1: the door slides, round to c1, open d2, to c3),
    then from s to c3 and from c3 to c2 with every door open."""
    closed = {"d0": "d0-closed", "d1": "d1-closed", "d2": "d2-closed"}
    d1_open = {**closed, "d1": "d1-open"}
    both_open = {**d1_open, "d2": "d2-open"}
    every_open = {**both_open, "d0": "d0-open"}
    return [
        Motion("r1", "s", "c0", closed),
        Motion("d1", "d1-closed", "d1-open", {"r1": "c0", "d0": "d0-closed", "d2": "d2-closed"}),
        Motion("r1", "c0", "c1", d1_open),
        Motion("d2", "d2-closed", "d2-open", {"r1": "c1", "d0": "d0-closed", "d1": "d1-open"}),
        Motion("r1", "c1", "c3", both_open),
        Motion("r1", "s", "c3", every_open),
        Motion("r1", "c3", "c2", every_open),
    ]


def query_of(manifest: Manifest, motion: Motion) -> MotionQuery:
    def geometry(name: str):
        return manifest.geometry_for(name, ["door"] if name.startswith("d") else ["robot"])

    obstacles = tuple(Obstacle(name, geometry(name), manifest.configurations[conf])
                      for name, conf in motion.others.items())
    return MotionQuery(motion.movable, geometry(motion.movable),
                       manifest.configurations[motion.start],
                       (manifest.configurations[motion.goal],), obstacles)


def checker_for(manifest: Manifest, query: MotionQuery):
    """The project's checker for the query's movable and obstacles."""
    return make_checker(manifest.workspace, query.geometry, query.obstacles)


def load(path: Path) -> Manifest:
    sink = DiagnosticSink()
    manifest = load_manifest(path, sink)
    if manifest is None or not manifest.ok:
        raise SystemExit(f"{path}: {[d.message for d in sink.items]}")
    return manifest


@dataclass
class Times:
    solved: list[float] = field(default_factory=list)
    searched: list[float] = field(default_factory=list)  # the solved ones that needed a search
    failed: list[float] = field(default_factory=list)

    def add(self, other: "Times") -> None:
        self.solved += other.solved
        self.searched += other.searched
        self.failed += other.failed

    def line(self, name: str) -> str:
        total = len(self.solved) + len(self.failed)
        text = (f"{name}: median {_median(self.solved)} over {len(self.solved)}/{total} solved"
                f" queries; {len(self.searched)} needed a search, median {_median(self.searched)}")
        if self.failed:
            text += f"; {len(self.failed)} failed, median {_median(self.failed)}"
        return text


def _median(values: list[float]) -> str:
    return f"{statistics.median(values):.3f} s" if values else "n/a"


def time_queries(manifest: Manifest, motions: Iterable[Motion], seeds: int, time_limit: float,
                 planner: str) -> Times:
    times = Times()
    for motion in motions:
        query = query_of(manifest, motion)
        checker = checker_for(manifest, query)
        for seed in range(seeds):
            result = plan(query, checker, planner=planner, time_limit=time_limit, seed=seed)
            if not result.solved:
                times.failed.append(result.planning_time)
                continue
            times.solved.append(result.planning_time)
            if result.status != DIRECT:
                times.searched.append(result.planning_time)
    return times


def median_planning_times(
    seeds: int = 5,
    time_limit: float = DEFAULT_TIME_LIMIT,
    planner: str = DEFAULT_PLANNER,
    out: TextIO = sys.stdout,
) -> dict[str, float | None]:
    """Print and return the median planning time (seconds) of the solved Doors and Maze
    queries; None for a domain where none was solved."""
    domains = {
        "doors": [(load(EXAMPLES / "doors" / f"doors-{n}.yaml"), doors_motions(n)) for n in (1, 2, 4)],
        "maze": [(load(EXAMPLES / "maze" / "maze.yaml"), maze_motions())],
    }
    print(f"motion planning ({planner}, {time_limit:g} s limit, {seeds} seeds per query)", file=out)
    medians: dict[str, float | None] = {}
    for name, cases in domains.items():
        times = Times()
        for manifest, motions in cases:
            times.add(time_queries(manifest, motions, seeds, time_limit, planner))
        print("  " + times.line(name), file=out)
        medians[name] = statistics.median(times.solved) if times.solved else None
    return medians


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=5)
    parser.add_argument("--time-limit", type=float, default=DEFAULT_TIME_LIMIT)
    parser.add_argument("--planner", default=DEFAULT_PLANNER)
    args = parser.parse_args(argv)
    median_planning_times(args.seeds, args.time_limit, args.planner)


if __name__ == "__main__":
    main()
