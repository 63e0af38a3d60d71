"""Conditional obstacles on UP's motion constraints.

UP's `tamp.Waypoints` keys its obstacles by movable object, each with a configuration
expression and no condition. An obstacle written `(when CONDITION OBSTACLE)` in `:avoid` is
present only in the states where CONDITION holds when the action starts, so the lowering
keeps the conditions beside the obstacles: `constraint.obstacle_conditions`, a dict from the
movable object to the condition (a UP expression over the action's parameters), holds an
entry for each conditional obstacle and none for the others. A `GroundConstraint` carries
the same dict, grounded. Cloning a UP problem keeps it (UP copies the list of constraints,
not the constraints).
"""

from __future__ import annotations

from typing import Callable

import unified_planning.model as upm

ATTRIBUTE = "obstacle_conditions"


def conditions_of(constraint) -> dict:
    """Movable object → the condition under which it is an obstacle (absent: always)."""
    return getattr(constraint, ATTRIBUTE, None) or {}


def set_conditions(constraint, conditions: dict) -> None:
    setattr(constraint, ATTRIBUTE, dict(conditions))


def present(constraint, holds: Callable[[upm.FNode], bool]) -> dict:
    """The obstacles of `constraint` whose condition `holds` (in the state meant)."""
    conditions = conditions_of(constraint)
    return {obstacle: pose for obstacle, pose in (constraint.obstacles or {}).items()
            if obstacle not in conditions or holds(conditions[obstacle])}
