"""Load a map manifest: YAML with positions, schema check, ROS map / mesh workspace, model.

``load_manifest`` never raises on bad input: every problem becomes a diagnostic (M001-M004,
M009-M011; M017-M018 from `physical.py`) in the sink, and the function returns None only
when nothing is usable.
"""

from __future__ import annotations

import difflib
import importlib
import json
import math
from functools import lru_cache
from importlib import resources
from pathlib import Path
from typing import Any, Iterator

from tampddl.diagnostics import DiagnosticSink, Note, Span, clip
from tampddl.manifest.meshes import read_mesh
from tampddl.manifest.model import (
    MOTION_MODELS,
    Bounds3,
    Footprint,
    Geometry,
    Manifest,
    MapWorkspace,
    MeshWorkspace,
    MotionSpec,
    Region,
    Workspace,
)
from tampddl.manifest.physical import check_physical
from tampddl.manifest.rosmap import (
    MAX_COORDINATE,
    ROS_KEYS,
    load_map_yaml,
    load_occupancy_grid,
    parse_map_metadata,
)
from tampddl.manifest.schema_validator import SchemaValidator, ValidationError
from tampddl.manifest.yaml_nodes import (
    NodePath,
    YamlDocument,
    format_path,
    read_yaml_file,
    where_in,
)
from tampddl.sources import MISSING, InputRefused, check_input_file, unreadable

QUATERNION_TOLERANCE = 1e-3


# -- schema --------------------------------------------------------------------------------


@lru_cache(maxsize=1)
def manifest_schema() -> dict[str, Any]:
    """The JSON Schema of the manifest (``schemas/manifest.schema.json``)."""
    text = resources.files("tampddl.schemas").joinpath("manifest.schema.json").read_text("utf-8")
    return json.loads(text)


@lru_cache(maxsize=1)
def _validator() -> SchemaValidator:
    return SchemaValidator(manifest_schema())


def check_schema(document: YamlDocument, sink: DiagnosticSink) -> None:
    """Report every schema violation (not just the first) as M002 at its YAML node."""
    seen: set[tuple[Span | None, str]] = set()
    for error in _validator().iter_errors(document.value):
        for span, message, notes in _describe(error, document):
            # if/then/else branches can repeat a top-level check (e.g. "expected a mapping").
            if (span, message) not in seen:
                seen.add((span, message))
                sink.add(document.file, span, "M002", message, notes=notes)


_TYPE_NAMES = {
    "object": "a mapping",
    "array": "a list",
    "number": "a number",
    "integer": "an integer",
    "string": "a string",
    "boolean": "true or false",
    "null": "null",
}

Described = tuple[Span | None, str, tuple[Note, ...]]


def _describe(error: ValidationError, document: YamlDocument) -> Iterator[Described]:
    path: NodePath = tuple(error.absolute_path)
    where = format_path(path)
    instance = error.instance
    span = _mapping_span(document, path) if isinstance(instance, dict) else document.span_of(path)
    if error.validator == "additionalProperties" and isinstance(instance, dict):
        yield from _unknown_keys(error, document, path)
        return
    custom = _custom_message(error)
    if error.validator == "required" and isinstance(instance, dict):
        for key in error.validator_value:
            if key not in instance:
                yield span, custom or f"missing required key '{key}' {where_in(path)}", ()
        return
    if custom:
        yield span, f"{where}: {custom}", ()
        return
    yield span, _standard_message(error, where), ()


def _unknown_keys(
    error: ValidationError, document: YamlDocument, path: NodePath
) -> Iterator[Described]:
    expected = list(error.schema.get("properties", {}))
    for key in error.instance:
        if key in expected:
            continue
        message = f"unknown key '{key}' {where_in(path)} (expected one of: {', '.join(expected)})"
        close = difflib.get_close_matches(str(key), expected, n=1)
        notes = (Note(f"did you mean '{close[0]}'?"),) if close else ()
        yield document.key_span_of(path + (key,)), message, notes


def _custom_message(error: ValidationError) -> str | None:
    """The schema's ``errorMessage`` for this keyword (ajv-errors style), if any."""
    custom = error.schema.get("errorMessage") if isinstance(error.schema, dict) else None
    if isinstance(custom, dict):
        custom = custom.get(error.validator)
    return custom if isinstance(custom, str) else None


def _standard_message(error: ValidationError, where: str) -> str:
    value, got = error.validator_value, _describe_value(error.instance)
    if error.validator == "type":
        names = [value] if isinstance(value, str) else list(value)
        expected = " or ".join(_TYPE_NAMES.get(n, n) for n in names)
        return f"expected {expected} at {where}, got {got}"
    if error.validator == "const":
        return f"expected {json.dumps(value)} at {where}, got {got}"
    if error.validator == "enum":
        return f"expected one of: {', '.join(map(str, value))} at {where}, got {got}"
    if error.validator == "minItems":
        return f"expected at least {value} items at {where}, got {len(error.instance)}"
    if error.validator == "maxItems":
        return f"expected at most {value} items at {where}, got {len(error.instance)}"
    if error.validator in ("exclusiveMinimum", "minimum"):
        relation = "greater than" if error.validator == "exclusiveMinimum" else "at least"
        return f"expected a number {relation} {value} at {where}, got {got}"
    if error.validator == "minLength":
        return f"expected a non-empty string at {where}"
    return f"{error.message} (at {where})"


def _describe_value(value: Any) -> str:
    if value is None:
        return "nothing (null)"
    if isinstance(value, bool):
        return str(value).lower()
    if isinstance(value, (int, float)):
        return f"the number {value}"
    if isinstance(value, str):
        return f"the string {clip(value, 60)!r}"
    if isinstance(value, list):
        return "a list"
    if isinstance(value, dict):
        return "a mapping"
    return f"a {type(value).__name__}"


def _mapping_span(document: YamlDocument, path: NodePath) -> Span | None:
    """Errors about a whole mapping point at the key that introduces it, not at every line."""
    if path:
        return document.key_span_of(path)
    root = document.spans.get(())
    return Span.point(root.line, root.column) if root else Span.point(1, 1)


# -- loading -------------------------------------------------------------------------------


def load_manifest(
    path: Path,
    sink: DiagnosticSink,
    referenced_from: tuple[str, Span | None] | None = None,
) -> Manifest | None:
    """Load the manifest at ``path``, reporting every problem to ``sink``.

    ``referenced_from`` is the (file, span) of the problem's ``(:map "...")``, where a missing
    manifest is reported. Returns None when the file is missing, not YAML, or not a mapping;
    otherwise a Manifest holding everything that was usable, with ``ok`` False if any error
    was reported on the way.
    """
    path = Path(path)
    errors_before = _error_count(sink)
    document = read_yaml_file(path, sink, referenced_from, what="map manifest")
    if document is None:
        return None
    if document.value is None:
        sink.add(document.file, Span.point(1, 1), "M002", "the map manifest is empty")
        return None
    check_schema(document, sink)
    if not isinstance(document.value, dict):
        return None
    manifest = _Builder(document, path, sink).build()
    check_physical(manifest, sink)
    manifest.ok = _error_count(sink) == errors_before
    return manifest


def _error_count(sink: DiagnosticSink) -> int:
    return sum(1 for d in sink.items if d.is_error)


class _Builder:
    """Builds the model from a schema-checked document, skipping entries of the wrong shape.

    The schema has already reported those, so the builder only reports what the schema cannot
    see: files, images, meshes, map values, quaternions.
    """

    def __init__(self, document: YamlDocument, path: Path, sink: DiagnosticSink) -> None:
        self.document = document
        self.root: dict[str, Any] = document.value
        self.path = path
        self.base = path.parent
        self.sink = sink
        self.meshes: dict[Path, bool] = {}  # a mesh shared by many objects is checked once

    def build(self) -> Manifest:
        version = self.root.get("version")
        return Manifest(
            file=self.path,
            version=version if isinstance(version, int) and not isinstance(version, bool) else 0,
            workspace=self.workspace(),
            types=self.geometries("types"),
            objects=self.geometries("objects"),
            configurations=self.configurations(),
            regions=self.regions(),
            spans=self.document.spans,
            key_spans=self.document.key_spans,
        )

    # -- workspace ----------------------------------------------------------------------

    def workspace(self) -> Workspace | None:
        workspace = self.root.get("workspace")
        if not isinstance(workspace, dict):
            return None
        if "map" in workspace:
            return self.map_file_workspace(workspace["map"])
        if "mesh" in workspace:
            return self.mesh_workspace(workspace)
        if any(key in workspace for key in ROS_KEYS):
            return self.inline_map_workspace()
        return None

    def map_file_workspace(self, name: Any) -> MapWorkspace | None:
        if not isinstance(name, str) or not name:
            return None
        map_file = self.base / name
        here = (self.document.file, self.document.span_of(("workspace", "map")))
        metadata, grid = load_map_yaml(map_file, self.sink, referenced_from=here)
        return MapWorkspace(map_file, metadata, grid)

    def inline_map_workspace(self) -> MapWorkspace:
        # Inline ROS keys: the image is relative to the manifest, as a map YAML's is to itself.
        meta = parse_map_metadata(self.document, ("workspace",), self.base, self.sink, False)
        if meta is None:
            return MapWorkspace(None, None, None)
        image_span = self.document.span_of(("workspace", "image"))
        grid = load_occupancy_grid(meta, self.document.file, image_span, self.sink)
        return MapWorkspace(None, meta, grid)

    def mesh_workspace(self, workspace: dict[str, Any]) -> MeshWorkspace | None:
        mesh = workspace["mesh"]
        bounds = _bounds(workspace.get("bounds"))
        if not isinstance(mesh, str) or not mesh or bounds is None:
            return None
        (x0, y0, z0), (x1, y1, z1) = bounds
        if not all(abs(v) <= MAX_COORDINATE for v in (x0, y0, z0, x1, y1, z1)):
            self.sink.add(
                self.document.file,
                self.document.span_of(("workspace", "bounds")),
                "M009",
                f"workspace bounds must be finite numbers within {MAX_COORDINATE:g} m of "
                "the frame's zero",
            )
        elif not (x0 < x1 and y0 < y1 and z0 < z1):
            self.sink.add(
                self.document.file,
                self.document.span_of(("workspace", "bounds")),
                "M009",
                "workspace bounds must have each minimum below its maximum",
            )
        path = self.base / mesh
        span = self.document.span_of(("workspace", "mesh"))
        loaded = _checked_mesh(path, self.document.file, span, self.sink)
        return MeshWorkspace(path, bounds, loaded)

    # -- geometry -----------------------------------------------------------------------

    def geometries(self, section: str) -> dict[str, Geometry]:
        entries = self.root.get(section)
        if not isinstance(entries, dict):
            return {}
        return {
            name: self.geometry(entry, (section, name))
            for name, entry in entries.items()
            if isinstance(entry, dict)
        }

    def geometry(self, entry: dict[str, Any], path: NodePath) -> Geometry:
        return Geometry(
            footprint=_footprint(entry.get("footprint")),
            mesh=self.object_mesh(entry.get("mesh"), path + ("mesh",)),
            motion=_motion(entry.get("motion")),
            grasp=_grasp(entry.get("grasp")),
        )

    def object_mesh(self, name: Any, path: NodePath) -> Path | None:
        if not isinstance(name, str) or not name:
            return None
        mesh = self.base / name
        if mesh not in self.meshes:
            span = self.document.span_of(path)
            loaded = _checked_mesh(mesh, self.document.file, span, self.sink)
            self.meshes[mesh] = loaded is not False
        return mesh

    # -- configurations -----------------------------------------------------------------

    def configurations(self) -> dict[str, tuple[float, ...]]:
        entries = self.root.get("configurations")
        if not isinstance(entries, dict):
            return {}
        result: dict[str, tuple[float, ...]] = {}
        for name, value in entries.items():
            coordinates = self.coordinates(value, ("configurations", name))
            if coordinates is not None:
                result[name] = coordinates
        return result

    def coordinates(self, value: Any, path: NodePath) -> tuple[float, ...] | None:
        """A list of numbers, of any length: the schema reported lengths other than 3 and 7,
        and keeping the entry lets the checker know the configuration is there."""
        if not isinstance(value, list) or not all(map(_is_number, value)):
            return None
        if not all(math.isfinite(v) for v in value):
            self.sink.add(
                self.document.file,
                self.document.span_of(path),
                "M002",
                f"expected finite numbers at {format_path(path)}",
            )
            return None
        coordinates = tuple(float(v) for v in value)
        if len(coordinates) == 7:
            self.check_quaternion(coordinates[3:], path)
        return coordinates

    # -- regions ------------------------------------------------------------------------

    def regions(self) -> dict[str, Region]:
        entries = self.root.get("regions")
        if not isinstance(entries, dict):
            return {}
        result: dict[str, Region] = {}
        for name, value in entries.items():
            region = _region(name, value)
            if region is not None and self.region_ranges_ok(region):
                result[region.name] = region
        return result

    def region_ranges_ok(self, region: Region) -> bool:
        """The schema cannot compare numbers: a box, yaw or z range must not be reversed."""
        entry = self.root["regions"][region.name]
        area_key = "polygon" if "polygon" in entry else "box"
        ranges = [("yaw", region.yaw), ("z", region.z)]
        if area_key == "box":
            ranges += [("box", (region.area[0][i], region.area[2][i])) for i in (0, 1)]
        numbers = [v for point in region.area for v in point] + \
            [v for _, bounds in ranges if bounds is not None for v in bounds]
        problem = None
        if not all(math.isfinite(v) for v in numbers):
            problem = (area_key, "expected finite numbers")
        for key, bounds in ranges:
            if problem is None and bounds is not None and bounds[0] > bounds[1]:
                problem = (key, "the low end is above the high end")
        if problem is not None:
            path = ("regions", region.name, problem[0])
            self.sink.add(self.document.file, self.document.span_of(path), "M002",
                          f"{format_path(path)}: {problem[1]}")
            return False
        if region.orientation is not None:
            self.check_quaternion(region.orientation, ("regions", region.name, "orientation"),
                                  first_index=0)
        return True

    def check_quaternion(self, quaternion: tuple[float, ...], path: NodePath,
                         first_index: int = 3) -> None:
        norm = math.sqrt(sum(q * q for q in quaternion))
        if abs(norm - 1.0) <= QUATERNION_TOLERANCE:
            return
        first = self.document.spans.get(path + (first_index,))
        last = self.document.spans.get(path + (first_index + 3,))
        span = (
            Span(first.line, first.column, last.end_line, last.end_column)
            if first and last
            else self.document.span_of(path)
        )
        self.sink.add(
            self.document.file,
            span,
            "M011",
            f"quaternion (qx, qy, qz, qw) of {format_path(path)} has length {norm:.6g}, not 1",
        )


def _region(name: str, value: Any) -> Region | None:
    """A region from its schema-checked entry; None when the schema reported it."""
    if not isinstance(value, dict):
        return None
    area = _area(value)
    kind, movable = value.get("type"), value.get("for")
    if area is None or not isinstance(kind, str) or not isinstance(movable, str):
        return None
    count, seed = value.get("count", 1), value.get("seed", 0)
    if not _is_whole(count) or count < 1 or not _is_whole(seed):
        return None
    orientation = _point(value.get("orientation"), 4)
    predicate = value.get("predicate")
    return Region(str(name), kind, movable, area, int(count), int(seed),
                  _range(value.get("yaw", 0)) or (0.0, 0.0), _range(value.get("z")),
                  orientation,  # type: ignore[arg-type]
                  predicate if isinstance(predicate, str) else None)


def _area(value: dict[str, Any]) -> tuple[tuple[float, float], ...] | None:
    """A box's four corners, counter-clockwise from its low corner, or the polygon."""
    if "polygon" in value:
        return _footprint(value["polygon"])
    box = value.get("box")
    if not isinstance(box, list) or len(box) != 2:
        return None
    low, high = _point(box[0], 2), _point(box[1], 2)
    if low is None or high is None:
        return None
    return ((low[0], low[1]), (high[0], low[1]), (high[0], high[1]), (low[0], high[1]))


def _range(value: Any) -> tuple[float, float] | None:
    """A number v as (v, v), or [low, high]."""
    if _is_number(value):
        return float(value), float(value)
    pair = _point(value, 2)
    return (pair[0], pair[1]) if pair is not None else None


def _is_whole(value: Any) -> bool:
    return isinstance(value, int) and not isinstance(value, bool)


def _checked_mesh(path: Path, file: str, span: Span | None, sink: DiagnosticSink) -> Any:
    """The mesh at ``path`` read by `read_mesh`, with M003 if the file is missing and M010
    if trimesh is installed and cannot load it.

    Returns the trimesh object, None when trimesh is not installed, or False after an error
    (X001 or X003 when the path is not a regular file of a readable size).
    """
    try:
        check_input_file(path)  # trimesh opens the file itself (and any it names)
    except (*MISSING, InputRefused) as error:
        sink.add(file, span, *unreadable(error, "mesh", path))
        return False
    try:
        importlib.import_module("trimesh")
    except ImportError:
        return None  # without trimesh the path is all we can check
    try:
        mesh = read_mesh(path)
    except Exception as error:  # loaders raise anything from ValueError to KeyError
        sink.add(file, span, "M010", f"cannot read mesh '{path}': {error}")
        return False
    if getattr(mesh, "is_empty", False):
        sink.add(file, span, "M010", f"mesh '{path}' has no geometry")
        return False
    return mesh


def _is_number(value: Any) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def _point(value: Any, size: int) -> tuple[float, ...] | None:
    if isinstance(value, list) and len(value) == size and all(map(_is_number, value)):
        return tuple(float(v) for v in value)
    return None


def _grasp(value: Any) -> tuple[float, ...] | None:
    if isinstance(value, list) and len(value) in (3, 7):
        return _point(value, len(value))
    return None


def _footprint(value: Any) -> Footprint | None:
    if not isinstance(value, list) or len(value) < 3:
        return None
    points = [_point(p, 2) for p in value]
    if any(p is None for p in points):
        return None
    return tuple((p[0], p[1]) for p in points if p is not None)


def _bounds(value: Any) -> Bounds3 | None:
    if not isinstance(value, list) or len(value) != 2:
        return None
    low, high = _point(value[0], 3), _point(value[1], 3)
    if low is None or high is None:
        return None
    return (low[0], low[1], low[2]), (high[0], high[1], high[2])


def _motion(value: Any) -> MotionSpec | None:
    if not isinstance(value, dict) or value.get("model") not in MOTION_MODELS:
        return None
    radius, speed, turn = (_positive(value.get(k)) for k in
                           ("turning_radius", "max_speed", "max_turn_rate"))
    return MotionSpec(str(value["model"]), radius, speed, turn)


def _positive(value: Any) -> float | None:
    return float(value) if _is_number(value) and value > 0 else None
