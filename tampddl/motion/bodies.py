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

from tampddl.manifest.model import Footprint, Geometry
from tampddl.motion.collision2d import footprint_of, placed_polygon


def carried_footprint(geometry: Geometry) -> Footprint:
    """A carried movable's footprint in its carrier's frame (placed by its grasp)."""
    if geometry.grasp is None or len(geometry.grasp) != 3:
        raise ValueError("a carried movable needs a 2D grasp [dx, dy, dyaw]")
    placed = placed_polygon(footprint_of(geometry), geometry.grasp)
    return tuple((float(x), float(y)) for x, y in placed.exterior.coords[:-1])


def carrying_body(mover: Geometry, carried: tuple[Geometry, ...]) -> Geometry:
    """The mover's geometry with its footprint grown by the carried footprints; the mover
    itself when nothing is carried. ValueError when the union is not one piece (a grasp that
    holds a movable away from its carrier) or the workspace is 3D (a mesh)."""
    if not carried:
        return mover
    if mover.mesh is not None and mover.footprint is None:
        raise ValueError("carrying is supported on 2D maps only")
    shapes = [placed_polygon(footprint_of(mover), (0.0, 0.0, 0.0))]
    shapes += [shapely.Polygon(carried_footprint(g)) for g in carried]
    union = shapely.union_all(shapes)
    if not isinstance(union, shapely.Polygon) or len(union.interiors):
        raise ValueError("a carried movable must touch its carrier at its grasp (the body "
                         "that moves is one piece without holes)")
    outline = tuple((float(x), float(y)) for x, y in shapely.Polygon(union.exterior)
                    .simplify(0.0).exterior.coords[:-1])
    return replace(mover, footprint=outline, mesh=None)
