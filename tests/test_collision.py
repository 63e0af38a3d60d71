"""Collision checking: the fast 2D grid checker, its shapely reference, and the 3D FCL checker.

Maps are drawn here: text grids for the small cases, a PNG with a map YAML loaded through the
manifest for the end-to-end ones, and meshes built with trimesh and exported as STL.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from tampddl.diagnostics import DiagnosticSink
from tampddl.manifest import Geometry, MapWorkspace, MeshWorkspace, OccupancyGrid, load_manifest
from tampddl.motion.checkers import make_checker, make_reference_checker
from tampddl.motion.collision2d import (
    EPS,
    FootprintTables,
    GridChecker,
    ShapelyChecker,
    convex_pieces,
    convex_runs,
    footprint_tables,
    polygon_runs,
)
from tampddl.motion.collision3d import MeshChecker
from tampddl.motion.types import CollisionReport, Obstacle

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def box(width: float, height: float) -> tuple[tuple[float, float], ...]:
    w, h = width / 2, height / 2
    return ((-w, -h), (w, -h), (w, h), (-w, h))


ROBOT = box(2.0, 1.0)
DOOR = Geometry(footprint=box(0.5, 4.0))

# 15 x 10 m at 0.5 m: a room with a wall at x = 7..7.5 m, open between y = 3 and 7 m.
ROOM = [
    "##############################",
    *["#..............#.............#"] * 6,
    *["#............................#"] * 8,
    *["#..............#.............#"] * 4,
    "##############################",
]


def room() -> OccupancyGrid:
    return OccupancyGrid.from_text(ROOM, resolution=0.5)


def checkers(
    grid: OccupancyGrid, footprint=ROBOT, obstacles=()
) -> tuple[GridChecker, ShapelyChecker]:
    return GridChecker(grid, footprint, obstacles), ShapelyChecker(grid, footprint, obstacles)


# -- the 2D checker on small maps ----------------------------------------------------------


def test_free_in_open_space() -> None:
    fast, exact = checkers(room())
    pose = (3.0, 5.0, 0.3)
    assert fast.check(pose) == CollisionReport(False) and fast.check(pose).free
    assert fast.is_free(pose) and fast.check_exact(pose).free and exact.check(pose).free
    assert fast.check_batch([pose]).free.tolist() == [True]
    assert fast.dimension == 2 and fast.resolution == 0.5
    assert fast.bounds == ((0.0, 0.0), (15.0, 10.0))


def test_touching_a_wall_collides() -> None:
    fast, exact = checkers(room())
    # The wall cells start at x = 7.5 m; the robot reaches 1 m ahead of its centre.
    into_wall = (6.6, 1.5, 0.0)
    for report in (fast.check(into_wall), fast.check_exact(into_wall), exact.check(into_wall)):
        assert report == CollisionReport(True)
    assert not fast.is_free(into_wall)
    # Exactly touching is free for the exact checks; the fast one may add its slack.
    touching = (6.5, 1.5, 0.0)
    assert exact.check(touching).free and fast.check_exact(touching).free
    clear = (6.5 - fast.slack - 0.5, 1.5, 0.0)
    assert fast.check(clear).free


def test_leaving_the_map_collides() -> None:
    fast, exact = checkers(room())
    for pose in [(0.4, 5.0, 0.0), (14.9, 5.0, 1.0), (-50.0, 5.0, 0.0), (7.0, 1e9, 0.0)]:
        assert fast.check(pose).fixed and exact.check(pose).fixed, pose
        assert not fast.is_free(pose)
    assert fast.check((math.nan, 5.0, 0.0)).fixed
    batch = fast.check_batch([(math.nan, 5.0, 0.0), (-50.0, 5.0, 0.0), (3.0, 5.0, 0.0)])
    assert batch.fixed.tolist() == [True, True, False]


def test_outer_ring_of_a_map_without_walls_is_the_boundary() -> None:
    grid = OccupancyGrid.from_text(["." * 20] * 10, resolution=1.0)
    fast, exact = checkers(grid)
    assert fast.check((10.0, 5.0, 0.0)).free
    assert fast.check((0.9, 5.0, 0.0)).fixed and exact.check((0.9, 5.0, 0.0)).fixed
    assert fast.check_exact((1.0, 5.0, 0.0)).free  # touching the map's edge from inside


def test_unknown_cells_are_obstacles() -> None:
    grid = OccupancyGrid.from_text(["....." * 4, "....?" + "." * 15, "....." * 4], resolution=1.0)
    fast, _ = checkers(grid, footprint=box(1.0, 1.0))
    assert fast.check((4.5, 1.5, 0.0)).fixed
    assert fast.check((10.5, 1.5, 0.0)).free


def test_a_door_is_reported_by_name() -> None:
    closed = Obstacle("d0", DOOR, (7.25, 5.0, 0.0))  # in the opening of the wall
    opened = Obstacle("d0", DOOR, (7.25, 1.5, 0.0))  # slid into the wall
    in_doorway = (7.25, 5.0, 0.0)
    fast, exact = checkers(room(), obstacles=[closed])
    for report in (fast.check(in_doorway), fast.check_exact(in_doorway), exact.check(in_doorway)):
        assert report == CollisionReport(False, frozenset({"d0"}))
    assert not fast.is_free(in_doorway)
    assert fast.check_batch([in_doorway]).report(0) == CollisionReport(False, frozenset({"d0"}))
    fast, exact = checkers(room(), obstacles=[opened])
    assert fast.check(in_doorway).free and exact.check(in_doorway).free
    # Against a wall and a door at once, both are reported.
    fast, _ = checkers(room(), obstacles=[closed])
    both = (7.25, 7.2, 0.0)
    assert fast.check(both) == CollisionReport(True, frozenset({"d0"}))


def test_obstacles_are_reported_separately() -> None:
    doors = [Obstacle(f"d{k}", DOOR, (3.0 + 4 * k, 5.0, math.pi / 2)) for k in range(2)]
    fast, exact = checkers(room(), obstacles=doors)
    assert fast.check((3.0, 5.0, 0.0)).obstacles == {"d0"}
    assert fast.check((7.0, 5.0, 0.0)).obstacles == {"d1"}
    assert fast.check((5.0, 5.0, 0.0)).obstacles == {"d0", "d1"}  # straddles both ends
    assert fast.check((5.0, 3.0, 0.0)).free and exact.check((5.0, 3.0, 0.0)).free


def test_heading_matters() -> None:
    # A corridor 2 m wide along x; the robot is 6 x 1 m.
    corridor = ["#" * 40, *["#" + "." * 38 + "#"] * 4, "#" * 40]
    grid = OccupancyGrid.from_text(corridor, resolution=0.5)
    fast, exact = checkers(grid, footprint=box(6.0, 1.0))
    for yaw in (0.0, math.pi, -math.pi, 0.05, 2 * math.pi):
        assert fast.check((10.0, 1.5, yaw)).free and exact.check((10.0, 1.5, yaw)).free, yaw
    for yaw in (math.pi / 2, -math.pi / 2, 0.6):
        assert fast.check((10.0, 1.5, yaw)).fixed and exact.check((10.0, 1.5, yaw)).fixed, yaw


def test_a_non_convex_footprint() -> None:
    # The blocked cell [9, 10] x [4, 5] lies in the notch of an L turned by -90 degrees.
    lines = ["." * 20] * 9
    lines[4] = "." * 9 + "#" + "." * 10
    grid = OccupancyGrid.from_text(lines)
    ell = ((0.0, 0.0), (4.0, 0.0), (4.0, 1.0), (1.0, 1.0), (1.0, 4.0), (0.0, 4.0))
    assert len(convex_pieces(ell)) > 1
    fast, exact = checkers(grid, footprint=ell)
    in_notch = (6.5, 7.5, -math.pi / 2)  # arms at x 6.5..7.5 and y 6.5..7.5: 1.5 m clear
    assert exact.check(in_notch).free and fast.check(in_notch).free
    on_arm = (8.7, 7.5, -math.pi / 2)
    assert fast.check(on_arm).fixed and exact.check(on_arm).fixed


def random_map(rng: np.random.Generator, rows: int = 60, cols: int = 80) -> OccupancyGrid:
    cells = np.zeros((rows, cols), dtype=np.int8)
    for _ in range(25):  # walls and blocks of random sizes
        r, c = int(rng.integers(rows)), int(rng.integers(cols))
        h, w = (int(rng.integers(1, 4)), int(rng.integers(3, 20)))
        if rng.random() < 0.5:
            h, w = w, h
        cells[r : r + h, c : c + w] = 100
    cells[rng.random(cells.shape) < 0.003] = -1  # a few unknown cells
    return OccupancyGrid(0.25, (-3.0, 2.0, 0.0), cells)


@pytest.mark.parametrize("footprint", [box(2.0, 1.0), ((0.0, -0.6), (1.5, 0.0), (0.0, 0.6))])
def test_agrees_with_the_shapely_reference(footprint) -> None:
    rng = np.random.default_rng(7)
    grid = random_map(rng)
    doors = [Obstacle(f"d{k}", DOOR, (float(rng.uniform(0, 15)), float(rng.uniform(5, 15)),
                                      float(rng.uniform(-3, 3)))) for k in range(3)]
    fast, exact = checkers(grid, footprint, doors)
    (x0, y0), (x1, y1) = grid.bounds
    n = 2500
    poses = np.column_stack([rng.uniform(x0 - 1, x1 + 1, n), rng.uniform(y0 - 1, y1 + 1, n),
                             rng.uniform(-4, 4, n)])
    batch = fast.check_batch(poses).reports()
    stricter = 0
    for pose, from_batch in zip(map(tuple, poses), batch):
        got, truth = fast.check(pose), exact.check(pose)
        assert not (truth.fixed and not got.fixed), pose  # no missed collision with the map
        assert truth.obstacles <= got.obstacles, pose  # nor with an obstacle
        assert fast.check_exact(pose) == truth, pose
        assert from_batch == got and fast.is_free(pose) == got.free, pose
        stricter += got != truth
    assert sum(r.free for r in batch) > n / 10  # the poses do explore free space
    assert stricter / n < 0.1, f"{stricter / n:.1%} of the poses are reported more conservatively"


def test_tables_cover_every_pose_of_their_bin() -> None:
    """The conservativeness claim itself: for random poses, the cells the footprint overlaps
    (exact rasterization) are among the cells of the pose's table."""
    rng = np.random.default_rng(3)
    footprint, resolution = box(3.0, 1.2), 0.2
    tables = footprint_tables(footprint, resolution, 0.5, 2)
    assert isinstance(tables, FootprintTables) and tables.margin <= 0.5
    pieces = [p / resolution for p in convex_pieces(footprint)]
    for _ in range(300):
        fx, fy, yaw = rng.random(), rng.random(), rng.uniform(-7, 7)
        c, s = math.cos(yaw), math.sin(yaw)
        turned = [p @ np.array([[c, s], [-s, c]]) + (fx, fy) for p in pieces]
        exact = cells_of(polygon_runs(turned))
        covering = cells_of(tables.runs(tables.index(yaw, fx, fy)))
        assert exact <= covering and len(covering) < 1.6 * len(exact)


def cells_of(runs) -> set[tuple[int, int]]:
    return {(r, c) for r, a, b in zip(*runs) for c in range(int(a), int(b))}


def test_exact_rasterization() -> None:
    # A unit square at (0.5, 0.5): overlaps exactly the 4 cells around (1, 1).
    square = np.array([[0.5, 0.5], [1.5, 0.5], [1.5, 1.5], [0.5, 1.5]])
    assert cells_of(convex_runs(square)) == {(0, 0), (0, 1), (1, 0), (1, 1)}
    # Aligned with the grid, it overlaps one cell: touching neighbours do not count ...
    assert cells_of(convex_runs(square - 0.5, grow=-EPS)) == {(0, 0)}
    # ... unless the extents grow by EPS against rounding, as the tables' do.
    assert (0, 1) in cells_of(convex_runs(square - 0.5))
    # Swept over [0, 0.5]^2 it may also overlap the cells right and above.
    assert cells_of(convex_runs(square - 0.5, h=0.5, grow=-EPS)) == {(0, 0), (0, 1), (1, 0), (1, 1)}


# -- end to end: a PNG map through the manifest ------------------------------------------


def write_map(folder: Path, rows_top_down: np.ndarray, resolution: float) -> None:
    Image.fromarray(np.where(rows_top_down, 0, 255).astype(np.uint8), mode="L").save(
        folder / "map.png"
    )
    (folder / "map.yaml").write_text(
        f"image: map.png\nresolution: {resolution}\norigin: [1.0, -2.0, 0.0]\nnegate: 0\n"
        "occupied_thresh: 0.65\nfree_thresh: 0.196\n"
    )


def test_manifest_map_with_a_door(tmp_path: Path) -> None:
    walls = np.zeros((40, 60), dtype=bool)  # 6 x 4 m at 0.1 m; origin (1, -2)
    walls[[0, -1], :] = walls[:, [0, -1]] = True
    walls[:, 29:31] = True  # a wall at x = 3.9..4.1 m ...
    walls[15:25, 29:31] = False  # ... with an opening for y = -0.5..0.5 m (rows are top-down)
    write_map(tmp_path, walls, 0.1)
    (tmp_path / "p.yaml").write_text(
        "version: 1\nworkspace: {map: map.yaml}\n"
        "types:\n  door: {footprint: [[-0.1, -0.5], [0.1, -0.5], [0.1, 0.5], [-0.1, 0.5]]}\n"
        "objects:\n  r: {footprint: [[-0.3, -0.2], [0.3, -0.2], [0.3, 0.2], [-0.3, 0.2]]}\n"
        "configurations:\n  closed: [4.0, 0.0, 0]\n  open: [4.0, 1.2, 0]\n"
        "  gate: [4.0, 0.0, 0]\n  left: [2.0, 0.0, 0.5]\n"
    )
    sink = DiagnosticSink()
    manifest = load_manifest(tmp_path / "p.yaml", sink)
    assert manifest is not None and manifest.ok, sink.items
    assert isinstance(manifest.workspace, MapWorkspace)
    robot = manifest.geometry_for("r")
    door = manifest.geometry_for("d0", ["door"])
    at = manifest.configurations
    closed = make_checker(manifest.workspace, robot, [Obstacle("d0", door, at["closed"])])
    opened = make_checker(manifest.workspace, robot, [Obstacle("d0", door, at["open"])])
    assert isinstance(closed, GridChecker) and closed.resolution == pytest.approx(0.1)
    assert closed.check(at["left"]).free
    assert closed.check(at["gate"]) == CollisionReport(False, frozenset({"d0"}))
    assert opened.check(at["gate"]).free
    assert opened.check((4.0, 1.2, 0.0)).fixed  # in the wall
    reference = make_reference_checker(
        manifest.workspace, robot, [Obstacle("d0", door, at["closed"])]
    )
    assert reference.check(at["gate"]) == closed.check(at["gate"])


def test_the_maze_example() -> None:
    sink = DiagnosticSink()
    manifest = load_manifest(EXAMPLES / "maze" / "maze.yaml", sink)
    assert manifest is not None and manifest.ok, sink.items
    at = manifest.configurations
    doors = [Obstacle(f"d{k}", manifest.geometry_for(f"d{k}", ["door"]), at[f"d{k}-closed"])
             for k in range(3)]
    checker = make_checker(manifest.workspace, manifest.geometry_for("r1"), doors)
    for name in ("s", "c0", "c1", "c2", "c3"):
        assert checker.check(at[name]).free, name
    assert checker.check(at["d0-closed"]).obstacles == {"d0"}


# -- 3D ------------------------------------------------------------------------------------


def wall_with_hole(trimesh):
    """A wall 10 x 0.5 x 4 m across x = 0 .. 10 at y = 5, with a 2 x 2 m hole at x 4..6, z 0..2."""
    parts = [((0, 4.75, 0), (4, 5.25, 4)), ((6, 4.75, 0), (10, 5.25, 4)),
             ((4, 4.75, 2), (6, 5.25, 4))]
    boxes = []
    for low, high in parts:
        low, high = np.array(low, float), np.array(high, float)
        b = trimesh.creation.box(extents=high - low)
        b.apply_translation((low + high) / 2)
        boxes.append(b)
    return trimesh.util.concatenate(boxes)


@pytest.fixture
def mesh_world(tmp_path: Path):
    trimesh = pytest.importorskip("trimesh")
    pytest.importorskip("fcl")
    wall_with_hole(trimesh).export(tmp_path / "wall.stl")
    trimesh.creation.box(extents=(1.0, 1.0, 1.0)).export(tmp_path / "robot.stl")
    trimesh.creation.box(extents=(2.0, 0.2, 2.0)).export(tmp_path / "door.stl")
    (tmp_path / "w.yaml").write_text(
        "version: 1\nworkspace: {mesh: wall.stl, bounds: [[0, 0, 0], [10, 10, 4]]}\n"
        "types:\n  door: {mesh: door.stl}\n"
        "objects:\n  r: {mesh: robot.stl, motion: {model: se3}}\n"
        "configurations:\n"
        "  through: [5, 5.2, 1, 0, 0, 0, 1]\n"
        "  before: [5, 2, 0.5, 0, 0, 0, 1]\n"
        "  closed: [5, 4.4, 1, 0, 0, 0, 1]\n"
        "  opened: [5, 4.4, 3, 0, 0, 0, 1]\n"
    )
    sink = DiagnosticSink()
    manifest = load_manifest(tmp_path / "w.yaml", sink)
    assert manifest is not None and manifest.ok, sink.items
    return manifest


def test_3d_door_blocking_a_hole(mesh_world) -> None:
    at = mesh_world.configurations
    assert isinstance(mesh_world.workspace, MeshWorkspace)
    robot, door = mesh_world.geometry_for("r"), mesh_world.geometry_for("d", ["door"])
    closed = make_checker(mesh_world.workspace, robot, [Obstacle("d", door, at["closed"])])
    assert isinstance(closed, MeshChecker) and closed.dimension == 3
    assert closed.resolution == pytest.approx(0.1)
    assert closed.check(at["before"]).free  # resting on the floor of the bounds is inside
    assert closed.check(at["through"]) == CollisionReport(False)  # in the hole, past the door
    blocked = (5.0, 4.4, 1.0, 0.0, 0.0, 0.0, 1.0)
    assert closed.check(blocked) == CollisionReport(False, frozenset({"d"}))
    opened = make_checker(mesh_world.workspace, robot, [Obstacle("d", door, at["opened"])])
    assert opened.check(blocked).free and opened.is_free(blocked)
    # A quarter turn about z still fits the hole; the wall and the bounds still stop it.
    turn = (0.0, 0.0, math.sin(math.pi / 8), math.cos(math.pi / 8))
    assert opened.check((5.0, 5.0, 1.0, *turn)).free
    assert opened.check((3.8, 5.0, 1.0, 0, 0, 0, 1)).fixed
    assert opened.check((5.0, 5.0, 3.0, 0, 0, 0, 1)).fixed
    assert opened.check((5.0, 2.0, 0.3, 0, 0, 0, 1)).fixed  # through the floor
    assert opened.check((5.0, 2.0, 50.0, 0, 0, 0, 1)).fixed  # far above
    batch = closed.check_batch([at["before"], blocked, (5.0, 5.0, 3.0, 0, 0, 0, 1)])
    assert batch.reports() == [closed.check(at["before"]), closed.check(blocked),
                               closed.check((5.0, 5.0, 3.0, 0, 0, 0, 1))]


def test_3d_poses_are_checked(mesh_world) -> None:
    checker = make_checker(mesh_world.workspace, mesh_world.geometry_for("r"))
    with pytest.raises(ValueError):
        checker.check((5.0, 2.0, 1.0))
    with pytest.raises(ValueError):
        checker.check((5.0, 2.0, 1.0, 0, 0, 0, 0))
    assert checker.check((5.0, 2.0, 1.0, 0, 0, 0, 2)).free  # normalised


def test_a_3d_obstacle_from_a_footprint(mesh_world) -> None:
    pillar = Obstacle("p", Geometry(footprint=box(1.0, 1.0)), (5.0, 2.0, 0.0, 0, 0, 0, 1))
    checker = make_checker(mesh_world.workspace, mesh_world.geometry_for("r"), [pillar])
    assert checker.check((5.0, 2.5, 1.0, 0, 0, 0, 1)).obstacles == {"p"}
    assert checker.check((5.0, 0.8, 1.0, 0, 0, 0, 1)).free


def test_make_checker_needs_a_loaded_workspace() -> None:
    with pytest.raises(ValueError):
        make_checker(MapWorkspace(None, None, None), Geometry(footprint=ROBOT))
    with pytest.raises(ValueError):
        make_checker(MapWorkspace(None, None, room()), Geometry())


# -- slow ----------------------------------------------------------------------------------


@pytest.mark.slow
def test_agrees_with_the_reference_on_many_poses_of_a_big_robot() -> None:
    rng = np.random.default_rng(11)
    grid = random_map(rng, rows=300, cols=400)
    grid = OccupancyGrid(0.05, grid.origin, grid.cells)
    (x0, y0), (x1, y1) = grid.bounds
    doors = [Obstacle(f"d{k}", DOOR, (float(rng.uniform(x0, x1)), float(rng.uniform(y0, y1)),
                                      float(rng.uniform(-3, 3)))) for k in range(6)]
    fast, exact = checkers(grid, box(3.0, 2.0), doors)
    n = 60000
    poses = np.column_stack([rng.uniform(x0, x1, n), rng.uniform(y0, y1, n),
                             rng.uniform(-4, 4, n)])
    batch = fast.check_batch(poses).reports()
    for pose, got in zip(map(tuple, poses), batch):
        truth = exact.check(pose)
        assert not (truth.fixed and not got.fixed), pose
        assert truth.obstacles <= got.obstacles, pose
        if got != truth:
            assert fast.check_exact(pose) == truth, pose


def test_layer_hit_counts_like_the_runs() -> None:
    grid = random_map(np.random.default_rng(5))
    fast, _ = checkers(grid)
    tables = fast.tables
    rng = np.random.default_rng(6)
    for _ in range(200):
        table = int(rng.integers(tables.count))
        i = int(rng.integers(fast.fixed.window[0], fast.fixed.window[1]))
        j = int(rng.integers(fast.fixed.window[2], fast.fixed.window[3]))
        rows, first, end = tables.runs(table)
        r, c = i + fast.fixed.row0, j + fast.fixed.col0  # the pose's map cell
        count = fast.fixed.count_runs((rows + r, first + c, end + c))
        assert fast.fixed.hit(tables, table, i, j) == (count > 0)
        many = fast.fixed.count_many(tables, np.array([table]), np.array([i]), np.array([j]))
        assert many[0] == count
