"""The motion cache of the meta-engine (the paper's Algorithms 1 and 2): a query is planned
once per run.

Keys are `MotionQuery.key()`: the movable, its start, its waypoints and the obstacles with
their poses (not the planner, its seed or options: one run uses one setting, and any valid
path answers the query).

- A path, once found, answers the query for the rest of the run, whatever the time limit.
- A failure proven without search (a disconnection proof) is final: it answers the query at
  every time limit.
- Paths are also kept per route (movable, start, waypoints), whatever the obstacles were,
  so that a path found once can be tried against other placements (`routes`).
- A sampled failure is not final: the meta-engine doubles the motion planner's time limit when the
  task planner runs out of plans, and more time may find a path. So a failure is kept with
  the time limit it had, and it answers a repeat with the same or a smaller limit (which would
  most likely fail again, and a failed search always costs its whole limit); a repeat with a
  larger limit is planned again, and its result replaces the old failure.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

from tampddl.motion.planning import DEFAULT_TIME_LIMIT, plan
from tampddl.motion.types import CollisionChecker, MotionQuery, MotionResult, Pose


def route(query: MotionQuery) -> tuple:
    """What a path answers whatever the obstacles: the movable and its body (see
    `MotionQuery.key`), its start and waypoints."""
    return (query.movable, query.geometry.footprint, query.start, query.waypoints)


@dataclass(frozen=True)
class _Failure:
    result: MotionResult
    time_limit: float


@dataclass
class MotionCache:
    """Paths found and the last failure per query, with hit and miss counters."""

    hits: int = 0
    misses: int = 0
    _paths: dict[tuple, MotionResult] = field(default_factory=dict, repr=False)
    _failures: dict[tuple, _Failure] = field(default_factory=dict, repr=False)
    _routes: dict[tuple, list[list[Pose]]] = field(default_factory=dict, repr=False)

    def lookup(self, query: MotionQuery, time_limit: float) -> MotionResult | None:
        """The known answer to `query` at `time_limit`, or None if it must be planned.
        Counts a hit or a miss."""
        key = query.key()
        found = self._paths.get(key)
        if found is None:
            failure = self._failures.get(key)
            if failure is not None and time_limit <= failure.time_limit:
                found = failure.result
        if found is None:
            self.misses += 1
        else:
            self.hits += 1
        return found

    def store(self, query: MotionQuery, result: MotionResult, time_limit: float) -> None:
        """Remember `result`, planned with `time_limit`."""
        key = query.key()
        if result.solved:
            self._paths[key] = result
            self._failures.pop(key, None)
            known = self._routes.setdefault(route(query), [])
            if result.path not in known:
                known.append(result.path)
            return
        if result.proven:
            time_limit = math.inf
        previous = self._failures.get(key)
        if key not in self._paths and (previous is None or time_limit >= previous.time_limit):
            self._failures[key] = _Failure(result, time_limit)

    def plan(
        self,
        query: MotionQuery,
        checker: CollisionChecker,
        time_limit: float = DEFAULT_TIME_LIMIT,
        **options: Any,
    ) -> MotionResult:
        """`planning.plan(query, checker, time_limit=..., **options)` unless the cache knows
        the answer already."""
        known = self.lookup(query, time_limit)
        if known is not None:
            return known
        result = plan(query, checker, time_limit=time_limit, **options)
        self.store(query, result, time_limit)
        return result

    def routes(self, query: MotionQuery) -> list[list[Pose]]:
        """Every path found for the query's movable, start and waypoints, under any
        obstacles (the oldest first)."""
        return self._routes.get(route(query), [])

    @property
    def paths(self) -> int:
        """How many queries have a path."""
        return len(self._paths)

    @property
    def failures(self) -> int:
        """How many queries have only failed so far."""
        return len(self._failures)
