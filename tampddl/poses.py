"""Where each movable stands in the initial state, read from the pose fluents the domain uses.

A pose fluent is an object fluent from a movable to a configuration that a `path` reads as
its start (`(= (pose ?r) ?from)` with `(path ?r ?from ...)`) or that an obstacle entry names
(`(?d (door-pose ?d))`). Other such fluents (`button`, `open-pose`) are not poses.
"""

from __future__ import annotations

from tampddl.check import task as t


def pose_fluents(task: t.Task) -> set[str]:
    names: set[str] = set()
    for action in task.actions.values():
        for constraint in action.motion:
            for spec in constraint.obstacles:
                if isinstance(spec.configuration, t.FluentTerm):
                    names.add(spec.configuration.function.name)
            names |= start_fluents(action, constraint)
    return names


def start_fluents(action: t.Action, constraint: t.MotionConstraint) -> set[str]:
    """Fluents `f` with `(= (f MOVABLE) START)` among the action's precondition conjuncts."""
    if isinstance(constraint.start, t.FluentTerm):
        return {constraint.start.function.name}
    found: set[str] = set()
    parts = action.precondition.parts if isinstance(action.precondition, t.AndF) else \
        (action.precondition,) if action.precondition is not None else ()
    for part in parts:
        if not isinstance(part, t.Equals):
            continue
        for fluent, other in ((part.left, part.right), (part.right, part.left)):
            if (isinstance(fluent, t.FluentTerm) and other == constraint.start
                    and fluent.args == (constraint.movable,)):
                found.add(fluent.function.name)
    return found


def initial_poses(task: t.Task) -> dict[str, str]:
    """Movable name → configuration name in the initial state."""
    fluents = pose_fluents(task)
    poses: dict[str, str] = {}
    for value in task.init:
        target = value.target
        if (isinstance(target, t.FluentTerm) and target.function.name in fluents
                and len(target.args) == 1 and isinstance(value.value, t.Obj)):
            poses[target.args[0].name] = value.value.name
    return poses
