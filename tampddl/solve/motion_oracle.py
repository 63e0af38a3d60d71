"""The meta-engine's motion checks: UP objects in, the motion layer's answers out.

Geometry comes from the UP problem itself (MovableObject footprint or mesh and motion model,
ConfigurationObject coordinates, the ConfigurationType's OccupancyMap), so a problem built
directly with UP's TAMP classes is solved the same way as one from our parser. A path with
several waypoints is planned segment by segment; the first segment that fails is explained.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import unified_planning.model as upm

from tampddl.diagnostics import DiagnosticSink
from tampddl.abstraction.geometry import configuration, geometry, moving_body
from tampddl.manifest.model import MapWorkspace, MeshWorkspace
from tampddl.manifest.rosmap import load_map_yaml
from tampddl.motion.answer import CACHE, MotionAnswerer
from tampddl.motion.cache import MotionCache
from tampddl.motion.explain import explain
from tampddl.motion.types import MotionQuery, Obstacle, Pose
from tampddl.solve.result import MotionOutcome
from tampddl.abstraction.refinements import GroundExplanation
from tampddl.abstraction.simulate import GroundMotion


class WorkspaceError(Exception):
    """The problem's map or geometry cannot be used for motion planning."""


@dataclass
class UpMotionOracle:
    problem: upm.Problem
    planner: str | None = None  # None: the motion layer's choice for the motion model
    refinement_mode: str = "all"
    seed: int = 0
    cache: MotionCache = field(default_factory=MotionCache)
    # the manifest's workspace when the problem came from our parser (3D needs its bounds)
    given_workspace: MapWorkspace | MeshWorkspace | None = None
    workspaces: dict[str, object] = field(default_factory=dict)
    proofs: bool = True  # disconnection proofs and path reuse (motion/answer.py)
    projection: bool = True  # 3D: proofs and routes on the 2D projection (with proofs)
    answerers: dict[int, MotionAnswerer] = field(default_factory=dict)

    def check(self, motion: GroundMotion, time_limit: float) -> MotionOutcome:
        obstacles = tuple(Obstacle(o.name, geometry(o), configuration(c))
                          for o, c in motion.obstacles)
        query = MotionQuery(motion.movable.name, moving_body(motion.movable, motion.carried),
                            configuration(motion.start),
                            tuple(configuration(w) for w in motion.waypoints), obstacles)
        answer = self.answerer(motion.start).answer(query, time_limit)
        result, cached = answer.result, answer.how == CACHE
        if result.solved:
            return MotionOutcome(list(result.path), None, answer.seconds, cached, answer.how)
        return MotionOutcome(None, self.explanation(motion, query, result), answer.seconds,
                             cached, answer.how)

    def fixed_map_part(self, movable: upm.Object, configuration_object: upm.Object,
                       carried: tuple[upm.Object, ...] = ()) -> int | None:
        """The part of the fixed map's free space `movable` (with what it `carried`) is in at
        the configuration: 0 when it collides there, a component otherwise; None when
        nothing is proven (or the proofs are off). Collisions are checked exactly: the
        searches build the same tables (lint asks `abstraction.geometry.MapParts`, by the
        proofs' disc). See `MotionAnswerer.fixed_map_part`."""
        if not self.proofs:
            return None
        try:
            return self.answerer(configuration_object).fixed_map_part(
                moving_body(movable, carried), configuration(configuration_object))
        except (WorkspaceError, ValueError):
            return None  # no usable geometry: the motion checks say so themselves

    def part_extent(self, movable: upm.Object,
                    configuration_object: upm.Object) -> tuple[float, ...] | None:
        """The box in metres of the part the movable is in at the configuration."""
        part = self.fixed_map_part(movable, configuration_object)
        if not part:
            return None
        return self.answerer(configuration_object).parts.extent(geometry(movable), part)

    def answerer(self, configuration_object: upm.Object) -> MotionAnswerer:
        """One answerer per workspace, all sharing the run's motion cache."""
        workspace = self.workspace(configuration_object)
        found = self.answerers.get(id(workspace))
        if found is None:
            found = self.answerers[id(workspace)] = MotionAnswerer(
                workspace, self.planner, self.seed, self.proofs, self.cache,
                projection=self.projection)
        return found

    def explanation(self, motion: GroundMotion, query: MotionQuery,
                    result) -> GroundExplanation:
        """The motion layer's σ and ω as UP objects; the failed target is always in σ."""
        candidates = {o.name: o for o in self.problem.all_objects
                      if o.type == motion.start.type}
        poses = {name: configuration(o) for name, o in candidates.items()}
        found = explain(result, query, poses, self.refinement_mode)
        segment = result.failed_segment or 0
        target = motion.waypoints[segment]
        sigma = frozenset(candidates[n] for n in found.sigma if n in candidates) | {target}
        blocking = {o.name: (o, c) for o, c in motion.obstacles}
        omega = frozenset(blocking[n] for n in found.omega if n in blocking)
        starts = None
        if found.starts is not None:
            origin = (motion.start, *motion.waypoints)[segment]
            starts = frozenset(candidates[n] for n in found.starts if n in candidates) | {origin}
        return GroundExplanation(motion.movable, motion.start, motion.waypoints[:segment],
                                 sigma, omega, starts, frozenset(motion.carried))

    def workspace(self, configuration_object: upm.Object):
        """The map of a configuration's type, loaded once."""
        if self.given_workspace is not None:
            return self.given_workspace
        occupancy = configuration_object.type.occupancy_map
        source = Path(occupancy.filename)
        if source.suffix.lower() in (".yaml", ".yml"):
            if str(source) not in self.workspaces:
                self.workspaces[str(source)] = load_ros_map(source)
            return self.workspaces[str(source)]
        raise WorkspaceError(f"{source}: only ROS map YAML workspaces are supported here")


def load_ros_map(source: Path) -> MapWorkspace:
    sink = DiagnosticSink()
    metadata, grid = load_map_yaml(source, sink)
    if grid is None or sink.has_errors:
        raise WorkspaceError("; ".join(d.message for d in sink.items) or f"{source}: no map")
    return MapWorkspace(source, metadata, grid)
