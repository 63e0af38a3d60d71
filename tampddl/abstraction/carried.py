"""Carried movables on UP's motion constraints.

UP's `tamp.Waypoints` moves one movable. A `path` with `:carry (TERM*)` moves the union of
its movable and the carried movables, each at its manifest grasp, so the lowering keeps the
carried terms beside the constraint: `constraint.carried`, a tuple of UP expressions (the
action's parameters or objects), empty for a motion that carries nothing. A
`GroundConstraint` and a `GroundMotion` carry the same, grounded. Cloning a UP problem keeps
it (UP copies the list of constraints, not the constraints).
"""

from __future__ import annotations

ATTRIBUTE = "carried"


def carried_of(constraint) -> tuple:
    """The expressions of the movables the constraint's motion carries (maybe none)."""
    return tuple(getattr(constraint, ATTRIBUTE, None) or ())


def set_carried(constraint, carried) -> None:
    setattr(constraint, ATTRIBUTE, tuple(carried))
