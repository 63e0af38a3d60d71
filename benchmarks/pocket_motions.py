"""Delivery's pocket motions with the routes' turns on the spot on and off, in one run.

The motions below are every distinct motion query that failed as a 1 s search in TAMPEST's
60 s runs of delivery-6-0402-2, delivery-10-1100-2 and delivery-8-3010-3 before the turns
(`MotionAnswerer(pivots=...)`, docs/motion.md): a 10 m square Reeds-Shepp robot going to or
from c8 (in the pocket behind door d8, whose open pose stands 0.5 m beside it) or c5 (in the
pocket past door d4's open pose), with the instance's doors where the run had them. Each
query is answered by a fresh answerer on the drawn Delivery map, as a solve's first query
of that motion would be, with the motion limit and seed given; the map's tables are built
once before any is timed.

Prints one line per query (answer and seconds, off and on), then the solved counts, the
total and median seconds of both, and the ratio of the totals.

Usage: python benchmarks/pocket_motions.py [--limit 1] [--seed 0] [--only 6-0402-2]
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from tampddl.bench import delivery  # noqa: E402
from tampddl.manifest import Geometry, MapWorkspace, OccupancyGrid  # noqa: E402
from tampddl.manifest.model import MotionSpec  # noqa: E402
from tampddl.motion.answer import MotionAnswerer  # noqa: E402
from tampddl.motion.types import MotionQuery, Obstacle  # noqa: E402

ROBOT = Geometry(footprint=((-5.0, -5.0), (5.0, -5.0), (5.0, 5.0), (-5.0, 5.0)),
                 motion=MotionSpec("reeds-shepp", 2.0))
DOOR = Geometry(footprint=((-7.5, -1.0), (7.5, -1.0), (7.5, 1.0), (-7.5, 1.0)),
                motion=MotionSpec("se2"))
PLACES = {"c0": delivery.START} | delivery.PICKUPS | delivery.UNLOADS
DOORS_6 = "d0 d1 d4 d5 d8 d9"
DOORS_10 = "d0 d1 d2 d3 d4 d5 d6 d7 d8 d9"
DOORS_8 = "d0 d1 d2 d4 d5 d6 d7 d9"
# (instance, start, target, the instance's doors, those open), in the runs' order
QUERIES = [
    ("6-0402-2", "c8", "u6", DOORS_6, "d0 d5 d8 d9"), ("6-0402-2", "c0", "c8", DOORS_6, "d5 d8"),
    ("6-0402-2", "c8", "c1", DOORS_6, "d0 d5 d8"), ("6-0402-2", "c1", "c8", DOORS_6, "d0 d5 d8"),
    ("6-0402-2", "c8", "u5", DOORS_6, "d0 d5 d8 d9"),
    ("6-0402-2", "u6", "c8", DOORS_6, "d0 d5 d8 d9"),
    ("6-0402-2", "u5", "c8", DOORS_6, "d0 d5 d8 d9"),
    ("6-0402-2", "c8", "u2", DOORS_6, "d0 d5 d8 d9"), ("6-0402-2", "c4", "c8", DOORS_6, "d0 d5 d8"),
    ("6-0402-2", "c8", "c6", DOORS_6, "d0 d5 d8 d9"), ("6-0402-2", "c3", "c8", DOORS_6, "d5 d8"),
    ("6-0402-2", "c8", "c3", DOORS_6, "d0 d5 d8"), ("6-0402-2", "c8", "c7", DOORS_6, "d0 d5 d8"),
    ("6-0402-2", "c6", "c8", DOORS_6, "d5 d8"), ("6-0402-2", "c8", "u8", DOORS_6, "d5 d8 d9"),
    ("6-0402-2", "c7", "c8", DOORS_6, "d5 d8"), ("6-0402-2", "c8", "u4", DOORS_6, "d5 d8 d9"),
    ("6-0402-2", "u3", "c8", DOORS_6, "d0 d5 d8 d9"),
    ("6-0402-2", "c8", "c4", DOORS_6, "d0 d5 d8 d9"),
    ("6-0402-2", "c4", "u5", DOORS_6, "d0 d5 d8 d9"),
    ("6-0402-2", "u7", "c8", DOORS_6, "d0 d5 d8 d9"),
    ("6-0402-2", "c8", "c0", DOORS_6, "d0 d5 d8 d9"),
    ("6-0402-2", "u2", "c8", DOORS_6, "d0 d5 d8 d9"),
    ("6-0402-2", "c8", "c2", DOORS_6, "d0 d1 d5 d8 d9"),
    ("6-0402-2", "u8", "c8", DOORS_6, "d0 d5 d8 d9"),
    ("6-0402-2", "c8", "u3", DOORS_6, "d0 d1 d5 d8 d9"),
    ("6-0402-2", "u4", "c8", DOORS_6, "d0 d5 d8 d9"),
    ("6-0402-2", "c8", "u7", DOORS_6, "d0 d1 d5 d8 d9"),
    ("6-0402-2", "u1", "c8", DOORS_6, "d0 d5 d8 d9"),
    ("6-0402-2", "c8", "u1", DOORS_6, "d0 d1 d5 d8 d9"),
    ("6-0402-2", "c8", "c5", DOORS_6, "d0 d1 d4 d5 d8 d9"),
    ("6-0402-2", "c5", "u6", DOORS_6, "d0 d1 d4 d5 d8 d9"),
    ("6-0402-2", "c8", "u5", DOORS_6, "d5 d8 d9"),
    ("6-0402-2", "c8", "u6", DOORS_6, "d0 d4 d5 d8 d9"),
    ("10-1100-2", "c0", "c5", DOORS_10, "d2 d3 d4"),
    ("10-1100-2", "c5", "u4", DOORS_10, "d2 d3 d4 d5 d6 d9"),
    ("10-1100-2", "u3", "c5", DOORS_10, "d2 d3 d4 d5 d6 d9"),
    ("10-1100-2", "c5", "u6", DOORS_10, "d1 d2 d3 d4 d5 d6 d9"),
    ("8-3010-3", "c5", "u4", DOORS_8, "d2 d4 d5 d6 d9"),
    ("8-3010-3", "u1", "c5", DOORS_8, "d2 d4 d5 d6 d9"),
    ("8-3010-3", "c5", "u4", DOORS_8, "d1 d2 d4 d5 d6 d9"),
    ("8-3010-3", "u4", "c5", DOORS_8, "d2 d4 d5 d6 d9"),
    ("8-3010-3", "c5", "u2", DOORS_8, "d2 d4 d5 d6 d7 d9"),
    ("8-3010-3", "c5", "c8", DOORS_8, "d2 d4 d5 d6"),
    ("8-3010-3", "c5", "c8", DOORS_8, "d2 d4 d5 d6 d7"),
    ("8-3010-3", "c5", "c8", DOORS_8, "d1 d2 d4 d5 d6"),
]


def workspace() -> MapWorkspace:
    """The Delivery map as `tampddl bench generate delivery` draws it (0.1 m cells)."""
    cells = np.flipud(np.where(delivery.walls(), 100, 0)).astype(np.int8).copy()
    return MapWorkspace(None, None, OccupancyGrid(0.1, (0.0, 0.0, 0.0), cells))


def query(start: str, target: str, doors: str, opened: str) -> MotionQuery:
    obstacles = tuple(Obstacle(d, DOOR, delivery.DOORS[d][d in opened.split()])
                      for d in doors.split())
    return MotionQuery("r1", ROBOT, PLACES[start], (PLACES[target],), obstacles)


def answer(space: MapWorkspace, q: MotionQuery, pivots: bool, limit: float,
           seed: int) -> tuple[str, float]:
    answerer = MotionAnswerer(space, seed=seed, pivots=pivots)
    began = time.perf_counter()
    found = answerer.answer(q, limit)
    return found.how, time.perf_counter() - began


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--limit", type=float, default=1.0, help="motion limit (s)")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--only", help="one instance's queries, e.g. 6-0402-2")
    args = parser.parse_args()
    space = workspace()
    answer(space, query("c0", "c1", "", ""), True, args.limit, args.seed)  # the tables
    rows = [r for r in QUERIES if args.only in (None, r[0])]
    print(f"| instance | motion | off | on |\n| --- | --- | --- | --- |")
    seconds: dict[bool, list[float]] = {False: [], True: []}
    solved = {False: 0, True: 0}
    for name, start, target, doors, opened in rows:
        cells = []
        for pivots in (False, True):
            how, took = answer(space, query(start, target, doors, opened), pivots,
                               args.limit, args.seed)
            seconds[pivots].append(took)
            solved[pivots] += how != "failed"
            cells.append(f"{how} {took:.2f} s")
        print(f"| {name} | {start} → {target} | {cells[0]} | {cells[1]} |", flush=True)
    for pivots in (False, True):
        print(f"turns on the spot {'on' if pivots else 'off'}: {solved[pivots]}/{len(rows)} "
              f"solved, {sum(seconds[pivots]):.1f} s in all, median "
              f"{statistics.median(seconds[pivots]):.2f} s")
    print(f"ratio of the totals (off / on): {sum(seconds[False]) / sum(seconds[True]):.1f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
