"""Motion planning and explanations on the paper's own maps (../shared/reference-data), with
the original door poses and footprints, read through the project's manifest loader.

Skipped when the reference data is absent, as on a user's machine. Lengths are metres, as in
the original domain files; the original code's quirks are not reproduced (the turning radius
is 2.0 m, not 2.0 pixels; the map origin and thresholds are honoured).
"""

from __future__ import annotations

import ast
import math
from pathlib import Path

import pytest

from tampddl.diagnostics import DiagnosticSink
from tampddl.manifest import Manifest, load_manifest
from tampddl.motion.explain import explain
from tampddl.motion.planning import plan, validity_step
from tampddl.motion.types import MotionQuery, Obstacle
from tampddl.motion.checkers import make_checker
from test_motion_planning import assert_free_when_rechecked, exact_checker

ROOT = Path(__file__).resolve().parents[1]
BENCHMARKS = ROOT.parent / "shared" / "reference-data" / "tampest-2024" / "benchmarks"
pytestmark = pytest.mark.skipif(
    not BENCHMARKS.is_dir(), reason=f"reference data not found at {BENCHMARKS}"
)

FAIL_LIMIT, OK_LIMIT = 1.0, 3.0  # seconds
HALF_PI = math.pi / 2

DOORS_TYPES = """\
types:
  door: {footprint: [[-0.5, -3], [0.5, -3], [0.5, 3], [-0.5, 3]]}   # 1 x 6 m
objects:
  r1:
    footprint: [[-1, -0.5], [1, -0.5], [1, 0.5], [-1, 0.5]]         # 2 x 1 m
    motion: {model: reeds-shepp, turning_radius: 2.0}
"""


def doors_manifest(folder: Path, doors: int) -> Manifest:
    """The original Doors setup for `doors` doors: door i closed at (16.3 + 10i, 15, 0), open
    at (16.3 + 10i, 21, 0), its button at (12.2 + 10i, 15, -π/2)."""
    lines = [f"  s: [3, 26, {-HALF_PI}]", f"  g: [{26 + 10 * (doors - 1)}, 26, {HALF_PI}]"]
    for i in range(doors):
        x = 16.3 + 10 * i
        lines += [f"  b{i}: [{12.2 + 10 * i}, 15, {-HALF_PI}]", f"  c{i}: [{x}, 15, 0]",
                  f"  o{i}: [{x}, 21, 0]"]
    map_yaml = BENCHMARKS / "doors" / "configs" / "2D" / "maps" / f"{doors}.yaml"
    text = f"version: 1\nworkspace: {{map: {map_yaml}}}\n{DOORS_TYPES}configurations:\n"
    return load(folder / f"doors-{doors}.yaml", text + "\n".join(lines) + "\n")


def maze_manifest(folder: Path) -> Manifest:
    """The 2D Maze: robot 10 x 10 m, doors 15 x 2 m, poses from configs/domain.yaml. Its
    maze.yaml gives a two-number origin, which ROS map_server (and our loader) reject, so
    the same keys are written inline with the origin's yaw 0."""
    resources = BENCHMARKS / "maze" / "configs" / "resources" / "2D"
    text = f"""\
version: 1
workspace:
  image: {resources / "maze.png"}
  resolution: 0.1
  origin: [0, 0, 0]
  negate: 0
  occupied_thresh: 0.3
  free_thresh: 0.1
types:
  door: {{footprint: [[-7.5, 1], [7.5, 1], [7.5, -1], [-7.5, -1]]}}
objects:
  r1:
    footprint: [[-5, 5], [5, 5], [5, -5], [-5, -5]]
    motion: {{model: reeds-shepp, turning_radius: 2.0}}
configurations:
  c0: [13.0, 150.0, 0]
  c1: [40, 102.5, 0]
  c2: [80, 80, 0]
  d0-open: [40, 118.5, 0]
  d0-close: [60, 118.5, 0]
"""
    return load(folder / "maze.yaml", text)


def load(path: Path, text: str) -> Manifest:
    path.write_text(text, encoding="utf-8")
    sink = DiagnosticSink()
    manifest = load_manifest(path, sink)
    assert manifest is not None and manifest.ok, [d.message for d in sink.items]
    return manifest


def door_query(manifest: Manifest, start: str, goal: str, doors: dict[str, str]) -> MotionQuery:
    """r1 from `start` to `goal` avoiding each door (name → its configuration)."""
    obstacles = tuple(Obstacle(d, manifest.geometry_for(d, ["door"]), manifest.configurations[c])
                      for d, c in doors.items())
    robot = manifest.geometry_for("r1")
    return MotionQuery("r1", robot, manifest.configurations[start],
                       (manifest.configurations[goal],), obstacles)


def solve(manifest: Manifest, query: MotionQuery, limit: float, seed: int = 1):
    checker = make_checker(manifest.workspace, query.geometry, query.obstacles)
    return plan(query, checker, time_limit=limit, seed=seed)


def assert_path_is_free(manifest: Manifest, query: MotionQuery, result) -> None:
    assert result.solved, result.status
    reference = exact_checker(manifest.workspace.grid, query.geometry, query.obstacles)
    step = validity_step(query.geometry, manifest.workspace.grid.resolution) / 4
    assert_free_when_rechecked(result.path, query.geometry, reference, step)


@pytest.fixture(scope="module")
def folder(tmp_path_factory) -> Path:
    return tmp_path_factory.mktemp("reference-maps")


def test_doors_a_closed_door_blocks_its_button_side_and_is_in_omega(folder: Path) -> None:
    doors = doors_manifest(folder, 2)
    query = door_query(doors, "s", "b1", {"d0": "c0", "d1": "o1"})
    result = solve(doors, query, FAIL_LIMIT)
    assert not result.solved
    explanation = explain(result, query, {n: doors.configurations[n] for n in ("s", "b0", "b1", "g")})
    assert "d0" in explanation.omega
    assert {"b1", "g"} <= explanation.sigma and not explanation.sigma & {"s", "b0"}


def test_doors_the_same_query_succeeds_once_the_door_is_open(folder: Path) -> None:
    doors = doors_manifest(folder, 2)
    query = door_query(doors, "s", "b1", {"d0": "o0", "d1": "o1"})
    assert_path_is_free(doors, query, solve(doors, query, OK_LIMIT))


def test_doors_sigma_holds_the_original_unreachable_targets(folder: Path) -> None:
    """targets/1_doors.txt: key 0 = ten poses in the initially reachable region, key 1 = ten
    behind the closed door. All of key 1 must be in σ; of key 0, the pose 0.07 m from the
    map's top edge is one the search's covered region rarely reaches."""
    doors = doors_manifest(folder, 1)
    text = (BENCHMARKS / "doors" / "configs" / "2D" / "targets" / "1_doors.txt").read_text()
    targets = ast.literal_eval(text)  # a dict literal of tuples: data, never evaluated as code
    reachable = {f"r{i}": tuple(p) for i, p in enumerate(targets[0])}
    behind = {f"u{i}": tuple(p) for i, p in enumerate(targets[1])}
    query = door_query(doors, "s", "g", {"d0": "c0"})
    result = solve(doors, query, FAIL_LIMIT)
    assert not result.solved
    explanation = explain(result, query, {"s": doors.configurations["s"], **reachable, **behind})
    assert explanation.omega == {"d0"}
    assert set(behind) <= explanation.sigma and "s" not in explanation.sigma
    assert len(explanation.sigma & set(reachable)) <= 2, sorted(explanation.sigma)


def test_maze_a_closed_door_blocks_the_dead_end_and_opening_it_lets_through(folder: Path) -> None:
    maze = maze_manifest(folder)
    closed = door_query(maze, "c0", "c1", {"d0": "d0-close"})
    result = solve(maze, closed, FAIL_LIMIT)
    assert not result.solved and "d0" in result.collided
    explanation = explain(result, closed, {n: maze.configurations[n] for n in ("c0", "c1", "c2")})
    assert "d0" in explanation.omega and "c1" in explanation.sigma
    opened = door_query(maze, "c0", "c1", {"d0": "d0-open"})
    assert_path_is_free(maze, opened, solve(maze, opened, OK_LIMIT))
