"""The map manifest: YAML positions, schema, ROS map_server semantics, diagnostics M001-M011."""

from __future__ import annotations

import json
import sys
import types
from pathlib import Path

import numpy as np
import pytest
from jsonschema import Draft202012Validator
from PIL import Image

from tampddl.codes import Severity
from tampddl.diagnostics import DiagnosticSink, Span
from tampddl.manifest import (
    Geometry,
    Manifest,
    MapWorkspace,
    MeshWorkspace,
    MotionSpec,
    OccupancyGrid,
    load_manifest,
    manifest_schema,
)
from tampddl.manifest.yaml_nodes import parse_yaml

# Verbatim from DESIGN.md ("the map manifest").
DESIGN_MANIFEST = """\
# doors-2.yaml — the map manifest; lengths in metres, angles in radians
version: 1
workspace:
  map: doors-2.map.yaml        # a ROS map_server YAML (image, resolution, origin, negate,
                               # occupied_thresh, free_thresh, mode), relative to this file;
                               # or the same keys inline; 3D: {mesh: FILE, bounds: [[..],[..]]}
types:                         # geometry shared by all objects of a type; objects may override
  door: {footprint: [[-0.5, -3], [0.5, -3], [0.5, 3], [-0.5, 3]]}
objects:
  r1:
    footprint: [[-1, -0.5], [1, -0.5], [1, 0.5], [-1, 0.5]]
    motion: {model: reeds-shepp, turning_radius: 2.0}   # reeds-shepp | dubins | se2 | se3
configurations:                # (x, y, yaw) in SE(2); (x, y, z, qx, qy, qz, qw) in SE(3)
  s:  [3, 26, -1.5708]
  g:  [36, 26, 1.5708]
  b0: [12.2, 15, -1.5708]
  b1: [22.2, 15, -1.5708]
  c0: [16.3, 15, 0]
  o0: [16.3, 21, 0]
  c1: [26.3, 15, 0]
  o1: [26.3, 21, 0]
"""

ROS_MAP = """\
image: {image}
resolution: {resolution}
origin: {origin}
negate: {negate}
occupied_thresh: {occupied}
free_thresh: {free}
mode: {mode}
"""

WHITE, BLACK = 255, 0
BLANK = [[WHITE, WHITE], [WHITE, WHITE]]  # the smallest map there is: 2 x 2 free cells

# The smallest mesh a mesh loader accepts: one triangle in ASCII STL.
TRIANGLE_STL = ("solid t\n facet normal 0 0 1\n  outer loop\n   vertex 0 0 0\n"
                "   vertex 1 0 0\n   vertex 0 1 0\n  endloop\n endfacet\nendsolid t\n")


def solid_stl(corners: list[tuple[int, int, int]], faces: list[tuple[int, int, int]]) -> str:
    """An ASCII STL of the given triangles (normals left to the reader)."""
    facets = "".join(" facet normal 0 0 0\n  outer loop\n" + "".join(
        f"   vertex {' '.join(map(str, corners[i]))}\n" for i in face) +
        "  endloop\n endfacet\n" for face in faces)
    return f"solid s\n{facets}endsolid s\n"


# a unit tetrahedron, closed: a movable's mesh needs a volume (M018)
TETRAHEDRON_STL = solid_stl([(0, 0, 0), (1, 0, 0), (0, 1, 0), (0, 0, 1)],
                            [(0, 2, 1), (0, 1, 3), (0, 3, 2), (1, 2, 3)])


# -- helpers -------------------------------------------------------------------------------


def write(path: Path, text: str) -> Path:
    path.write_text(text, encoding="utf-8")
    return path


def draw(path: Path, rows_top_down: list[list[int]] | np.ndarray, mode: str = "L") -> Path:
    """Save a small image; rows are listed top-down, as in the file."""
    Image.fromarray(np.array(rows_top_down, dtype=np.uint8), mode=mode).save(path)
    return path


def write_map(
    folder: Path,
    pixels: list[list[int]] | np.ndarray,
    name: str = "m",
    resolution: float = 1.0,
    origin: str = "[0.0, 0.0, 0.0]",
    negate: int = 0,
    occupied: float = 0.65,
    free: float = 0.196,
    mode: str = "trinary",
) -> Path:
    draw(folder / f"{name}.png", pixels)
    text = ROS_MAP.format(
        image=f"{name}.png",
        resolution=resolution,
        origin=origin,
        negate=negate,
        occupied=occupied,
        free=free,
        mode=mode,
    )
    return write(folder / f"{name}.map.yaml", text)


def manifest_with_map(tmp_path: Path, body: str = "", map_name: str = "m.map.yaml") -> Path:
    return write(tmp_path / "p.yaml", f"version: 1\nworkspace: {{map: {map_name}}}\n{body}")


def load(path: Path) -> tuple[Manifest | None, DiagnosticSink]:
    sink = DiagnosticSink()
    return load_manifest(path, sink), sink


def found(sink: DiagnosticSink) -> list[tuple[str, str, Span | None]]:
    """(file name, code, span) of every diagnostic, sorted."""
    return [(Path(d.file).name, d.code, d.span) for d in sink.sorted()]


def at(text: str, needle: str) -> Span:
    """The span of the first ``needle`` in ``text`` (one line), counted independently of YAML."""
    index = text.index(needle)
    line = text.count("\n", 0, index) + 1
    column = index - (text.rfind("\n", 0, index) + 1) + 1
    return Span(line, column, line, column + len(needle))


def grid_of(manifest: Manifest | None) -> OccupancyGrid:
    assert manifest is not None and isinstance(manifest.workspace, MapWorkspace)
    assert manifest.workspace.grid is not None
    return manifest.workspace.grid


def load_grid(tmp_path: Path, pixels: list[list[int]], **ros: object) -> OccupancyGrid:
    write_map(tmp_path, pixels, **ros)  # type: ignore[arg-type]
    manifest, sink = load(manifest_with_map(tmp_path))
    assert sink.items == []
    return grid_of(manifest)


# -- the DESIGN.md example -----------------------------------------------------------------


def doors_map(tmp_path: Path) -> None:
    """40 m x 30 m at 0.5 m/px: walls around the border and one inner wall at x in [20, 21)."""
    pixels = np.full((60, 80), WHITE, dtype=np.uint8)
    pixels[0, :] = pixels[-1, :] = pixels[:, 0] = pixels[:, -1] = BLACK
    pixels[40:, 40:42] = BLACK  # image rows 40..59 = world y in [0, 10)
    write_map(tmp_path, pixels, name="doors-2", resolution=0.5)


def test_design_example_parses(tmp_path: Path) -> None:
    doors_map(tmp_path)
    manifest, sink = load(write(tmp_path / "doors-2.yaml", DESIGN_MANIFEST))
    assert sink.items == []
    assert manifest is not None and manifest.ok and manifest.version == 1
    grid = grid_of(manifest)
    assert grid.bounds == ((0.0, 0.0), (40.0, 30.0))
    assert (grid.width_m, grid.height_m) == (40.0, 30.0)
    assert grid.is_free_point(3, 26) and grid.is_free_point(36, 26)
    assert not grid.is_free_point(0.2, 15) and not grid.is_free_point(20.5, 5)
    assert grid.is_free_point(20.5, 10.2)
    assert manifest.objects["r1"].motion == MotionSpec("reeds-shepp", 2.0)
    assert manifest.types["door"].footprint == ((-0.5, -3), (0.5, -3), (0.5, 3), (-0.5, 3))
    assert set(manifest.configurations) == {"s", "g", "b0", "b1", "c0", "o0", "c1", "o1"}
    assert manifest.configurations["b0"] == (12.2, 15.0, -1.5708)
    assert manifest.span_of("configurations", "g", 1) == Span(15, 12, 15, 14)
    assert manifest.key_span_of("objects", "r1") == Span(10, 3, 10, 5)


def test_design_example_geometry_merges_types(tmp_path: Path) -> None:
    doors_map(tmp_path)
    manifest, _ = load(write(tmp_path / "doors-2.yaml", DESIGN_MANIFEST))
    assert manifest is not None
    door = manifest.geometry_for("d0", ["door", "movable"])
    assert door == Geometry(footprint=manifest.types["door"].footprint)
    assert manifest.geometry_for("r1", ["robot", "movable"]) == manifest.objects["r1"]
    assert manifest.geometry_for("nobody", ["robot"]) is None


def test_geometry_for_overrides_field_by_field() -> None:
    square = ((0.0, 0.0), (1.0, 0.0), (1.0, 1.0))
    manifest = Manifest(
        Path("m.yaml"),
        1,
        None,
        types={
            "vehicle": Geometry(footprint=square, motion=MotionSpec("se2")),
            "car": Geometry(motion=MotionSpec("dubins", 3.0)),
        },
        objects={"c1": Geometry(mesh=Path("c1.stl")), "c2": Geometry()},
        configurations={},
    )
    # The most specific type's motion wins; the supertype's footprint is kept.
    assert manifest.geometry_for("c2", ["car", "vehicle"]) == Geometry(
        square, None, MotionSpec("dubins", 3.0)
    )
    # An object's mesh replaces the inherited footprint: the shape is one field.
    assert manifest.geometry_for("c1", ["car", "vehicle"]) == Geometry(
        None, Path("c1.stl"), MotionSpec("dubins", 3.0)
    )


def test_span_of_falls_back_to_nearest_ancestor(tmp_path: Path) -> None:
    doors_map(tmp_path)
    manifest, _ = load(write(tmp_path / "doors-2.yaml", DESIGN_MANIFEST))
    assert manifest is not None
    assert manifest.span_of("objects", "r1", "motion", "nope", 3) == manifest.span_of(
        "objects", "r1", "motion"
    )


# -- M001 ----------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "text, span",
    [
        ("version: 1\nworkspace: {map: m.yaml\nobjects: {}\n", Span.point(3, 8)),
        ("version: 1\nworkspace:\n\tmap: m.yaml\n", Span.point(3, 1)),
        ("version: 1\nworkspace: a: b\n", Span.point(2, 13)),
    ],
    ids=["unclosed-flow-mapping", "tab", "nested-colon"],
)
def test_yaml_syntax_error_is_m001_at_the_problem_mark(
    tmp_path: Path, text: str, span: Span
) -> None:
    manifest, sink = load(write(tmp_path / "p.yaml", text))
    assert manifest is None
    assert found(sink) == [("p.yaml", "M001", span)]


def test_invalid_utf8_is_m001(tmp_path: Path) -> None:
    (tmp_path / "p.yaml").write_bytes(b"version: 1\nworkspace: {map: \xff}\n")
    manifest, sink = load(tmp_path / "p.yaml")
    assert manifest is None
    assert found(sink) == [("p.yaml", "M001", Span.point(2, 18))]


def test_unsafe_tags_are_rejected_not_run(tmp_path: Path) -> None:
    text = "version: 1\nworkspace: !!python/object/apply:os.system ['true']\n"
    manifest, sink = load(write(tmp_path / "p.yaml", text))
    assert [d.code for d in sink.items][:1] == ["M001"]
    assert sink.items[0].span == at(text, "!!python/object/apply:os.system ['true']")


# -- M002 ----------------------------------------------------------------------------------


def test_unknown_key_points_at_the_key(tmp_path: Path) -> None:
    write_map(tmp_path, BLANK)
    body = "objects:\n  r1:\n    footprnt: [[0, 0], [1, 0], [0, 1]]\n"
    manifest, sink = load(manifest_with_map(tmp_path, body))
    assert found(sink) == [("p.yaml", "M002", Span(5, 5, 5, 13))]
    assert "footprnt" in sink.items[0].message and "footprint" in sink.items[0].message
    assert manifest is not None and not manifest.ok


def test_unknown_top_level_key(tmp_path: Path) -> None:
    write_map(tmp_path, BLANK)
    manifest, sink = load(manifest_with_map(tmp_path, "objcts: {}\n"))
    assert found(sink) == [("p.yaml", "M002", Span(3, 1, 3, 7))]


@pytest.mark.parametrize(
    "body, span",
    [
        ("configurations:\n  s: [1, two, 3]\n", Span(4, 10, 4, 13)),
        ("configurations:\n  s: 5\n", Span(4, 6, 4, 7)),
        ("configurations:\n  s: [1, 2, 3, 4]\n", Span(4, 6, 4, 18)),
        ("objects:\n  r: {motion: {model: teleport}}\n", Span(4, 23, 4, 31)),
        ("objects:\n  r: {motion: {model: dubins, turning_radius: 0}}\n", Span(4, 47, 4, 48)),
        ("objects:\n  r: {footprint: [[0, 0], [1, 1]]}\n", Span(4, 18, 4, 34)),
        ("objects:\n  r: {footprint: [[0, 0], [1, 1], [2]]}\n", Span(4, 35, 4, 38)),
    ],
    ids=["string-coordinate", "scalar-pose", "pose-length", "motion-model",
         "turning-radius", "two-point-footprint", "one-coordinate-point"],
)
def test_wrong_type_or_shape_is_m002_at_the_value(tmp_path: Path, body: str, span: Span) -> None:
    write_map(tmp_path, BLANK)
    _, sink = load(manifest_with_map(tmp_path, body))
    assert found(sink) == [("p.yaml", "M002", span)]


def test_footprint_and_mesh_together_is_m002_at_the_object(tmp_path: Path) -> None:
    write_map(tmp_path, BLANK)
    write(tmp_path / "r.stl", TETRAHEDRON_STL)
    body = "objects:\n  r: {mesh: r.stl, footprint: [[0, 0], [1, 0], [0, 1]]}\n  q: [1]\n"
    _, sink = load(manifest_with_map(tmp_path, body))
    assert found(sink) == [("p.yaml", "M002", Span(4, 3, 4, 4)), ("p.yaml", "M002", Span(5, 6, 5, 9))]


def test_non_finite_coordinates_are_m002(tmp_path: Path) -> None:
    write_map(tmp_path, BLANK)
    manifest, sink = load(manifest_with_map(tmp_path, "configurations:\n  s: [.inf, 0, 0]\n"))
    assert found(sink) == [("p.yaml", "M002", Span(4, 6, 4, 18))]
    assert manifest is not None and "s" not in manifest.configurations


def test_car_models_need_a_turning_radius(tmp_path: Path) -> None:
    write_map(tmp_path, BLANK)
    _, sink = load(manifest_with_map(tmp_path, "objects:\n  r:\n    motion: {model: dubins}\n"))
    assert found(sink) == [("p.yaml", "M002", Span(5, 5, 5, 11))]  # the 'motion' key


def test_duplicate_key_is_m002_at_the_second_key(tmp_path: Path) -> None:
    write_map(tmp_path, BLANK)
    body = "configurations:\n  s: [0, 0, 0]\n  g: [1, 1, 0]\n  s: [2, 2, 0]\n"
    manifest, sink = load(manifest_with_map(tmp_path, body))
    assert found(sink) == [("p.yaml", "M002", Span(6, 3, 6, 4))]
    assert sink.items[0].notes[0].span == Span(4, 3, 4, 4)
    assert manifest is not None and manifest.configurations["s"] == (0.0, 0.0, 0.0)


def test_all_schema_errors_are_reported_not_just_the_first(tmp_path: Path) -> None:
    write_map(tmp_path, BLANK)
    body = "objects:\n  r: {mesh: 3, motoin: {}}\nconfigurations:\n  s: [a, 0, 0]\n"
    _, sink = load(manifest_with_map(tmp_path, body))
    assert [d.code for d in sink.items] == ["M002"] * 3


def test_missing_version_and_workspace(tmp_path: Path) -> None:
    manifest, sink = load(write(tmp_path / "p.yaml", "# nothing but\ntypes: {}\n"))
    assert found(sink) == [("p.yaml", "M002", Span.point(2, 1))] * 2
    assert manifest is not None and manifest.workspace is None


def test_workspace_of_no_known_form(tmp_path: Path) -> None:
    _, sink = load(write(tmp_path / "p.yaml", "version: 1\nworkspace:\n  mapp: m.yaml\n"))
    assert found(sink) == [
        ("p.yaml", "M002", Span(2, 1, 2, 10)),  # the workspace key: no known form
        ("p.yaml", "M002", Span(3, 3, 3, 7)),  # the unknown key 'mapp'
    ]


def test_wrong_version(tmp_path: Path) -> None:
    write_map(tmp_path, BLANK)
    _, sink = load(write(tmp_path / "p.yaml", "version: 2\nworkspace: {map: m.map.yaml}\n"))
    assert found(sink) == [("p.yaml", "M002", Span(1, 10, 1, 11))]


def test_empty_manifest(tmp_path: Path) -> None:
    manifest, sink = load(write(tmp_path / "p.yaml", "# empty\n"))
    assert manifest is None and [d.code for d in sink.items] == ["M002"]


# -- M003 / M004 ---------------------------------------------------------------------------


def test_missing_manifest_is_m003_without_span(tmp_path: Path) -> None:
    manifest, sink = load(tmp_path / "absent.yaml")
    assert manifest is None and found(sink) == [("absent.yaml", "M003", None)]


def test_missing_manifest_is_reported_where_the_problem_names_it(tmp_path: Path) -> None:
    sink = DiagnosticSink()
    where = Span(3, 9, 3, 23)
    assert load_manifest(tmp_path / "absent.yaml", sink, referenced_from=("p.pddl", where)) is None
    assert found(sink) == [("p.pddl", "M003", where)]


def test_missing_map_file_is_m003_at_the_map_node(tmp_path: Path) -> None:
    manifest, sink = load(manifest_with_map(tmp_path, map_name="gone.map.yaml"))
    assert found(sink) == [("p.yaml", "M003", Span(2, 18, 2, 31))]
    assert manifest is not None and isinstance(manifest.workspace, MapWorkspace)
    assert manifest.workspace.grid is None


def test_missing_image_is_m003_at_the_image_node(tmp_path: Path) -> None:
    write_map(tmp_path, BLANK)
    (tmp_path / "m.png").unlink()
    _, sink = load(manifest_with_map(tmp_path))
    assert found(sink) == [("m.map.yaml", "M003", Span(1, 8, 1, 13))]


def test_garbage_png_is_m004(tmp_path: Path) -> None:
    write_map(tmp_path, BLANK)
    (tmp_path / "m.png").write_bytes(b"\x89PNG this is not really an image")
    manifest, sink = load(manifest_with_map(tmp_path))
    assert found(sink) == [("m.map.yaml", "M004", Span(1, 8, 1, 13))]
    assert manifest is not None and not manifest.ok


def test_inline_map_keys_relative_to_the_manifest(tmp_path: Path) -> None:
    (tmp_path / "maps").mkdir()
    draw(tmp_path / "maps" / "i.png", [[BLACK, WHITE]] * 2)
    text = (
        "version: 1\n"
        "workspace:\n"
        "  image: maps/i.png\n"
        "  resolution: 5e-1\n"  # YAML 1.2 float, as ROS reads it
        "  origin: [-1, 0, 0]\n"
        "  negate: 0\n"
        "  occupied_thresh: 0.65\n"
        "  free_thresh: 0.196\n"
    )
    manifest, sink = load(write(tmp_path / "p.yaml", text))
    assert sink.items == []
    grid = grid_of(manifest)
    assert grid.resolution == 0.5 and grid.bounds == ((-1.0, 0.0), (0.0, 1.0))
    assert not grid.is_free_point(-0.9, 0.1) and grid.is_free_point(-0.1, 0.1)


def test_inline_missing_image_is_m003_in_the_manifest(tmp_path: Path) -> None:
    text = (
        "version: 1\nworkspace: {image: none.png, resolution: 1, origin: [0, 0, 0],"
        " negate: 0, occupied_thresh: 0.65, free_thresh: 0.2}\n"
    )
    _, sink = load(write(tmp_path / "p.yaml", text))
    assert found(sink) == [("p.yaml", "M003", Span(2, 20, 2, 28))]


def test_inline_bad_metadata_is_m009_and_unknown_inline_key_m002(tmp_path: Path) -> None:
    draw(tmp_path / "i.png", BLANK)
    text = (
        "version: 1\nworkspace: {image: i.png, resolution: 1, origin: [0, 0, 0],"
        " negate: 0, occupied_thresh: 0.65, free_thresh: 0.2, mode: fancy, colour: red}\n"
    )
    _, sink = load(write(tmp_path / "p.yaml", text))
    assert found(sink) == [
        ("p.yaml", "M009", at(text, "fancy")),
        ("p.yaml", "M002", at(text, "colour")),
    ]


# -- M009 ----------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "change, span",
    [
        ({"resolution": -0.05}, Span(2, 13, 2, 18)),
        ({"resolution": 0}, Span(2, 13, 2, 14)),
        ({"occupied": 1.5}, Span(5, 18, 5, 21)),
        ({"free": -0.1}, Span(6, 14, 6, 18)),
        ({"free": 0.7}, Span(6, 14, 6, 17)),
        ({"free": 0.65}, Span(6, 14, 6, 18)),
        ({"mode": "ternary"}, Span(7, 7, 7, 14)),
        ({"negate": 2}, Span(4, 9, 4, 10)),
        ({"origin": "[0, 0, 0.5]"}, Span(3, 16, 3, 19)),  # the yaw
    ],
    ids=["negative-resolution", "zero-resolution", "occupied-above-1", "free-below-0",
         "free-above-occupied", "free-equals-occupied", "unknown-mode", "negate-2", "rotated"],
)
def test_bad_map_metadata_is_m009_at_the_value(
    tmp_path: Path, change: dict[str, object], span: Span
) -> None:
    write_map(tmp_path, BLANK, **change)  # type: ignore[arg-type]
    _, sink = load(manifest_with_map(tmp_path))
    assert found(sink) == [("m.map.yaml", "M009", span)]


def test_map_yaml_missing_a_required_key_is_m009(tmp_path: Path) -> None:
    draw(tmp_path / "m.png", BLANK)
    write(tmp_path / "m.map.yaml", "image: m.png\nresolution: 1\norigin: [0, 0, 0]\n")
    _, sink = load(manifest_with_map(tmp_path))
    assert [c for _, c, _ in found(sink)] == ["M009"] * 3  # negate, occupied_thresh, free_thresh


def test_map_yaml_syntax_error_is_m001_in_the_map_file(tmp_path: Path) -> None:
    write(tmp_path / "m.map.yaml", "image: [m.png\n")
    _, sink = load(manifest_with_map(tmp_path))
    assert found(sink) == [("m.map.yaml", "M001", Span.point(2, 1))]


# -- M011 ----------------------------------------------------------------------------------


def test_quaternion_not_normalised_is_an_m011_warning(tmp_path: Path) -> None:
    text = (
        "version: 1\n"
        "workspace: {mesh: w.stl, bounds: [[0, 0, 0], [10, 10, 10]]}\n"
        "configurations:\n"
        "  ok:  [1, 2, 3, 0, 0, 0.7071068, 0.7071068]\n"
        "  bad: [1, 2, 3, 0, 0, 1, 1]\n"
    )
    write(tmp_path / "w.stl", TRIANGLE_STL)
    manifest, sink = load(write(tmp_path / "p.yaml", text))
    assert found(sink) == [("p.yaml", "M011", at(text, "0, 0, 1, 1"))]  # qx..qw
    assert sink.items[0].severity is Severity.WARNING
    assert manifest is not None and manifest.ok
    assert manifest.configurations["bad"] == (1.0, 2.0, 3.0, 0.0, 0.0, 1.0, 1.0)


# -- 3D workspace and meshes ---------------------------------------------------------------


def test_mesh_workspace(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setitem(sys.modules, "trimesh", None)  # as if trimesh were not installed
    write(tmp_path / "w.stl", TRIANGLE_STL)
    text = "version: 1\nworkspace: {mesh: w.stl, bounds: [[0, 0, 0], [4, 5, 6]]}\n"
    manifest, sink = load(write(tmp_path / "p.yaml", text))
    assert sink.items == []
    assert manifest is not None and isinstance(manifest.workspace, MeshWorkspace)
    assert manifest.workspace.bounds == ((0, 0, 0), (4, 5, 6))
    assert manifest.workspace.mesh == tmp_path / "w.stl" and manifest.workspace.loaded is None


def test_missing_meshes_are_m003(tmp_path: Path) -> None:
    text = (
        "version: 1\n"
        "workspace: {mesh: w.stl, bounds: [[0, 0, 0], [4, 5, 6]]}\n"
        "objects:\n"
        "  drone: {mesh: meshes/drone.obj, motion: {model: se3}}\n"
    )
    manifest, sink = load(write(tmp_path / "p.yaml", text))
    assert found(sink) == [
        ("p.yaml", "M003", at(text, "w.stl")),
        ("p.yaml", "M003", at(text, "meshes/drone.obj")),
    ]
    assert manifest is not None
    drone = Geometry(None, tmp_path / "meshes" / "drone.obj", MotionSpec("se3"))
    assert manifest.objects["drone"] == drone


def test_unreadable_mesh_is_m010_when_trimesh_is_available(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    def refuse(path: str, force: str) -> None:
        raise ValueError("not a mesh")

    monkeypatch.setitem(sys.modules, "trimesh", types.SimpleNamespace(load=refuse))
    write(tmp_path / "w.stl", "garbage")
    text = "version: 1\nworkspace: {mesh: w.stl, bounds: [[0, 0, 0], [4, 5, 6]]}\n"
    _, sink = load(write(tmp_path / "p.yaml", text))
    assert found(sink) == [("p.yaml", "M010", Span(2, 19, 2, 24))]


def test_inverted_bounds_are_m009(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setitem(sys.modules, "trimesh", None)
    write(tmp_path / "w.stl", TRIANGLE_STL)
    text = "version: 1\nworkspace: {mesh: w.stl, bounds: [[0, 0, 0], [4, -5, 6]]}\n"
    _, sink = load(write(tmp_path / "p.yaml", text))
    assert found(sink) == [("p.yaml", "M009", at(text, "[[0, 0, 0], [4, -5, 6]]"))]


# -- ROS map_server semantics --------------------------------------------------------------


def test_origin_is_the_lower_left_pixel(tmp_path: Path) -> None:
    pixels = [[WHITE] * 4 for _ in range(5)]
    pixels[0][2] = BLACK  # image column 2, top row of 5
    grid = load_grid(tmp_path, pixels, resolution=0.5, origin="[1.0, 2.0, 0]")
    assert grid.bounds == ((1.0, 2.0), (3.0, 4.5))
    assert grid.cell_of(2.2, 4.2) == (4, 2)
    assert grid.occupied[4, 2] and grid.occupied.sum() == 1
    for x, y in [(2.0, 4.0), (2.2, 4.2), (2.49, 4.49)]:
        assert not grid.is_free_point(x, y)
    for x, y in [(1.99, 4.2), (2.5, 4.2), (2.2, 3.99), (1.0, 2.0)]:
        assert grid.is_free_point(x, y)
    assert not grid.is_free_point(2.2, 4.5)  # outside the map
    assert grid.occupied_world_boxes() == [(2.0, 4.0, 2.5, 4.5)]


def test_negate_swaps_black_and_white(tmp_path: Path) -> None:
    grid = load_grid(tmp_path, [[BLACK, WHITE]] * 2, negate=1)
    assert grid.is_free_point(0.5, 0.5) and not grid.is_free_point(1.5, 0.5)
    assert grid.cells.tolist() == [[0, 100]] * 2


@pytest.mark.parametrize(
    "shade, occupied, free, value",
    [
        (51, 0.8, 0.1, -1),  # p == occupied_thresh exactly: not occupied
        (50, 0.8, 0.1, 100),  # p just above
        (204, 0.9, 0.2, -1),  # p == free_thresh exactly: not free
        (205, 0.9, 0.2, 0),  # p just below
        (BLACK, 1.0, 0.0, -1),  # p = 1 is never > 1
        (WHITE, 1.0, 0.0, -1),  # p = 0 is never < 0
    ],
)
def test_thresholds_are_strict(
    tmp_path: Path, shade: int, occupied: float, free: float, value: int
) -> None:
    grid = load_grid(tmp_path, [[shade] * 2] * 2, occupied=occupied, free=free)
    assert grid.cells.tolist() == [[value] * 2] * 2


def test_trinary_unknown_cells_are_obstacles(tmp_path: Path) -> None:
    grid = load_grid(tmp_path, [[BLACK, 128, WHITE]] * 2)
    assert grid.cells.tolist() == [[100, -1, 0]] * 2
    assert grid.unknown.tolist() == [[False, True, False]] * 2
    assert grid.occupied.tolist() == [[True, True, False]] * 2
    assert not grid.is_free_point(1.5, 0.5)
    assert grid.occupied_world_boxes() == [(0.0, 0.0, 2.0, 2.0)]


def test_colour_pixels_use_the_mean_of_the_channels(tmp_path: Path) -> None:
    # Yellow: mean 170 -> p = 1/3 -> unknown (a luminance conversion would call it free).
    draw(tmp_path / "m.png", [[[255, 255, 0], [255, 0, 0], [255, 255, 255]]] * 2, mode="RGB")
    write(tmp_path / "m.map.yaml", ROS_MAP.format(
        image="m.png", resolution=1, origin="[0, 0, 0]", negate=0,
        occupied=0.65, free=0.196, mode="trinary"))
    manifest, sink = load(manifest_with_map(tmp_path))
    assert sink.items == []
    assert grid_of(manifest).cells.tolist() == [[-1, 100, 0]] * 2


def test_scale_and_raw_modes(tmp_path: Path) -> None:
    scale = load_grid(tmp_path, [[BLACK, 128, WHITE]] * 2, mode="scale", occupied=0.9,
                      free=0.1)
    assert scale.cells.tolist() == [[100, int(99 * ((127 / 255) - 0.1) / 0.8), 0]] * 2
    raw = load_grid(tmp_path, [[0, 42, 200]] * 2, mode="raw")
    assert raw.cells.tolist() == [[0, 42, -1]] * 2


def test_rows_are_flipped_so_row_zero_is_the_bottom(tmp_path: Path) -> None:
    grid = load_grid(tmp_path, [[BLACK, WHITE], [WHITE, WHITE], [WHITE, BLACK]])
    assert grid.occupied.tolist() == [[False, True], [False, False], [True, False]]
    assert not grid.is_free_point(0.5, 2.5) and not grid.is_free_point(1.5, 0.5)


# -- OccupancyGrid helpers -----------------------------------------------------------------


def test_occupied_world_boxes_cover_exactly_the_obstacle_cells() -> None:
    grid = OccupancyGrid.from_text(["##..", "##.?", "...#"], resolution=0.5, origin=(1, 1, 0))
    boxes = grid.occupied_world_boxes()
    assert sorted(boxes) == [(1.0, 1.5, 2.0, 2.5), (2.5, 1.0, 3.0, 2.0)]
    covered = np.zeros_like(grid.occupied)
    for x0, y0, x1, y1 in boxes:
        for row in range(grid.rows):
            for col in range(grid.cols):
                cx, cy = grid.cell_centre(row, col)
                covered[row, col] |= x0 < cx < x1 and y0 < cy < y1
    assert (covered == grid.occupied).all()


def test_box_and_polygon_queries() -> None:
    grid = OccupancyGrid.from_text(["....", ".#..", "...."])  # obstacle cell x [1,2), y [1,2)
    assert grid.is_free_box(2.0, 0.0, 4.0, 3.0)  # touching the obstacle's edge is fine
    assert not grid.is_free_box(1.5, 0.0, 2.5, 1.5)
    assert not grid.is_free_box(-0.5, 0.0, 0.5, 0.5)  # leaves the map
    assert grid.is_free_polygon([(2, 0), (4, 0), (4, 3)])
    assert not grid.is_free_polygon([(0, 0), (3, 0), (0, 3)])
    assert not grid.is_free_polygon([(3, 0), (5, 0), (5, 1)])


# -- YAML positions and the schema ---------------------------------------------------------


def test_yaml_nodes_record_value_and_key_spans() -> None:
    sink = DiagnosticSink()
    document = parse_yaml("objects:\n  r1:\n    footprint: [[0, 0], [1, 0], [0, 1]]\n", "f", sink)
    assert document is not None and sink.items == []
    assert document.spans[("objects", "r1", "footprint", 2)] == Span(3, 33, 3, 39)
    assert document.key_spans[("objects", "r1", "footprint")] == Span(3, 5, 3, 14)
    assert document.value == {"objects": {"r1": {"footprint": [[0, 0], [1, 0], [0, 1]]}}}


def test_yaml_keys_stay_names_and_exponent_floats_are_numbers() -> None:
    document = parse_yaml("no: 1e-3\non: [.5, 2.0e3]\n", "f", DiagnosticSink())
    assert document is not None and document.value == {"no": 0.001, "on": [0.5, 2000.0]}


def test_yaml_merge_keys_are_not_duplicates() -> None:
    sink = DiagnosticSink()
    text = "base: &b {model: dubins, turning_radius: 1}\nfast:\n  <<: *b\n  turning_radius: 3\n"
    document = parse_yaml(text, "f", sink)
    assert sink.items == [] and document is not None
    assert document.value["fast"] == {"model": "dubins", "turning_radius": 3}
    assert document.key_spans[("fast", "turning_radius")] == Span(4, 3, 4, 17)


def test_alias_bombs_and_cycles_are_m001(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr("tampddl.manifest.yaml_nodes.MAX_NODES", 50)
    bomb = "a: &a [1, 1, 1, 1]\nb: &b [*a, *a, *a, *a]\nc: &c [*b, *b, *b, *b]\n"
    sink = DiagnosticSink()
    assert parse_yaml(bomb, "f", sink) is None
    assert [d.code for d in sink.items] == ["M001"]
    sink = DiagnosticSink()
    parse_yaml("a: &a [*a]\n", "f", sink)
    assert [(d.code, d.span) for d in sink.items] == [("M001", Span(1, 4, 1, 11))]


def test_other_yaml_users_keep_pyyaml_defaults() -> None:
    import yaml

    assert yaml.safe_load("a: 1e3") == {"a": "1e3"}  # our float fix is local to our loader


def test_schema_is_valid_and_documents_every_property() -> None:
    schema = manifest_schema()
    Draft202012Validator.check_schema(schema)
    path = Path(__file__).parents[1] / "schemas" / "manifest.schema.json"
    assert json.loads(path.read_text(encoding="utf-8")) == schema

    def described(node: object) -> bool:
        if not isinstance(node, dict):
            return True
        if "$ref" in node and "description" not in node:
            node = schema["$defs"][node["$ref"].split("/")[-1]]
        return "description" in node

    def walk(node: object) -> list[str]:
        missing: list[str] = []
        if isinstance(node, dict):
            for name, prop in node.get("properties", {}).items():
                if prop is not True and not described(prop):
                    missing.append(name)
            for key, value in node.items():
                if key not in ("if", "then", "else"):  # conditions, not documentation
                    missing += walk(value)
        elif isinstance(node, list):
            for value in node:
                missing += walk(value)
        return missing

    assert walk(schema) == []


# -- one manifest for several problems, and movables moved by a path -------------------------


def test_a_manifest_naming_objects_a_problem_does_not_use_is_a_warning(workspace, capsys) -> None:
    """One map manifest serves several problems: an entry for an object this problem does
    not declare is M005, a warning that lint still reports; solve goes ahead."""
    from tampddl.cli import main

    ws = workspace.copy("doors").edit(
        "doors-1.yaml", "configurations:                     # (x, y, yaw)\n",
        "configurations:                     # (x, y, yaw)\n  b9: [5, 5, 0]\n")
    result = ws.load("domain.pddl", "doors-1.pddl")
    found = [(d.code, d.severity) for d in result.diagnostics]
    assert found == [("M005", Severity.WARNING)] and not result.has_errors
    assert main(["lint", str(ws.path("domain.pddl")), str(ws.path("doors-1.pddl"))]) == 1
    assert "M005 warning" in capsys.readouterr().out
    assert main(["solve", str(ws.path("domain.pddl")), str(ws.path("doors-1.pddl")),
                 "--planner", "fast-downward"]) == 0


CARRY = """  (:action carry
    :parameters (?r - robot ?b - box ?from ?to - robot-conf)
    :precondition (and (= (pose ?r) ?from) (= (box-pose ?b) ?from) (path ?b ?from ?to))
    :effect (and (assign (pose ?r) ?to) (assign (box-pose ?b) ?to)))
"""


def box_workspace(workspace):
    """Doors with a box that the robot carries between its own configurations: `carry`'s
    path moves the box (its first argument) from one robot configuration to another."""
    ws = workspace.copy("doors")
    ws.edit("domain.pddl", "(:types robot door - movable", "(:types robot door box - movable")
    ws.edit("domain.pddl", "(:functions\n", "(:functions\n    (box-pose ?b - box) - robot-conf\n")
    ws.edit("domain.pddl", "  (:action move", CARRY + "  (:action move")
    ws.edit("doors-1.pddl", "d0 - door", "d0 - door x1 - box")
    ws.edit("doors-1.pddl", "(= (pose r1) s)", "(= (pose r1) s)\n    (= (box-pose x1) s)")
    ws.edit("doors-1.yaml", "objects:\n", "objects:\n  x1: {footprint: [[-0.5, -0.5], "
            "[0.5, -0.5], [0.5, 0.5], [-0.5, 0.5]]}\n")
    return ws


def test_a_box_moved_by_a_path_without_motion_model_says_what_to_write(workspace) -> None:
    result = box_workspace(workspace).load("domain.pddl", "doors-1.pddl")
    (finding,) = [d for d in result.diagnostics if d.code == "M006"]
    assert "`carry`" in finding.message and "motion: {model: se2}" in finding.message
    assert "objects: x1:" in finding.message and "types: box:" in finding.message


def test_a_box_with_its_motion_model_binds_clean(workspace) -> None:
    ws = box_workspace(workspace)
    ws.edit("doors-1.yaml", "[0.5, 0.5], [-0.5, 0.5]]}", "[0.5, 0.5], [-0.5, 0.5]], "
            "motion: {model: se2}}")
    assert ws.load("domain.pddl", "doors-1.pddl").diagnostics == []
