"""An independent check of a plan and its paths, shared by `tampddl validate` and `solve`.

The task plan is replayed with UP's simulator (applicability of every step, the goal at the
end). Each motion is then checked on its own: its path starts at the start configuration,
passes the waypoints in order and ends at the last one; consecutive states are close
(no jumps a planner could hide a collision in); and every state, plus states interpolated
between them along the motion model's curves at a finer resolution than planning used, is
collision-free against the map and the movable obstacles where they stand in that state
(exact polygon tests in 2D).

Without paths, each motion is planned here (the motion layer, as `solve` uses it) in the
state where its step starts, and the path found is checked like a given one. A motion proven
impossible (a disconnection proof) makes the plan invalid; one not found within the time
limit leaves it *not shown valid*: a search that runs out of time proves nothing.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import unified_planning.model as upm

from tampddl.motion.checkers import make_checker
from tampddl.motion.planning import interpolate_path, validity_step
from tampddl.motion.types import Obstacle, Pose
from tampddl.abstraction.problem import Refinements, abstract_problem
from tampddl.abstraction.geometry import configuration, geometry, moving_body
from tampddl.solve.result import MotionOracle
from tampddl.abstraction.simulate import GroundMotion, PlanInvalid, ground_motions
from tampddl.lower.plans import plan_from_steps

POSE_TOLERANCE = 1e-3  # metres / radians between a path's end and its configuration
MAX_STEP_CELLS = 4.0  # largest move between two states of a path, in map cells
FINER = 4  # validation resolution: this many times finer than the map's


@dataclass
class Validation:
    problems: list[str] = field(default_factory=list)  # shown wrong
    unshown: list[str] = field(default_factory=list)  # neither shown right nor wrong
    motions_checked: int = 0  # paths given (the paths file) and checked
    motions_planned: int = 0  # paths planned here and checked
    states_checked: int = 0

    @property
    def valid(self) -> bool:
        return not self.problems and not self.unshown


@dataclass
class MotionPlanning:
    """How `validate` plans the motions of a plan given without paths."""

    oracle: MotionOracle
    time_limit: float  # seconds per motion


def validate(problem: upm.Problem, steps, paths: dict[int, list[list[Pose]]] | None,
             workspace, to_up=None, planning: MotionPlanning | None = None) -> Validation:
    """`steps` over UP's actions, or over the task's with `to_up` (see `plan_from_steps`).
    Without `paths`, the motions are planned with `planning`; without either, they are not
    shown valid. A temporal plan is `validate_timed.py`'s."""
    report = Validation()
    abstract = abstract_problem(problem, Refinements())
    try:
        plan = plan_from_steps(abstract, steps, to_up)
        motions = ground_motions(problem, abstract, plan)
    except (KeyError, ValueError, PlanInvalid) as error:
        report.problems.append(f"task plan: {error}")
        return report
    if paths is None:
        for motion in motions:
            plan_and_check(motion, planning, workspace, report)
        return report
    for motion in motions:
        step_paths = paths.get(motion.step, [])
        if motion.index >= len(step_paths):
            report.problems.append(f"step {motion.step + 1}: no path for motion "
                                   f"{motion.index + 1} of `{motion.action}`")
            continue
        report.motions_checked += 1
        check_motion(motion, step_paths[motion.index], workspace, report)
    return report


def plan_and_check(motion: GroundMotion, planning: MotionPlanning | None, workspace,
                   report: Validation) -> None:
    """Plan one motion, then check the path found as a given one is checked."""
    where = describe(motion)
    if planning is None:
        report.unshown.append(f"{where}: no path given, none planned")
        return
    outcome = planning.oracle.check(motion, planning.time_limit)
    if outcome.path is None:
        if outcome.explanation is not None and outcome.explanation.proven:
            report.problems.append(f"{where}: {impossible(motion, outcome.explanation)}")
        else:
            report.unshown.append(f"{where}: no path found within {planning.time_limit:g} s "
                                  "(not a proof that none exists; raise --motion-timeout)")
        return
    report.motions_planned += 1
    found = Validation()
    check_motion(motion, outcome.path, workspace, found)
    report.states_checked += found.states_checked
    # a planned path that fails the check is the motion planner's fault, not the plan's
    report.unshown.extend(f"the path planned for it fails the check: {line}"
                          for line in found.problems)


def impossible(motion: GroundMotion, explanation) -> str:
    """A disconnection proof in words: which target, and the obstacles that separate it."""
    target = motion.waypoints[len(explanation.reached)]
    origin = (motion.start, *motion.waypoints)[len(explanation.reached)]
    blocking = ", ".join(sorted(o.name for o, _ in explanation.omega)) or "the map"
    return (f"no path from `{origin.name}` to `{target.name}` exists (proven: disconnected "
            f"by {blocking})")


def describe(motion: GroundMotion) -> str:
    carrying = "".join(f" carrying {c.name}" for c in motion.carried)
    return f"step {motion.step + 1} ({motion.action} {motion.movable.name}{carrying})"


def check_motion(motion: GroundMotion, path: list[Pose], workspace, report: Validation) -> None:
    where = describe(motion)
    if len(path) < 2:
        report.problems.append(f"{where}: a path needs at least two states")
        return
    size = len(configuration(motion.start))
    wrong = next((i for i, pose in enumerate(path, 1) if len(pose) != size), None)
    if wrong is not None:
        report.problems.append(f"{where}: state {wrong} has {len(path[wrong - 1])} values, "
                               f"not {size} as `{motion.start.name}` has")
        return
    targets = [configuration(w) for w in motion.waypoints]
    if not close(path[0], configuration(motion.start)):
        report.problems.append(f"{where}: the path does not start at `{motion.start.name}`")
    if not close(path[-1], targets[-1]):
        report.problems.append(f"{where}: the path does not end at "
                               f"`{motion.waypoints[-1].name}`")
    if not passes_in_order(path, targets):
        report.problems.append(f"{where}: the path misses a waypoint or takes them out of order")
    obstacles = tuple(Obstacle(o.name, geometry(o), configuration(c)) for o, c in motion.obstacles)
    try:  # the movable with what it carries at their grasps
        body = moving_body(motion.movable, motion.carried)
    except ValueError as error:
        report.problems.append(f"{where}: {error}")
        return
    checker = make_checker(workspace, body, obstacles)
    exact = getattr(checker, "check_exact", checker.check)
    limit = MAX_STEP_CELLS * checker.resolution
    for i, (a, b) in enumerate(zip(path, path[1:])):
        if distance(a, b) > limit:
            report.problems.append(f"{where}: states {i + 1} and {i + 2} are "
                                   f"{distance(a, b):.2f} m apart (more than {limit:.2f} m)")
            return
    # along the motion model's own curves, finer than planning checked them
    step = validity_step(body, checker.resolution / FINER)
    for state in interpolate_path(path, body, checker.bounds, step):
        report.states_checked += 1
        hit = exact(state)
        if not hit.free:
            what = ", ".join(sorted(hit.obstacles)) or "the map"
            report.problems.append(f"{where}: the path at {fmt(state)} collides with {what}")
            return


def close(a: Pose, b: Pose) -> bool:
    return len(a) == len(b) and distance(a, b) <= POSE_TOLERANCE and angle_gap(a, b) <= 1e-2


def passes_in_order(path: list[Pose], targets: list[Pose]) -> bool:
    position = 0
    for target in targets:
        while position < len(path) and not close(path[position], target):
            position += 1
        if position == len(path):
            return False
    return True


def distance(a: Pose, b: Pose) -> float:
    dimensions = 3 if len(a) == 7 else 2
    return math.dist(a[:dimensions], b[:dimensions])


def angle_gap(a: Pose, b: Pose) -> float:
    if len(a) != 3:
        return 0.0
    return abs(math.remainder(a[2] - b[2], math.tau))


def fmt(pose: Pose) -> str:
    return "(" + ", ".join(f"{v:.2f}" for v in pose) + ")"
