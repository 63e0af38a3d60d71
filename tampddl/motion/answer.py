"""Answering motion queries, cheapest means first:

1. the motion cache (the same query asked before);
2. a disconnection proof (`proofs.py`; on 2D maps, and on a 3D world's projection where
   that is sound, `projection.py`): an impossible motion is answered in milliseconds,
   without a search that could only run out of time;
3. the paths found before for the same movable, start and waypoints under other obstacle
   placements, checked against the obstacles where they now stand (one batch check);
4. a path planned against the fixed map alone (once per route, then reused), checked
   against the obstacles;
5. only then a search with the obstacles.

On 2D maps (and 3D projections) the searches of 4 and 5 first follow a route (`routes.py`):
the motion is cut at the corners of the shortest chain of coarse cells where the body fits,
and the planner plans the short legs in turn (most are direct motions). Where a leg is not
direct on a 2D map, legs that are straight lines turning on the spot are tried (the body
cannot swing round in a pocket), then a search on the legs; only when that fails does the
ordinary search run, with the time left.

With `proofs=False` only 1 and 5 run, without routes: the paper's exact behaviour, for
comparison.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field, replace
from typing import Any

from tampddl.manifest.model import Geometry, MapWorkspace, MeshWorkspace
from tampddl.motion.cache import MotionCache
from tampddl.motion.checkers import make_checker
from tampddl.motion.collision2d import footprint_of
from tampddl.motion.planning import plan
from tampddl.motion.parts import FixedMapParts
from tampddl.motion.projection import Projection
from tampddl.motion.proofs import DiscProver
from tampddl.motion.routes import (TURN_REACH, RouteFinder, Turning, pivoted_waypoints,
                                   routed_waypoints, turn_step)
from tampddl.motion.types import CollisionChecker, MotionQuery, MotionResult, Obstacle, Pose

PROVEN = "Impossible (proven: disconnected)"
REUSED = "Exact solution (reused)"
FIXED_MAP = "Exact solution (fixed map)"
ROUTED = "Exact solution (routed)"
UNCHARGED = 3600.0  # seconds: the limit of planning direct motions only (no search)

# How a query was answered, as counted in MotionStatistics.
CACHE, PROOF, REUSE, FIXED, SEARCH, FAILED = (
    "cache", "proof", "reuse", "fixed-map", "search", "failed")


@dataclass
class MotionStatistics:
    """Queries by how they were answered, and the time each kind took (seconds)."""

    counts: dict[str, int] = field(default_factory=dict)
    times: dict[str, float] = field(default_factory=dict)
    proof_attempts: int = 0  # proofs tried (answered or "don't know")
    proof_attempt_time: float = 0.0
    routed: int = 0  # searches answered by following a route (routes.py)
    pivoted: int = 0  # of them, along legs turning on the spot (routes.py)
    route_attempts: int = 0

    def add(self, how: str, seconds: float) -> None:
        self.counts[how] = self.counts.get(how, 0) + 1
        self.times[how] = self.times.get(how, 0.0) + seconds


@dataclass
class Answer:
    result: MotionResult
    how: str  # one of CACHE, PROOF, REUSE, FIXED, SEARCH, FAILED
    seconds: float  # spent on this call (0 for a cache hit)


@dataclass
class MotionAnswerer:
    """Answers the motion queries of one run on one workspace."""

    workspace: MapWorkspace | MeshWorkspace
    planner: str | None = None
    seed: int = 0
    proofs: bool = True
    cache: MotionCache = field(default_factory=MotionCache)
    stats: MotionStatistics = field(default_factory=MotionStatistics)
    _routes: dict[Any, RouteFinder | None] = field(default_factory=dict, repr=False)
    projection: bool = True  # 3D: proofs and routes on the 2D projection (projection.py)
    pivots: bool = True  # 2D: routes that turn on the spot where a leg is not direct
    parts: FixedMapParts = field(init=False, repr=False)  # the provers, per body

    def __post_init__(self) -> None:
        self.parts = FixedMapParts(self.workspace, self.projection)

    def answer(self, query: MotionQuery, time_limit: float) -> Answer:
        known = self.cache.lookup(query, time_limit)
        if known is not None:
            return self._counted(Answer(known, CACHE, 0.0))
        began = time.perf_counter()
        result, how = self._answer(query, time_limit)
        result.planning_time = time.perf_counter() - began
        self.cache.store(query, result, time_limit)
        return self._counted(Answer(result, how, result.planning_time))

    def _answer(self, query: MotionQuery, time_limit: float) -> tuple[MotionResult, str]:
        if self.proofs:
            proven = self.prove(query)
            if proven is not None:
                return proven, PROOF
        checker = make_checker(self.workspace, query.geometry, query.obstacles)
        if self.proofs:
            for path in self.cache.routes(query):
                if is_clear(checker, path):
                    return MotionResult(path, 0.0, status=REUSED), REUSE
            if query.obstacles:
                fixed = self._fixed_map_path(query, time_limit)
                if not fixed.solved:
                    return fixed, FAILED  # obstacles can only make it harder
                if is_clear(checker, fixed.path):
                    return MotionResult(fixed.path, 0.0, status=FIXED_MAP), FIXED
        result = self._search(query, checker, time_limit)
        return result, SEARCH if result.solved else FAILED

    def prove(self, query: MotionQuery) -> MotionResult | None:
        """A failed result carrying a disconnection proof, or None ("don't know")."""
        prover, obstacles = self._prover(query)
        if prover is None:
            return None
        began = time.perf_counter()
        separation = prover.prove(query.start, query.waypoints, obstacles)
        self.stats.proof_attempts += 1
        self.stats.proof_attempt_time += time.perf_counter() - began
        if separation is None:
            return None
        return MotionResult(None, 0.0, status=PROVEN, failed_segment=separation.segment,
                            proof=separation)

    def fixed_map_part(self, geometry: Geometry, pose: Pose, exact: bool = True) -> int | None:
        """`FixedMapParts.part`: the component of the fixed map's free space the body is in
        at `pose`, 0 where it collides, None where nothing is proven."""
        return self.parts.part(geometry, pose, exact)

    def _prover(self, query: MotionQuery) -> tuple[DiscProver | None, tuple[Obstacle, ...]]:
        return self.parts.prover(query.geometry, query.obstacles)

    def _projection(self, query: MotionQuery) -> Projection | None:
        return self.parts.projection(query.geometry)

    def _fixed_map_path(self, query: MotionQuery, time_limit: float) -> MotionResult:
        """The query without its obstacles, planned once per route and time limit."""
        walls_only = replace(query, obstacles=())
        known = self.cache.lookup(walls_only, time_limit)
        if known is not None:
            return known
        result = self._search(walls_only, make_checker(self.workspace, query.geometry),
                              time_limit)
        self.cache.store(walls_only, result, time_limit)
        return result

    def _search(self, query: MotionQuery, checker: CollisionChecker,
                time_limit: float) -> MotionResult:
        if self.proofs:
            # the direct motion first, as the search would: a door sliding into a pocket
            # of its own width has no route with clearance, only its direct motion
            direct = plan(query, checker, planner=self.planner, time_limit=time_limit,
                          seed=self.seed, interpolate=True, search=False)
            if direct.solved:
                return direct
            # the legs may use the whole limit: along a route they rarely fail, and a
            # route's legs that fail leave the search little hope within the same limit
            routed, spent = self._follow_route(query, checker, time_limit)
            if routed is not None:
                return routed
            time_limit = max(0.0, time_limit - spent)
        return plan(query, checker, planner=self.planner, time_limit=time_limit,
                    seed=self.seed, simplify=True, interpolate=True)

    def _follow_route(self, query: MotionQuery, checker: CollisionChecker,
                      time_limit: float) -> tuple[MotionResult | None, float]:
        """The query planned leg by leg along routes between its points, and the seconds
        the legs' search took; None when there is no route or a leg fails (the ordinary
        search then runs). Finding the route and planning direct legs are not charged to
        the time limit: like a proof, they are bounded computations on the map, not a
        search that may run on."""
        finder, obstacles, lift = self._router(query)
        if finder is None:
            return None, 0.0
        self.stats.route_attempts += 1
        legs = self._legs(query, finder, obstacles, lift)
        # Direct legs, like the route, are a bounded computation (collision checks along
        # known curves), not charged to the limit; most routes need nothing else. Where a
        # leg is not direct (a pose whose heading the corridor cannot swing round), or
        # the ends see each other, the legs that turn on the spot are tried (2D), and only
        # then a search on the legs.
        result = None if legs is None else self._direct(legs, checker)
        pivoted = None
        if result is None or not result.solved:
            pivoted = self._pivoted(query, checker, finder, obstacles)
            if pivoted is not None:
                result = self._direct(pivoted, checker)
        began = time.perf_counter()
        if legs is not None and not result.solved:
            result = plan(pivoted or legs, checker, planner=self.planner,
                          time_limit=time_limit, seed=self.seed, interpolate=True)
        spent = time.perf_counter() - began
        if result is None or not result.solved:
            return None, spent
        self.stats.pivoted += pivoted is not None
        self.stats.routed += 1
        return replace(result, status=ROUTED), spent

    @staticmethod
    def _legs(query: MotionQuery, finder: RouteFinder, obstacles: tuple[Obstacle, ...],
              lift: Any) -> MotionQuery | None:
        """The query through the poses of its routes' corners; None when a segment has no
        route or no segment has corners (the ends see each other)."""
        points: list[Pose] = []
        for a, b in zip((query.start, *query.waypoints), query.waypoints):
            corners = finder.route(a, b, obstacles)
            if corners is None:
                return None
            points += lift(corners, points[-1] if points else a, b)
        if len(points) == len(query.waypoints):
            return None
        return replace(query, waypoints=tuple(points))

    def _direct(self, query: MotionQuery, checker: CollisionChecker) -> MotionResult:
        return plan(query, checker, planner=self.planner, time_limit=UNCHARGED,
                    seed=self.seed, interpolate=True, search=False)

    def _pivoted(self, query: MotionQuery, checker: CollisionChecker, finder: RouteFinder,
                 obstacles: tuple[Obstacle, ...]) -> MotionQuery | None:
        """The query along routes of straight legs that turn on the spot (routes.py),
        between turning points on the heading lines of its poses where there are such
        points; None on a 3D world or for a body that cannot reverse."""
        motion = query.geometry.motion
        if (not self.pivots or isinstance(self.workspace, MeshWorkspace)
                or (motion and motion.model == "dubins")):
            return None
        # turns checked at headings that move no point of the body more than a map cell
        turning = Turning(checker.is_free,
                          turn_step(motion.turning_radius if motion else None, checker.resolution),
                          TURN_REACH * finder.outer, finder.size / 2,
                          checker.resolution / finder.outer)
        poses: list[Pose] = []
        for a, b in zip((query.start, *query.waypoints), query.waypoints):
            ta, tb = (turning.point(p, reverses=True) or tuple(p[:2]) for p in (a, b))
            corners = finder.route((*ta, a[2]), (*tb, b[2]), obstacles) or [ta, tb]
            poses += pivoted_waypoints([ta, *corners[1:-1], tb], poses[-1] if poses else a,
                                       b, True, turning)
        return replace(query, waypoints=tuple(poses))

    def _router(self, query: MotionQuery) -> tuple[RouteFinder | None, tuple[Obstacle, ...], Any]:
        """The route finder of the query's footprint on a 2D map or a 3D world's projection,
        the obstacles it is given, and how a route's corners become poses."""
        if isinstance(self.workspace, MeshWorkspace):
            projected = self._projection(query)
            if projected is None:
                return None, (), None
            return projected.finder, projected.route_obstacles(query.obstacles), projected.lift
        if self.workspace.grid is None:
            return None, (), None
        footprint = footprint_of(query.geometry)
        if footprint not in self._routes:
            self._routes[footprint] = RouteFinder(self.workspace.grid, footprint)
        reverses = query.geometry.motion is None or query.geometry.motion.model != "dubins"
        return (self._routes[footprint], query.obstacles,
                lambda corners, a, b: routed_waypoints(corners, a, b, reverses))

    def _counted(self, answer: Answer) -> Answer:
        self.stats.add(answer.how, answer.seconds)
        return answer


def is_clear(checker: CollisionChecker, path: list[Pose]) -> bool:
    """Every state of a (dense) path is free with the checker's obstacles where they stand.
    Pose by pose, stopping at the first collision: `check_batch` would build every table of
    the footprint first (seconds, once), where a path needs a few of them."""
    return all(checker.is_free(pose) for pose in path)
