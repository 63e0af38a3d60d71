"""The moving body of a motion that carries other movables (`:carry`).

A carried movable rides in its carrier's frame at its grasp, so the body that moves is the
union of the carrier's footprint and each carried footprint placed by its grasp. The union
is one polygon, so every checker, table, route finder and disc prover keyed by a footprint
is keyed by the body: a body's inscribed disc lies inside the union itself (never a hull's
disc), so the disconnection proofs stay sound for it.
"""

from __future__ import annotations

from dataclasses import replace

import shapely

from tampddl.manifest.grasps import at_grasp, holds_on
from tampddl.manifest.model import Geometry
from tampddl.motion.collision2d import footprint_of


def carrying_body(mover: Geometry, carried: tuple[Geometry, ...]) -> Geometry:
    """The mover's geometry with its footprint grown by the carried footprints; the mover
    itself when nothing is carried. ValueError when a carried footprint does not hold on to
    the mover at its grasp (`manifest/grasps.py`), when the union has a hole, or for a mesh
    (carrying is decided in 2D only)."""
    if not carried:
        return mover
    if mover.mesh is not None and mover.footprint is None:
        raise ValueError("carrying is supported on 2D maps only")
    own = footprint_of(mover)
    shapes = [shapely.make_valid(shapely.Polygon(own))]
    for geometry in carried:
        if geometry.grasp is None or len(geometry.grasp) != 3:
            raise ValueError("a carried movable needs a 2D grasp [dx, dy, dyaw]")
        if not holds_on(own, footprint_of(geometry), geometry.grasp):
            raise ValueError("a carried movable must touch its carrier at its grasp (the "
                             "body that moves is one piece)")
        shapes.append(shapely.make_valid(shapely.Polygon(
            at_grasp(footprint_of(geometry), geometry.grasp))))
    union = shapely.union_all(shapes)
    if not isinstance(union, shapely.Polygon) or len(union.interiors):
        raise ValueError("a carried movable must touch its carrier at its grasp along an "
                         "edge, leaving no hole (the body that moves is one piece)")
    outline = union.simplify(0.0).exterior.coords[:-1]
    return replace(mover, footprint=tuple((float(x), float(y)) for x, y in outline), mesh=None)
