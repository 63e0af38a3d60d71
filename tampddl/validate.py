"""An independent check of a plan and its paths, shared by `tampddl validate` and `solve`.

The task plan is replayed with UP's simulator (applicability of every step, the goal at the
end). Each motion is then checked on its own: its path starts at the start configuration,
passes the waypoints in order and ends at the last one; consecutive states are close
(no jumps a planner could hide a collision in); and every state, plus states interpolated
between them along the motion model's curves at a finer resolution than planning used, is
collision-free against the map and the movable obstacles where they stand in that state
(exact polygon tests in 2D).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import unified_planning.model as upm

from tampddl.motion.checkers import make_checker
from tampddl.motion.planning import interpolate_path, validity_step
from tampddl.motion.types import Obstacle, Pose
from tampddl.abstraction.problem import Refinements, abstract_problem
from tampddl.solve.motion_oracle import configuration, geometry
from tampddl.abstraction.simulate import GroundMotion, PlanInvalid, ground_motions
from tampddl.lower.plans import plan_from_steps

POSE_TOLERANCE = 1e-3  # metres / radians between a path's end and its configuration
MAX_STEP_CELLS = 4.0  # largest move between two states of a path, in map cells
FINER = 4  # validation resolution: this many times finer than the map's


@dataclass
class Validation:
    problems: list[str] = field(default_factory=list)
    motions_checked: int = 0
    states_checked: int = 0

    @property
    def valid(self) -> bool:
        return not self.problems


def validate(problem: upm.Problem, steps, paths: dict[int, list[list[Pose]]] | None,
             workspace, to_up=None) -> Validation:
    """`steps` over UP's actions, or over the task's with `to_up` (see `plan_from_steps`)."""
    report = Validation()
    abstract = abstract_problem(problem, Refinements())
    try:
        plan = plan_from_steps(abstract, steps, to_up)
        motions = ground_motions(problem, abstract, plan)
    except (KeyError, ValueError, PlanInvalid) as error:
        report.problems.append(f"task plan: {error}")
        return report
    if paths is None:
        return report
    for motion in motions:
        step_paths = paths.get(motion.step, [])
        if motion.index >= len(step_paths):
            report.problems.append(f"step {motion.step + 1}: no path for motion "
                                   f"{motion.index + 1} of `{motion.action}`")
            continue
        check_motion(motion, step_paths[motion.index], workspace, report)
    return report


def check_motion(motion: GroundMotion, path: list[Pose], workspace, report: Validation) -> None:
    where = f"step {motion.step + 1} ({motion.action} {motion.movable.name})"
    report.motions_checked += 1
    if len(path) < 2:
        report.problems.append(f"{where}: a path needs at least two states")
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
    checker = make_checker(workspace, geometry(motion.movable), obstacles)
    exact = getattr(checker, "check_exact", checker.check)
    limit = MAX_STEP_CELLS * checker.resolution
    for i, (a, b) in enumerate(zip(path, path[1:])):
        if distance(a, b) > limit:
            report.problems.append(f"{where}: states {i + 1} and {i + 2} are "
                                   f"{distance(a, b):.2f} m apart (more than {limit:.2f} m)")
            return
    # along the motion model's own curves, finer than planning checked them
    step = validity_step(geometry(motion.movable), checker.resolution / FINER)
    for state in interpolate_path(path, geometry(motion.movable), checker.bounds, step):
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
