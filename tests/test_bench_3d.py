"""`tampddl bench generate maze|delivery|rovers --dim 3d`: the 3D worlds lint clean, are the
same bytes from the same seed, every published pose is free in them, their walls agree with
the published COLLADA meshes (../shared/reference-data, skipped when absent), and a 3D
instance solves, validates and renders."""

from __future__ import annotations

import ast
import filecmp
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest
import yaml

from tampddl.cli import main

ROOT = Path(__file__).resolve().parents[1]
BENCHMARKS = ROOT.parent / "shared" / "reference-data" / "tampest-2024" / "benchmarks"
needs_reference = pytest.mark.skipif(not BENCHMARKS.is_dir(),
                                     reason=f"reference data not found at {BENCHMARKS}")
DOMAINS = ["maze", "delivery", "rovers"]
COLLADA = "{http://www.collada.org/2005/11/COLLADASchema}"
CELL = 0.1  # metres


def generate(folder: Path, domain: str, *extra: str) -> int:
    return main(["bench", "generate", domain, "--dim", "3d", "--grid", "small", "-o",
                 str(folder), *extra])


@pytest.fixture(scope="module", params=DOMAINS)
def small_grid(request, tmp_path_factory) -> tuple[str, Path]:
    folder = tmp_path_factory.mktemp(f"{request.param}3d")
    assert generate(folder, request.param) == 0
    return request.param, folder


def problems(folder: Path) -> list[Path]:
    rows = (folder / "index.tsv").read_text().splitlines()[1:]
    return [folder / row.split("\t")[1] for row in rows]


def test_every_small_3d_instance_lints_clean(small_grid) -> None:
    _, folder = small_grid
    found = problems(folder)
    assert len(found) >= 4 and all("3d-" in p.name for p in found)
    done = subprocess.run([sys.executable, "-m", "tampddl", "lint", str(folder / "domain.pddl"),
                           *map(str, found)], capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stdout[-2000:]
    assert done.stdout.strip().endswith("no findings")


def test_same_seed_same_bytes(small_grid, tmp_path: Path) -> None:
    domain, folder = small_grid
    assert generate(tmp_path, domain) == 0
    names = sorted(p.name for p in folder.iterdir())
    assert any(n.endswith(".stl") for n in names)
    match, mismatch, errors = filecmp.cmpfiles(folder, tmp_path, names, shallow=False)
    assert mismatch == [] and errors == [] and len(match) == len(names)


def test_doors_is_2d_only(tmp_path: Path, capsys) -> None:
    assert generate(tmp_path / "out", "doors") == 2
    assert "2D only" in capsys.readouterr().err
    assert not (tmp_path / "out").exists()


def test_every_pose_is_free_for_its_body(small_grid) -> None:
    """Robots at their configurations and doors at theirs touch nothing (FCL, with the
    planning margin): otherwise a motion could not even start."""
    from tampddl.diagnostics import DiagnosticSink
    from tampddl.manifest.loader import load_manifest
    from tampddl.motion.checkers import make_checker

    _, folder = small_grid
    manifest_file = max(folder.glob("*.yaml"), key=lambda p: len(p.read_text()))
    manifest = load_manifest(manifest_file, DiagnosticSink())
    robot = manifest.geometry_for("r1") or manifest.geometry_for("r0", ["rover"])
    door = manifest.geometry_for("d", ["door"])
    robots, doors = make_checker(manifest.workspace, robot), make_checker(manifest.workspace, door)
    for name, pose in manifest.configurations.items():
        if "rovers" in manifest_file.name:
            is_door = name[0] in "co"   # c_i, o_i: door i closed, open
        else:
            is_door = name.endswith(("-closed", "-open"))
        checker = doors if is_door else robots
        assert checker.check(pose).free, f"{manifest_file.name}: {name} at {pose}"


def test_a_3d_problem_renders_from_above(small_grid, tmp_path: Path) -> None:
    from PIL import Image

    _, folder = small_grid
    first = problems(folder)[0]
    out = tmp_path / "top.png"
    assert main(["render", str(folder / "domain.pddl"), str(first), "-o", str(out)]) == 0
    pixels = np.array(Image.open(out).convert("RGB"))
    assert (pixels == 60).all(axis=2).mean() > 0.1      # the walls, projected
    assert (pixels == 255).all(axis=2).mean() > 0.3     # the free space
    coloured = (pixels.max(axis=2) - pixels.min(axis=2)) > 60
    assert coloured.any()                               # a movable or a label in colour


@pytest.mark.parametrize("name,planner", [("maze3d-1-0", "tamer"), ("rovers3d-2-0", "tampest"),
                                          ("delivery3d-1-1000-1", "tamer"),
                                          ("delivery3d-1-1000-1", "tampest")])
def test_small_3d_instances_solve_and_validate(tmp_path: Path, name: str, planner: str) -> None:
    """Seconds each with proofs and routes on the projection (minutes of SE(3) search
    without them, see docs/benchmarks.md)."""
    assert generate(tmp_path, name.split("3d")[0]) == 0
    plan, paths = tmp_path / "plan", tmp_path / "paths.json"
    args = [str(tmp_path / "domain.pddl"), str(tmp_path / f"{name}.pddl")]
    assert main(["solve", *args, "--planner", planner, "--timeout", "600",
                 "--plan-file", str(plan), "--paths-file", str(paths)]) == 0
    assert main(["validate", *args, str(plan), str(paths)]) == 0
    assert main(["render", *args, str(plan), "-o", str(tmp_path / "plan.png")]) == 0


# ------------------------------------------------------------------ against the paper's data


def collada_triangles(path: Path) -> np.ndarray:
    """(N, 3, 3) triangles of a COLLADA file in world coordinates (node matrices applied):
    enough of the format for the published meshes, without pycollada."""
    root = ET.parse(path).getroot()
    geometries = {g.get("id"): g for g in root.iter(COLLADA + "geometry")}
    found: list[np.ndarray] = []

    def triangles_of(geometry) -> np.ndarray:
        mesh = geometry.find(COLLADA + "mesh")
        sources = {s.get("id"): s.find(COLLADA + "float_array")
                   for s in mesh.findall(COLLADA + "source")}
        vertex_source = mesh.find(COLLADA + "vertices").find(COLLADA + "input").get("source")[1:]
        positions = np.array(sources[vertex_source].text.split(), float).reshape(-1, 3)
        out = []
        for tris in mesh.findall(COLLADA + "triangles"):
            inputs = tris.findall(COLLADA + "input")
            stride = max(int(i.get("offset")) for i in inputs) + 1
            offset = next(int(i.get("offset")) for i in inputs if i.get("semantic") == "VERTEX")
            index = np.array(tris.find(COLLADA + "p").text.split(), int).reshape(-1, stride)
            out.append(positions[index[:, offset]].reshape(-1, 3, 3))
        return np.concatenate(out)

    def walk(node, matrix: np.ndarray) -> None:
        local = node.find(COLLADA + "matrix")
        if local is not None:
            matrix = matrix @ np.array(local.text.split(), float).reshape(4, 4)
        for instance in node.findall(COLLADA + "instance_geometry"):
            tris = triangles_of(geometries[instance.get("url")[1:]])
            homogeneous = np.concatenate([tris, np.ones(tris.shape[:2] + (1,))], axis=2)
            found.append((homogeneous @ matrix.T)[..., :3])
        for child in node.findall(COLLADA + "node"):
            walk(child, matrix)

    for scene in root.iter(COLLADA + "visual_scene"):
        for node in scene.findall(COLLADA + "node"):
            walk(node, np.eye(4))
    return np.concatenate(found)


def top_down(triangles: np.ndarray, low: tuple[float, float], shape: tuple[int, int]) -> np.ndarray:
    """Cells (CELL m, row 0 at the top) that some triangle covers, seen from above."""
    from PIL import Image, ImageDraw

    image = Image.new("L", (shape[1], shape[0]), 0)
    draw = ImageDraw.Draw(image)
    top = low[1] + shape[0] * CELL
    for tri in triangles:
        draw.polygon([((x - low[0]) / CELL, (top - y) / CELL) for x, y, _ in tri], fill=1)
    return np.array(image, bool)


def within(a: np.ndarray, b: np.ndarray, cells: int) -> float:
    from scipy.ndimage import binary_dilation

    return float((a & binary_dilation(b, iterations=cells)).sum() / max(1, a.sum()))


def reference(domain: str, stem: str) -> Path:
    folder = "rover" if domain == "rovers" else domain
    return BENCHMARKS / folder / "configs" / "resources" / "3D" / f"{stem}.dae"


def our_walls(domain: str, n: int = 2):
    from tampddl.bench import delivery, maze, rovers, world3d

    world = {"maze": maze.world_3d, "delivery": delivery.world_3d}.get(domain)
    world = world() if world else rovers.world_3d(n)
    return world, world3d.triangles(world.walls)


@needs_reference
@pytest.mark.parametrize("domain,stem,cells", [("maze", "maze", 3), ("delivery", "delivery", 3),
                                               ("rovers", "2rovers", 3), ("rovers", "4rovers", 10)])
def test_walls_agree_with_the_published_meshes(domain: str, stem: str, cells: int) -> None:
    """Seen from above, 99 % of each side's wall cells lie within `cells` cells of the other's,
    and the walls' boxes agree within `cells` cells. Three cells (0.3 m) where the published
    mesh is this layout scaled (Maze, Delivery, 2 rovers): its walls are traced from images
    and their edges wander by up to 0.3 m (at one cell 96-98 % agree); ours are the 2D tables
    placed by one fitted scale, door slides cut 0.1 m aside. The published 4-rover
    mesh is stretched (its columns 37.1 m apart, the 2-rover one's 36.6 m, ours 36.68 m): 1 m
    there; the 10-rover one is 3.9 m wider than ours and not compared."""
    n = int(stem[:-6]) if stem[0].isdigit() else 2
    _, ours = our_walls(domain, n)
    theirs = collada_triangles(reference(domain, stem))
    box_ours = np.array([ours.reshape(-1, 3).min(0), ours.reshape(-1, 3).max(0)])
    box_theirs = np.array([theirs.reshape(-1, 3).min(0), theirs.reshape(-1, 3).max(0)])
    assert np.abs(box_ours - box_theirs).max() <= (cells + 0.5) * CELL, (box_ours, box_theirs)
    low = tuple(box_theirs[0, :2] - 1)
    shape = tuple(int(v) for v in np.ceil((box_theirs[1, :2] - box_theirs[0, :2] + 2) / CELL))[::-1]
    a, b = top_down(ours, low, shape), top_down(theirs, low, shape)
    assert within(a, b, cells) > 0.99 and within(b, a, cells) > 0.99
    shifted = np.roll(a, 20, axis=1)  # the comparison can fail: 2 m off is seen
    assert within(shifted, b, cells) < 0.95


@needs_reference
@pytest.mark.parametrize("domain", DOMAINS)
def test_bodies_have_the_published_sizes(domain: str) -> None:
    from tampddl.bench import world3d

    world, _ = our_walls(domain)
    for body in ("robot", "door"):
        theirs = collada_triangles(reference(domain, body)).reshape(-1, 3)
        ours = world3d.triangles([world.bodies[body]]).reshape(-1, 3)
        assert np.allclose(ours.max(0) - ours.min(0), theirs.max(0) - theirs.min(0), atol=0.01)
        assert np.allclose((ours.max(0) + ours.min(0)) / 2, 0, atol=1e-9)


def published(text: str) -> tuple[float, ...]:
    return tuple(float(v) for v in ast.literal_eval(text))


@needs_reference
@pytest.mark.parametrize("domain", ["maze", "delivery"])
def test_3d_poses_are_the_published_ones(domain: str) -> None:
    """The 3D poses are the 3D section of the same domain.yaml (not the 2D ones scaled)."""
    from tampddl.bench import delivery, maze, world3d

    module = {"maze": maze, "delivery": delivery}[domain]
    setup = yaml.safe_load((BENCHMARKS / domain / "configs" / "domain.yaml").read_text())["3D"]
    assert {d["name"] for d in setup["door_configs"]} == set(module.DOORS_3D)
    for door in setup["door_configs"]:
        closed, opened = module.DOORS_3D[door["name"]]
        assert np.allclose(closed, published(door["close"]))
        assert np.allclose(opened, published(door["open"]))
    assert {c["name"] for c in setup["robot_configs"]} == set(module.ROBOT_CONFS_3D)
    for conf in setup["robot_configs"]:
        x, y = module.ROBOT_CONFS_3D[conf["name"]]
        assert np.allclose(world3d.yaw_pose(x, y, 0, 0),
                           world3d.axis_angle_pose(*published(conf["pose"])))
