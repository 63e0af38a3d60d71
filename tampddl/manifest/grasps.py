"""Where a grasp puts a carried footprint, and whether it holds on to its carrier.

The rule the binding (M015) and the motion layer's union body share: a carried footprint,
placed in its carrier's frame by its grasp (dx, dy, dyaw), must touch or overlap the
carrier's footprint, so that the body that moves is one piece.
"""

from __future__ import annotations

import math

import shapely

from tampddl.manifest.model import Footprint


def at_grasp(footprint: Footprint, grasp: tuple[float, ...]) -> Footprint:
    """The footprint in its carrier's frame, placed by a 2D grasp (dx, dy, dyaw)."""
    dx, dy, yaw = grasp[:3]
    c, s = math.cos(yaw), math.sin(yaw)
    return tuple((dx + c * x - s * y, dy + s * x + c * y) for x, y in footprint)


def holds_on(carrier: Footprint, carried: Footprint, grasp: tuple[float, ...]) -> bool:
    """Whether the carried footprint at its grasp touches or overlaps the carrier's."""
    return bool(shapely.make_valid(shapely.Polygon(carrier)).intersects(
        shapely.make_valid(shapely.Polygon(at_grasp(carried, grasp)))))
