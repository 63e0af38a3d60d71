"""Bind a problem to its map manifest: every movable has geometry, every configuration has
coordinates of the right size, no manifest entry names an unknown object, and a warning
for each configuration whose footprint overlaps fixed obstacles or leaves the map.

A manifest's regions add configuration objects: the binder checks what each region names
and asks ``draw`` (the motion layer's sampler, passed in by the front end, as this layer
sits below it) for their coordinates."""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from pathlib import Path

from tampddl.check import task as t
from tampddl.check.resolve import term_type
from tampddl.check.types import TypeHierarchy
from tampddl.diagnostics import DiagnosticSink, Note
from tampddl.manifest import Manifest, load_manifest
from tampddl.manifest.grasps import holds_on
from tampddl.manifest.model import Geometry, MapWorkspace, MeshWorkspace, Region, Workspace
from tampddl.syntax import ast

SE2_SIZE, SE3_SIZE = 3, 7

# (workspace, the shapes a draw must fit, region, count) → the poses drawn, maybe fewer
Sampler = Callable[[Workspace, Sequence[Geometry], Region, int], list[tuple[float, ...]]]


def bind_manifest(task: t.Task, problem: ast.Problem, sink: DiagnosticSink,
                  draw: Sampler | None = None) -> None:
    """Bind the problem's manifest; without ``draw`` its regions add no objects."""
    manifest = load_manifest(Path(task.map_file), sink,
                             referenced_from=(problem.file, problem.map.span))
    if manifest is None:
        return
    task.manifest = manifest
    Binder(task, manifest, sink, draw).run()


class Binder:
    def __init__(self, task: t.Task, manifest: Manifest, sink: DiagnosticSink,
                 draw: Sampler | None = None):
        self.task = task
        self.manifest = manifest
        self.sink = sink
        self.draw = draw
        self.hierarchy = TypeHierarchy(task.types)
        self.objects = task.all_objects

    def at_object(self, decl: t.ObjectDecl, code: str, message: str) -> None:
        file = self.task.problem_file if not decl.constant else self.task.domain_file
        note = Note(f"map manifest: {self.manifest.file}")
        self.sink.add(file, decl.span, code, message, notes=(note,))

    def at_manifest(self, path: tuple, code: str, message: str, key: bool = True) -> None:
        span = self.manifest.key_span_of(*path) if key else self.manifest.span_of(*path)
        self.sink.add(str(self.manifest.file), span, code, message)

    def run(self) -> None:
        self.unknown_entries()
        if self.draw is not None:  # a region's checks run; its draws wait for sound numbers
            for region in self.manifest.regions.values():
                self.region(region)
        moving, carried = self.moving_types(), self.carried_types()
        for decl in self.objects.values():
            if self.hierarchy.is_movable(decl.type):
                self.movable(decl, moving)
                self.grasp(decl, carried)
            elif self.hierarchy.is_configuration(decl.type):
                self.configuration(decl)
        if isinstance(self.manifest.workspace, MapWorkspace):
            self.geometry_warnings()

    # ------------------------------------------------------------ names

    def unknown_entries(self) -> None:
        for name in self.manifest.types:
            if name not in self.task.types:
                self.at_manifest(("types", name), "M005", f"`{name}` is not a type of the "
                                 "domain")
        for name in self.manifest.objects:
            decl = self.objects.get(name)
            if decl is None:
                self.at_manifest(("objects", name), "M005", f"`{name}` is not an object of "
                                 "the problem")
            elif not self.hierarchy.is_movable(decl.type):
                self.at_manifest(("objects", name), "M005", f"`{name}` is not a movable, "
                                 "so it has no geometry")
        for name in self.manifest.configurations:
            decl = self.objects.get(name)
            if decl is None:
                self.at_manifest(("configurations", name), "M005",
                                 f"`{name}` is not an object of the problem")
            elif not self.hierarchy.is_configuration(decl.type):
                self.at_manifest(("configurations", name), "M005",
                                 f"`{name}` is not a configuration object")

    # ------------------------------------------------------------ movables

    def moving_types(self) -> list[tuple[t.TypeExpr, str]]:
        """(type of the first argument, action) of every path: the objects of those types
        are moved by the motion planner, so they need a motion model."""
        return [(term_type(constraint.movable), action.name)
                for action in self.task.actions.values() for constraint in action.motion]

    def carried_types(self) -> list[tuple[t.TypeExpr, str]]:
        """(type of a carried term, action) of every path's `:carry`."""
        return [(term_type(term), action.name) for action in self.task.actions.values()
                for constraint in action.motion for term in constraint.carried]

    def grasp(self, decl: t.ObjectDecl, carried: list[tuple[t.TypeExpr, str]]) -> None:
        """A movable that a path can carry needs its grasp, sized for the workspace (M015);
        carrying is decided in 2D only."""
        actions = sorted({name for kind, name in carried if self.hierarchy.fits(decl.type, kind)})
        geometry = self.manifest.geometry_for(decl.name, self.type_chain(decl))
        if not actions or geometry is None or not geometry.has_shape:
            return  # not carried, or M006 already
        paths = ", ".join(f"`{a}`" for a in actions)
        if isinstance(self.manifest.workspace, MeshWorkspace):
            self.at_object(decl, "M015", f"movable `{decl.name}` is carried by the `path` of "
                           f"{paths}; carrying is supported on 2D maps only, not in a 3D "
                           "mesh workspace")
        elif geometry.grasp is None:
            self.at_object(decl, "M015", f"movable `{decl.name}` is carried by the `path` of "
                           f"{paths} (`:carry`), so it needs its `grasp`, its pose in the "
                           "carrier's frame: add e.g. `grasp: [0.6, 0, 0]` under "
                           f"`objects: {decl.name}:` or its type in the map manifest")
        elif len(geometry.grasp) != SE2_SIZE:
            self.at_object(decl, "M015", f"movable `{decl.name}` has a 3D grasp of "
                           f"{len(geometry.grasp)} numbers; a 2D map needs [dx, dy, dyaw]")
        else:
            self.grasp_holds_on(decl, geometry)

    def grasp_holds_on(self, decl: t.ObjectDecl, geometry: Geometry) -> None:
        """Each carrier that may carry `decl` must touch it at its grasp (M015)."""
        if geometry.footprint is None or not self.manifest.ok:
            return  # shapely cannot place what the manifest's errors name
        for carrier in sorted(self.carriers_of(decl), key=lambda d: d.name):
            own = self.manifest.geometry_for(carrier.name, self.type_chain(carrier))
            if own is not None and own.footprint is not None and \
                    not holds_on(own.footprint, geometry.footprint, geometry.grasp):
                self.at_object(decl, "M015", f"at its grasp, `{decl.name}` does not touch "
                               f"`{carrier.name}`, which may carry it: the body that moves "
                               "must be one piece; move the grasp closer")
                return

    def carriers_of(self, decl: t.ObjectDecl) -> set[t.ObjectDecl]:
        """The movables whose paths may carry `decl` (a path's movable, a carried term)."""
        kinds = [term_type(c.movable) for action in self.task.actions.values()
                 for c in action.motion for term in c.carried
                 if self.hierarchy.fits(decl.type, term_type(term))]
        return {other for other in self.objects.values() if other.name != decl.name
                and any(self.hierarchy.fits(other.type, kind) for kind in kinds)}

    def movable(self, decl: t.ObjectDecl, moving: list[tuple[t.TypeExpr, str]]) -> None:
        geometry = self.manifest.geometry_for(decl.name, self.type_chain(decl))
        if geometry is None or not geometry.has_shape:
            self.at_object(decl, "M006", f"movable `{decl.name}` has no footprint or mesh in "
                           "the map manifest (under `objects` or `types`)")
            return
        actions = sorted({name for kind, name in moving if self.hierarchy.fits(decl.type, kind)})
        if geometry.motion is None and actions:
            where = f"`types: {decl.type[0]}:`" if len(decl.type) == 1 else "its type"
            self.at_object(decl, "M006", f"movable `{decl.name}` is moved by the `path` of "
                           f"{', '.join(f'`{a}`' for a in actions)} (its first argument), so "
                           "the motion planner needs its `motion` model: add e.g. `motion: "
                           "{model: se2}` (or reeds-shepp/dubins with `turning_radius`) under "
                           f"`objects: {decl.name}:` or {where} in the map manifest")
        self.speed_limit(decl, geometry)

    def timed_moving_types(self) -> list[tuple[t.TypeExpr, str]]:
        """(movable's type, action) of every path of a durative action whose duration is
        `(motion-time)`: its time comes from the movable's speed limit."""
        return [(term_type(constraint.movable), action.name)
                for action in self.task.actions.values()
                if isinstance(action, t.DurativeAction) and action.motion_time_bound
                for constraint in action.motion]

    def speed_limit(self, decl: t.ObjectDecl, geometry: Geometry) -> None:
        actions = sorted({name for kind, name in self.timed_moving_types()
                          if self.hierarchy.fits(decl.type, kind)})
        if actions and geometry.motion is not None and geometry.motion.max_speed is None:
            self.at_object(decl, "M016", f"movable `{decl.name}` moves in "
                           f"{', '.join(f'`{a}`' for a in actions)}, whose duration is "
                           "`(motion-time)`, so it needs a top speed: add e.g. `max_speed: 0.5` "
                           f"(m/s) to its `motion` under `objects: {decl.name}:` or its type")

    def type_chain(self, decl: t.ObjectDecl) -> list[str]:
        return self.hierarchy.most_specific_first(decl.type[0])

    # ------------------------------------------------------------ configurations

    def expected_size(self) -> int | None:
        workspace = self.manifest.workspace
        if isinstance(workspace, MapWorkspace):
            return SE2_SIZE
        if isinstance(workspace, MeshWorkspace):
            return SE3_SIZE
        return None

    def configuration(self, decl: t.ObjectDecl) -> None:
        values = self.manifest.configurations.get(decl.name)
        if values is None:
            self.at_object(decl, "M007", f"configuration `{decl.name}` has no coordinates in "
                           "the map manifest's `configurations`")
            return
        size = self.expected_size()
        if size is not None and len(values) != size and len(values) in (SE2_SIZE, SE3_SIZE):
            kind = "(x, y, yaw) for a 2D map" if size == SE2_SIZE else \
                "(x, y, z, qx, qy, qz, qw) for a 3D mesh"
            self.at_manifest(("configurations", decl.name), "M008",
                             f"`{decl.name}` has {len(values)} coordinates; expected {size}, "
                             f"{kind}", key=False)

    # ------------------------------------------------------------ regions

    def region(self, region: Region) -> None:
        """Check what the region names, draw it, add its draws as objects."""
        shapes = self.region_shapes(region)
        predicate = self.region_predicate(region)
        if shapes is None or predicate is False or not self.region_fits_type(region) \
                or not self.region_fits_workspace(region):
            return
        if not self.manifest.ok:
            return  # the sampler would meet the numbers reported (NaN, 1e308, no area)
        try:
            poses = self.draw(self.manifest.workspace, shapes, region, region.count)
        except ValueError:  # a shape or the workspace did not load: reported already
            return
        if len(poses) < region.count:
            self.at_manifest(("regions", region.name), "M013",
                             f"region `{region.name}` gave {len(poses)} collision-free "
                             f"configurations of the {region.count} asked for `{region.movable}`")
        for index, pose in enumerate(poses):
            self.add_draw(region, region.draw_name(index), pose, predicate)

    def region_error(self, region: Region, key: str, message: str) -> None:
        self.at_manifest(("regions", region.name, key), "M014", message, key=False)

    def region_fits_type(self, region: Region) -> bool:
        kind = region.type
        if kind not in self.task.types or not self.hierarchy.is_configuration((kind,)) \
                or kind == t.CONFIGURATION:
            self.region_error(region, "type", f"`{kind}` is not a configuration type of the "
                              f"domain, so region `{region.name}` cannot draw objects of it")
            return False
        return True

    def region_shapes(self, region: Region) -> list[Geometry] | None:
        """The shapes of the region's movable (an object, or each object of a type)."""
        name = region.movable
        decl = self.objects.get(name)
        if decl is not None and self.hierarchy.is_movable(decl.type):
            movables = [decl]
        elif name in self.task.types and self.hierarchy.is_movable((name,)):
            movables = [d for d in self.objects.values() if self.hierarchy.fits(d.type, (name,))]
        else:
            self.region_error(region, "for", f"`{name}` is neither a movable object nor a "
                              "movable type")
            return None
        shapes = [self.manifest.geometry_for(d.name, self.type_chain(d)) for d in movables]
        distinct = {g for g in shapes if g is not None and g.has_shape}
        return list(distinct) if len(distinct) == len(shapes) else None  # else M006

    def region_predicate(self, region: Region) -> t.Predicate | None | bool:
        """The predicate its draws are marked with; None without one, False when wrong."""
        if region.predicate is None:
            return None
        predicate = self.task.predicates.get(region.predicate)
        if predicate is None or len(predicate.parameters) != 1 or \
                not self.hierarchy.fits((region.type,), predicate.parameters[0].type):
            self.region_error(region, "predicate", f"`{region.predicate}` is not a predicate "
                              f"of one `{region.type}` argument in the domain")
            return False
        return predicate

    def region_fits_workspace(self, region: Region) -> bool:
        workspace = self.manifest.workspace
        if isinstance(workspace, MapWorkspace):
            if workspace.grid is None:
                return False
            for key, value in (("z", region.z), ("orientation", region.orientation)):
                if value is not None:
                    self.region_error(region, key, f"`{key}` is for a 3D world; this "
                                      "workspace is a 2D map")
                    return False
            return True
        if isinstance(workspace, MeshWorkspace):
            if region.z is None:
                self.at_manifest(("regions", region.name), "M014", f"region `{region.name}` "
                                 "needs a height `z` (a number or [min, max]) in a 3D world")
                return False
            return True
        return False

    def add_draw(self, region: Region, name: str, pose: tuple[float, ...],
                 predicate: t.Predicate | None) -> None:
        written = self.objects.get(name)
        if written is not None:
            self.region_error(region, "type", f"region `{region.name}`'s draw `{name}` has "
                              "the name of a declared object; rename the region or the object")
            return
        decl = t.ObjectDecl(name, (region.type,), None, False)
        self.task.objects[name] = self.objects[name] = decl
        self.manifest.configurations[name] = pose
        self.manifest.drawn[name] = region.name
        if predicate is not None:
            self.task.init.append(t.InitValue(t.PredAtom(predicate, (decl.term,)), True))

    # ------------------------------------------------------------ geometry

    def geometry_warnings(self) -> None:
        """One G001/G002 per configuration, naming every movable it fits badly."""
        grid = self.manifest.workspace.grid
        if grid is None or not self.manifest.ok:
            return  # only sound numbers can be placed on the map
        found: dict[tuple[str, str], list[str]] = {}
        for conf_name, movable in self.placements():
            values = self.manifest.configurations.get(conf_name)
            geometry = self.manifest.geometry_for(movable.name, self.type_chain(movable))
            if values is None or len(values) != SE2_SIZE or geometry is None \
                    or geometry.footprint is None:
                continue
            polygon = place(geometry.footprint, values)
            if not all(grid.contains(x, y) for x, y in polygon):
                found.setdefault((conf_name, "G002"), []).append(movable.name)
            elif not grid.is_free_polygon(polygon):
                found.setdefault((conf_name, "G001"), []).append(movable.name)
        for (conf_name, code), movables in found.items():
            one, many = PLACEMENT_FINDINGS[code]
            what = one if len(movables) == 1 else many
            region = self.manifest.drawn.get(conf_name)
            entry = ("regions", region) if region else ("configurations", conf_name)
            self.at_manifest(entry, code, f"{name_list(movables)} at `{conf_name}` {what}")

    def placements(self) -> list[tuple[str, t.ObjectDecl]]:
        """(configuration, movable) pairs that can occur: a path or an obstacle places
        movables of that type at configurations of that type."""
        pairs: dict[tuple[str, str], None] = {}
        kinds = self.conf_movable_types()
        for conf in self.objects.values():
            if not self.hierarchy.is_configuration(conf.type):
                continue
            for conf_type, movable_type in kinds:
                if not self.hierarchy.fits(conf.type, conf_type):
                    continue
                for movable in self.objects.values():
                    if self.hierarchy.fits(movable.type, movable_type):
                        pairs[(conf.name, movable.name)] = None
        return [(c, self.objects[m]) for c, m in pairs]

    def conf_movable_types(self) -> set[tuple[t.TypeExpr, t.TypeExpr]]:
        """(configuration type, movable type) pairs that paths and their obstacles use."""
        kinds: set[tuple[t.TypeExpr, t.TypeExpr]] = set()
        for action in self.task.actions.values():
            for constraint in action.motion:
                kinds.add((term_type(constraint.start), term_type(constraint.movable)))
                for spec in constraint.obstacles:
                    kinds.add((term_type(spec.configuration), term_type(spec.movable)))
        return kinds


def place(footprint, pose: tuple[float, ...]) -> list[tuple[float, float]]:
    """The footprint polygon in world coordinates at pose (x, y, yaw)."""
    x, y, yaw = pose[:3]
    c, s = math.cos(yaw), math.sin(yaw)
    return [(x + c * px - s * py, y + s * px + c * py) for px, py in footprint]


PLACEMENT_FINDINGS = {"G001": ("overlaps fixed obstacles", "overlap fixed obstacles"),
                      "G002": ("reaches outside the map", "reach outside the map")}


def name_list(names: list[str], shown: int = 8) -> str:
    """`a`, `b` and `c`; past `shown` names, "and N more"."""
    quoted = [f"`{n}`" for n in names[:shown]]
    rest = len(names) - shown
    if rest > 0:
        return ", ".join(quoted) + f" and {rest} more"
    return quoted[0] if len(quoted) == 1 else ", ".join(quoted[:-1]) + " and " + quoted[-1]
