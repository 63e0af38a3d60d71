"""Motion planning with OMPL's Python bindings (the `ompl` 2.0 wheels).

One query is one or more OMPL problems, one per segment (start → first waypoint → ...), each
on a state space chosen by the movable's motion model: Reeds-Shepp, Dubins or SE(2) over the
map's (x, y) bounds, SE(3) over the workspace box. Every state OMPL checks goes through
`CollisionChecker.check`; the obstacles it reports are remembered (ω of an explanation), and
for a failed segment the states the planner grew from that segment's start are returned
(σ of an explanation is computed from their hull, see `explain.py`).

Guarantees: only exact solutions are returned (OMPL's approximate ones are rejected), every
returned path is re-validated motion by motion, and with a seed the same query gives the same
path (except for PRM and PRM*, which look for a solution in a second thread).
"""

from __future__ import annotations

import math
import time
from contextlib import contextmanager
from dataclasses import dataclass, field
from typing import Callable, Iterator, Sequence

import numpy as np
from ompl import base as ob
from ompl import geometric as og
from ompl import util as ou
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components

from tampddl.manifest.model import Geometry
from tampddl.motion.explain import body_radius
from tampddl.motion.types import CollisionChecker, MotionQuery, MotionResult, Pose

DEFAULT_PLANNER = "rrtconnect"
DUBINS_PLANNER = "rrt"  # the default for Dubins movables, which RRTConnect cannot handle
DEFAULT_TIME_LIMIT = 3.0  # seconds per query, the paper's setting (section 7)

# Statuses that are not OMPL's own (OMPL's are its PlannerStatus strings, e.g. "Timeout").
INVALID_START = "Invalid start"
INVALID_GOAL = "Invalid goal"
INVALID_PATH = "Invalid path"  # OMPL claimed a solution that fails re-validation
OUT_OF_TIME = "Timeout"  # the query's budget was used up before this segment began
DIRECT = "Exact solution (direct)"  # the direct motion was free: no search ran
NO_DIRECT = "No direct motion"  # the direct motion was not free and no search was asked


class PlanningError(ValueError):
    """A query or an option that cannot be planned at all (not a failed search)."""


@dataclass(frozen=True)
class PlannerInfo:
    """A planner of the installed bindings, and what it needs or gives."""

    name: str  # our name: lower case, "*" written "star"
    ompl_class: str
    optimizing: bool = False  # asymptotically optimal: would use the whole time limit
    dubins: bool = True  # works for a forward-only car (measured: docs/motion.md)
    reports_search: bool = True  # its PlannerData holds the tree/roadmap it grew (for σ)


# Dubins motions cannot be reversed. Measured on an open room (3 seeds, 2 s): RRTConnect,
# AORRTC, FMT and BFMT never find a path; PRM, PRM*, BKPIECE1 and LBKPIECE1 return paths
# that traverse edges backwards (re-validation rejects them). The RRT* family warns that it
# assumes symmetry, but its paths re-validate.
PLANNERS: dict[str, PlannerInfo] = {
    p.name: p
    for p in (
        PlannerInfo("rrt", "RRT"),
        PlannerInfo("rrtconnect", "RRTConnect", dubins=False),
        PlannerInfo("rrtstar", "RRTstar", optimizing=True),
        PlannerInfo("informedrrtstar", "InformedRRTstar", optimizing=True),
        PlannerInfo("sorrtstar", "SORRTstar", optimizing=True),
        PlannerInfo("prm", "PRM", optimizing=True, dubins=False),
        PlannerInfo("prmstar", "PRMstar", optimizing=True, dubins=False),
        PlannerInfo("kpiece1", "KPIECE1"),
        PlannerInfo("bkpiece1", "BKPIECE1", dubins=False),
        PlannerInfo("lbkpiece1", "LBKPIECE1", dubins=False),
        PlannerInfo("fmt", "FMT", optimizing=True, dubins=False),
        PlannerInfo("bfmt", "BFMT", optimizing=True, dubins=False),
        PlannerInfo("bitstar", "BITstar", optimizing=True),
        PlannerInfo("aorrtc", "AORRTC", optimizing=True, dubins=False, reports_search=False),
    )
    if hasattr(og, p.ompl_class)
}

# Planners of OMPL's C++ library that the 2.0.1 wheels do not bind (docs/motion.md).
NOT_IN_BINDINGS = (
    "LazyRRT", "LazyPRM", "LazyPRMstar", "EST", "BiEST", "ProjEST", "SBL", "STRIDE", "PDST",
    "TRRT", "BiTRRT", "LBTRRT", "RRTsharp", "RRTXstatic", "ABITstar", "AITstar", "EITstar",
    "SPARS", "SPARStwo", "CForest", "AnytimePathShortening", "QRRT",
)


def available_planners(model: str | None = None) -> tuple[str, ...]:
    """Names `plan` accepts, as far as the installed bindings provide them; for `model`
    "dubins" only those that handle it."""
    return tuple(n for n, p in PLANNERS.items() if model != "dubins" or p.dubins)


def planner_info(name: str) -> PlannerInfo:
    """The planner called `name`; "RRT*", "RRT-Connect", "kpiece1" etc. are all accepted."""
    key = name.lower().replace("*", "star").replace("-", "").replace("_", "").replace(" ", "")
    if key in PLANNERS:
        return PLANNERS[key]
    missing = {m.lower(): m for m in NOT_IN_BINDINGS}
    if key in missing:
        raise PlanningError(f"planner {name!r} ({missing[key]}) is not in the installed OMPL "
                            f"bindings; available: {', '.join(PLANNERS)}")
    raise PlanningError(f"unknown planner {name!r}; available: {', '.join(PLANNERS)}")


# -- state spaces --------------------------------------------------------------------------


@dataclass(frozen=True)
class _SpaceKind:
    """How one motion model maps to an OMPL space and back to poses."""

    model: str
    turning_radius: float | None

    @property
    def dimension(self) -> int:
        return 3 if self.model == "se3" else 2

    def make(self, bounds: tuple[Sequence[float], Sequence[float]]) -> ob.StateSpace:
        if self.model == "reeds-shepp":
            space = ob.ReedsSheppStateSpace(self.turning_radius)
        elif self.model == "dubins":
            space = ob.DubinsStateSpace(self.turning_radius, False)
        elif self.model == "se2":
            space = ob.SE2StateSpace()
        else:
            space = ob.SE3StateSpace()
        low, high = bounds
        box = ob.RealVectorBounds(self.dimension)
        for axis in range(self.dimension):
            box.setLow(axis, float(low[axis]))
            box.setHigh(axis, float(high[axis]))
        space.setBounds(box)
        return space

    def set_state(self, state: ob.State, pose: Pose) -> None:
        if self.dimension == 2:
            state.setX(pose[0])
            state.setY(pose[1])
            state.setYaw(_wrap(pose[2]))
            return
        state.setXYZ(pose[0], pose[1], pose[2])
        qx, qy, qz, qw = _unit_quaternion(pose[3:7])
        rotation = state.rotation()
        rotation.x, rotation.y, rotation.z, rotation.w = qx, qy, qz, qw

    def pose_of(self, state: ob.State) -> Pose:
        if self.dimension == 2:
            return (state.getX(), state.getY(), state.getYaw())
        r = state.rotation()
        return (state.getX(), state.getY(), state.getZ(), r.x, r.y, r.z, r.w)

    def check_step(self, resolution: float, radius: float) -> float:
        """Longest motion (in the space's own distance) between two checked states such that
        no point of the body, at most `radius` from its origin, moves more than `resolution`.

        A point at distance r moves |dp| + r·|dθ|. SE(2) weighs the angle 0.5 and SE(3)
        measures rotations by half their angle, so there |dθ| <= 2·step; on a car's curve
        the heading turns 1/ρ per metre driven.
        """
        if self.model in ("reeds-shepp", "dubins"):
            return resolution / (1.0 + radius / self.turning_radius)
        return resolution / (1.0 + 2.0 * radius)


def _space_kind(geometry: Geometry, dimension: int) -> _SpaceKind:
    motion = geometry.motion
    if motion is None:
        raise PlanningError("the movable has no motion model")
    kind = _SpaceKind(motion.model, motion.turning_radius)
    if motion.model in ("reeds-shepp", "dubins") and not (motion.turning_radius or 0) > 0:
        raise PlanningError(f"a {motion.model} movable needs a positive turning radius")
    if kind.dimension != dimension:
        raise PlanningError(f"motion model {motion.model} is {kind.dimension}D but the "
                            f"workspace is {dimension}D")
    return kind


def validity_step(geometry: Geometry, resolution: float) -> float:
    """The longest motion, in the state space's own distance, that `plan` leaves unchecked
    for this movable when no point of it may move more than `resolution` metres."""
    kind = _space_kind(geometry, geometry.motion.dimension if geometry.motion else 2)
    return kind.check_step(resolution, body_radius(geometry))


def interpolate_path(
    path: Sequence[Pose],
    geometry: Geometry,
    bounds: tuple[Sequence[float], Sequence[float]],
    step: float,
) -> list[Pose]:
    """`path` with states inserted along the motion model's own curves (Reeds-Shepp arcs,
    Dubins arcs, straight lines and rotations) so that consecutive states are at most `step`
    apart in the space's distance: what a validator re-checks at its own resolution."""
    kind = _space_kind(geometry, geometry.motion.dimension if geometry.motion else 2)
    with _quiet_ompl():
        si = ob.SpaceInformation(kind.make(bounds))
        si.setStateValidityChecker(lambda state: True)
        si.setStateValidityCheckingResolution(min(1.0, step / si.getMaximumExtent()))
        si.setup()
        dense = og.PathGeometric(si)
        for pose in path:
            state = si.allocState()
            kind.set_state(state, pose)
            dense.append(state)
        dense.interpolate()
        poses = [kind.pose_of(s) for s in dense.getStates()]
    if poses:
        poses[0], poses[-1] = tuple(path[0]), tuple(path[-1])
    return poses


def _wrap(angle: float) -> float:
    """Into [-π, π), where OMPL's SO(2) bounds are."""
    return (angle + math.pi) % (2 * math.pi) - math.pi


def _unit_quaternion(q: Sequence[float]) -> tuple[float, float, float, float]:
    norm = math.sqrt(sum(v * v for v in q))
    if norm == 0:
        raise PlanningError("a pose has a zero quaternion")
    return tuple(v / norm for v in q)  # type: ignore[return-value]


# -- validity ------------------------------------------------------------------------------


@dataclass
class _RecordingValidity:
    """OMPL's validity checker: a plain callable over `checker.check` that remembers the
    movable obstacles found in collision (ω). It holds no OMPL object, so no reference cycle
    through C++ keeps a SpaceInformation alive.

    An obstacle counts only where it is what makes a state invalid, that is where the state
    does not also collide with the fixed workspace: a state inside a wall stays invalid with
    or without the obstacle, so it is no evidence that the obstacle blocks anything (and OMPL
    checks many such states in the middle of motions through walls).
    """

    checker: CollisionChecker
    pose_of: Callable[[ob.State], Pose]
    collided: set[str] = field(default_factory=set)

    def __call__(self, state: ob.State) -> bool:
        return self.pose_is_free(self.pose_of(state))

    def pose_is_free(self, pose: Pose) -> bool:
        report = self.checker.check(pose)
        if report.obstacles and not report.fixed:
            self.collided |= report.obstacles
        return report.free


# -- planning ------------------------------------------------------------------------------


@dataclass(frozen=True)
class _Options:
    planner: PlannerInfo
    seed: int | None
    simplify: bool
    interpolate: bool
    optimize: bool
    check_step: float
    search: bool = True


@dataclass
class _Segment:
    path: list[Pose] | None
    status: str
    samples: list[Pose] = field(default_factory=list)


def plan(
    query: MotionQuery,
    checker: CollisionChecker,
    planner: str | None = None,
    time_limit: float = DEFAULT_TIME_LIMIT,
    seed: int | None = None,
    simplify: bool = False,
    interpolate: bool = False,
    *,
    optimize: bool = False,
    resolution: float | None = None,
    search: bool = True,
) -> MotionResult:
    """Plan `query.movable` from `query.start` through `query.waypoints` with `checker`
    (built for this movable and the query's obstacles).

    `planner` is one of `available_planners()`; by default RRTConnect (RRT for Dubins).
    `time_limit` (seconds) is the budget of the whole query; each segment gets what is left.
    `seed` makes the search repeatable. `simplify` shortens the path with OMPL's simplifier
    (within the remaining budget); `interpolate` inserts states so that consecutive states are
    one validity-check step apart. Optimizing planners stop at their first exact solution
    unless `optimize`. `resolution` (metres, default `checker.resolution`) is how far any point
    of the body may move between two checked states. With `search=False` only the direct
    motion of each segment is tried (status `NO_DIRECT` when it is not free).

    On failure `path` is None, `failed_segment` says which segment failed, `samples` holds the
    states the planner grew from that segment's start, and `collided` every movable obstacle
    the validity checker hit during the query.
    """
    began = time.perf_counter()
    kind = _space_kind(query.geometry, checker.dimension)
    info = planner_info(planner or (DUBINS_PLANNER if kind.model == "dubins" else DEFAULT_PLANNER))
    if kind.model == "dubins" and not info.dubins:
        raise PlanningError(f"planner {info.name} does not handle Dubins motions (they cannot "
                            f"be reversed); use one of {', '.join(available_planners('dubins'))}")
    if not query.waypoints:
        raise PlanningError("a motion query needs at least one waypoint")
    step = kind.check_step(resolution or checker.resolution, body_radius(query.geometry))
    options = _Options(info, seed, simplify, interpolate, optimize, step, search)
    validity = _RecordingValidity(checker, kind.pose_of)
    deadline = began + time_limit
    path: list[Pose] = [query.start]
    for index, (start, goal) in enumerate(zip((query.start, *query.waypoints), query.waypoints)):
        segment = _plan_segment(kind, checker, validity, start, goal, deadline, options, index)
        if segment.path is None:
            return MotionResult(None, time.perf_counter() - began, segment.samples,
                                frozenset(validity.collided), segment.status,
                                failed_segment=index)
        path.extend(segment.path[1:])
    return MotionResult(path, time.perf_counter() - began, [], frozenset(validity.collided),
                        segment.status)


def _plan_segment(
    kind: _SpaceKind,
    checker: CollisionChecker,
    validity: _RecordingValidity,
    start: Pose,
    goal: Pose,
    deadline: float,
    options: _Options,
    index: int,
) -> _Segment:
    if not validity.pose_is_free(start):
        return _Segment(None, INVALID_START, [start])  # nothing is reachable from here
    if not validity.pose_is_free(goal):
        return _Segment(None, INVALID_GOAL)  # no search ran: σ falls back to {goal}
    remaining = deadline - time.perf_counter()
    if remaining <= 0:
        return _Segment(None, OUT_OF_TIME)
    with _quiet_ompl():
        if options.seed is not None:
            _seed_ompl(options.seed, index)
        return _search(kind, checker, validity, start, goal, remaining, options)


def _search(
    kind: _SpaceKind,
    checker: CollisionChecker,
    validity: _RecordingValidity,
    start: Pose,
    goal: Pose,
    time_limit: float,
    options: _Options,
) -> _Segment:
    began = time.perf_counter()
    si = ob.SpaceInformation(kind.make(checker.bounds))
    si.setStateValidityChecker(validity)
    si.setStateValidityCheckingResolution(min(1.0, options.check_step / si.getMaximumExtent()))
    si.setup()
    start_state, goal_state = si.allocState(), si.allocState()  # owned by Python: never free
    kind.set_state(start_state, start)
    kind.set_state(goal_state, goal)
    if si.checkMotion(start_state, goal_state):
        # The direct motion first: cheap, the shortest path there is when it is free, and the
        # only way through a passage of measure zero that sampling never hits, such as a door
        # sliding into a pocket of its own width.
        direct = og.PathGeometric(si, start_state, goal_state)
        return _finish(kind, direct, DIRECT, start, goal, options, checked=True)
    if not options.search:
        return _Segment(None, NO_DIRECT)
    setup = og.SimpleSetup(si)
    setup.setStartAndGoalStates(start_state, goal_state)
    if not options.optimize:
        setup.setOptimizationObjective(_first_solution_objective(si))
    setup.setPlanner(getattr(og, options.planner.ompl_class)(si))
    status = setup.solve(_termination(setup, time_limit, first_solution=not options.optimize))
    if not setup.haveExactSolutionPath():  # none, or only OMPL's approximate one
        return _Segment(None, status.asString(), _start_component(setup, si, kind, start_state))
    solution = og.PathGeometric(setup.getSolutionPath())
    if options.simplify:
        left = max(0.0, time_limit - (time.perf_counter() - began))
        og.PathSimplifier(si).simplify(solution, left)
    segment = _finish(kind, solution, status.asString(), start, goal, options)
    if segment.path is None:
        segment.samples = _start_component(setup, si, kind, start_state)
    return segment


def _finish(
    kind: _SpaceKind,
    solution: og.PathGeometric,
    status: str,
    start: Pose,
    goal: Pose,
    options: _Options,
    checked: bool = False,
) -> _Segment:
    """Interpolate if asked, re-validate every motion (unless `checked`: the direct motion
    was just checked at the same resolution), and convert to the caller's poses."""
    if options.interpolate:
        solution.interpolate()
    if not checked and not solution.check():
        return _Segment(None, INVALID_PATH)
    poses = [kind.pose_of(s) for s in solution.getStates()]
    poses[0], poses[-1] = start, goal  # the caller's own numbers (yaw not wrapped)
    return _Segment(poses, status)


def _first_solution_objective(si: ob.SpaceInformation) -> ob.OptimizationObjective:
    """Path length with an infinite cost threshold: any exact solution satisfies it, so
    asymptotically optimal planners (RRT*, PRM, BIT*, ...) stop at their first one."""
    objective = ob.PathLengthOptimizationObjective(si)
    objective.setCostThreshold(ob.Cost(math.inf))
    return objective


def _termination(
    setup: og.SimpleSetup, time_limit: float, first_solution: bool
) -> ob.PlannerTerminationCondition:
    """The time limit, and unless optimizing, as soon as an exact solution is known (RRT,
    KPIECE1 and the like stop by themselves; this catches planners that keep going)."""
    timed = ob.timedPlannerTerminationCondition(time_limit)
    if not first_solution:
        return timed
    return ob.plannerOrTerminationCondition(
        timed, ob.exactSolnPlannerTerminationCondition(setup.getProblemDefinition())
    )


def _start_component(
    setup: og.SimpleSetup, si: ob.SpaceInformation, kind: _SpaceKind, start: ob.State
) -> list[Pose]:
    """The states of the planner's graph connected to the start state (its tree, or its
    roadmap component). The start is found by its state rather than by OMPL's start tag,
    because some planners tag every unconnected sample (FMT) or nothing (BFMT).
    Empty when the planner reports no graph (AORRTC)."""
    data = ob.PlannerData(si)
    setup.getPlannerData(data)
    count = data.numVertices()
    states = [data.getVertex(i).getState() for i in range(count)]
    roots = [i for i, s in enumerate(states) if si.distance(s, start) <= 1e-9]
    if not roots:
        return []
    rows, cols = [], []
    for i in range(count):
        for j in data.getEdges(i):
            rows.append(i)
            cols.append(j)
    graph = coo_matrix((np.ones(len(rows)), (rows, cols)), shape=(count, count))
    _, labels = connected_components(graph, directed=False)
    wanted = {labels[r] for r in roots}
    return [kind.pose_of(s) for s, label in zip(states, labels) if label in wanted]


# -- OMPL's global state -------------------------------------------------------------------


def _seed_ompl(seed: int, segment: int) -> None:
    """OMPL draws every RNG's seed from one global generator; reseeding it right before the
    segment's objects are built makes their RNGs, and so the search, repeat. OMPL wants a
    seed in 1..2^32-1 and logs an error when reseeding after RNGs exist (we reseed on
    purpose, so that message is silenced)."""
    previous = ou.getLogLevel()
    ou.setLogLevel(ou.LOG_NONE)
    try:
        ou.RNG.setSeed((seed + segment) % (2**32 - 1) + 1)
    finally:
        ou.setLogLevel(previous)


@contextmanager
def _quiet_ompl() -> Iterator[None]:
    """OMPL prints an INFO line or two per query on the console, which would drown a
    command's output; while planning, show only its errors (the caller's level otherwise)."""
    previous = ou.getLogLevel()
    if previous.value < ou.LOG_ERROR.value:
        ou.setLogLevel(ou.LOG_ERROR)
    try:
        yield
    finally:
        ou.setLogLevel(previous)
