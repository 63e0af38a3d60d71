"""UP's TAMP objects in the motion layer's terms (a movable's shape and motion model, a
configuration's coordinates), and the fixed map's parts for them: what the proofs that no
plan exists ask of the geometry, without the motion planning layer."""

from __future__ import annotations

from pathlib import Path

import unified_planning.model as upm

from tampddl.manifest.model import Geometry, MapWorkspace, MeshWorkspace, MotionSpec
from tampddl.motion.bodies import carrying_body
from tampddl.motion.parts import FixedMapParts
from tampddl.motion.types import Pose


def configuration(obj: upm.Object) -> Pose:
    return tuple(float(v) for v in obj.configuration)


def geometry(obj: upm.Object) -> Geometry:
    """A MovableObject's shape and motion model in the manifest's terms."""
    parameters = dict(obj.parameters or {})
    model = parameters.get("motion_model") or obj.motion_model.name.lower().replace(
        "reedsshepp", "reeds-shepp")
    motion = MotionSpec(model, parameters.get("turning_radius"), parameters.get("max_speed"),
                        parameters.get("max_turn_rate"))
    footprint = tuple(tuple(map(float, p)) for p in obj.footprint) if obj.footprint else None
    mesh = Path(obj.model) if obj.model else None
    grasp = parameters.get("grasp")
    return Geometry(footprint, mesh, motion, tuple(map(float, grasp)) if grasp else None)


def moving_body(movable: upm.Object, carried: tuple[upm.Object, ...] = ()) -> Geometry:
    """The geometry that moves: the movable's, grown by what it carries at their grasps."""
    return carrying_body(geometry(movable), tuple(geometry(c) for c in carried))


class MapParts:
    """`fixed_map_part` for UP objects on one workspace (what `NoPlanProver` asks); `exact`
    as in `FixedMapParts.part`."""

    def __init__(self, workspace: MapWorkspace | MeshWorkspace, exact: bool = True):
        self.parts, self.exact = FixedMapParts(workspace), exact

    def fixed_map_part(self, movable: upm.Object, configuration_object: upm.Object,
                       carried: tuple[upm.Object, ...] = ()) -> int | None:
        """The part for the body: the movable with what it carries."""
        try:
            return self.parts.part(moving_body(movable, carried),
                                   configuration(configuration_object), self.exact)
        except ValueError:
            return None  # no usable geometry: the motion checks say so themselves

    def part_extent(self, movable: upm.Object,
                    configuration_object: upm.Object) -> tuple[float, ...] | None:
        """The box in metres of the part the movable is in at the configuration."""
        part = self.fixed_map_part(movable, configuration_object)
        return self.parts.extent(geometry(movable), part) if part else None
