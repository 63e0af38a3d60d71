"""`tampddl bench generate`: every instance of the small grids lints clean, output is the same
bytes from the same seed, nothing is replaced without --force, and the drawn worlds agree with
the paper's published data (../shared/reference-data, skipped when absent)."""

from __future__ import annotations

import ast
import filecmp
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml

from tampddl.cli import main

ROOT = Path(__file__).resolve().parents[1]
BENCHMARKS = ROOT.parent / "shared" / "reference-data" / "tampest-2024" / "benchmarks"
needs_reference = pytest.mark.skipif(not BENCHMARKS.is_dir(),
                                     reason=f"reference data not found at {BENCHMARKS}")
DOMAINS = ["doors", "maze", "delivery", "rovers", "rovers-simple", "fetch"]


def generate(folder: Path, domain: str, *extra: str) -> int:
    return main(["bench", "generate", domain, "--grid", "small", "-o", str(folder), *extra])


@pytest.fixture(scope="module", params=DOMAINS)
def small_grid(request, tmp_path_factory) -> tuple[str, Path]:
    folder = tmp_path_factory.mktemp(request.param)
    assert generate(folder, request.param) == 0
    return request.param, folder


def problems(folder: Path) -> list[Path]:
    rows = (folder / "index.tsv").read_text().splitlines()[1:]
    return [folder / row.split("\t")[1] for row in rows]


def test_every_small_instance_lints_clean(small_grid) -> None:
    """In a process of its own: linting these in-process leaves state behind that makes a
    later in-process TAMPEST solve of examples/maze fail (tests/test_tampest.py)."""
    _, folder = small_grid
    found = problems(folder)
    assert len(found) >= 4
    done = subprocess.run([sys.executable, "-m", "tampddl", "lint", str(folder / "domain.pddl"),
                           *map(str, found)], capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stdout[-2000:]
    assert done.stdout.strip().endswith("no findings")


def test_same_seed_same_bytes_other_seed_other_choices(small_grid, tmp_path: Path) -> None:
    domain, folder = small_grid
    assert generate(tmp_path / "again", domain) == 0
    names = sorted(p.name for p in folder.iterdir())
    match, mismatch, errors = filecmp.cmpfiles(folder, tmp_path / "again", names, shallow=False)
    assert mismatch == [] and errors == [] and len(match) == len(names)
    assert generate(tmp_path / "seed1", domain, "--seed", "1") == 0
    assert (tmp_path / "seed1" / "index.tsv").read_text() != (folder / "index.tsv").read_text() \
        or domain in ("doors", "fetch", "rovers")  # Doors' extras depend on the seed, its index
    # not; nothing in Fetch or (IPC) Rovers is random
    if domain == "doors":
        assert (tmp_path / "seed1" / "doors-1-5-5.yaml").read_text() != \
            (folder / "doors-1-5-5.yaml").read_text()


def test_delivery_facts_do_not_depend_on_the_hash_seed() -> None:
    """Two parcels on front spots: their `blocked` facts in one order in every process."""
    code = ("from tampddl.bench.delivery import parcel_facts; "
            "print(parcel_facts({'red0': 'q7', 'red1': 'q5', 'red2': 'q6'}))")
    outputs = {subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                              check=True, env={**os.environ, "PYTHONHASHSEED": str(seed)}).stdout
               for seed in range(4)}
    assert len(outputs) == 1, outputs


def test_nothing_is_replaced_without_force(tmp_path: Path, capsys) -> None:
    (tmp_path / "domain.pddl").write_text("mine")
    assert generate(tmp_path, "doors") == 2
    assert "pass --force" in capsys.readouterr().err
    assert (tmp_path / "domain.pddl").read_text() == "mine"
    assert generate(tmp_path, "doors", "--force") == 0
    assert (tmp_path / "domain.pddl").read_text() != "mine"


def test_bad_outputs_and_3d_doors_are_refused_plainly(tmp_path: Path, capsys) -> None:
    (tmp_path / "file").write_text("x")
    assert generate(tmp_path / "file", "maze") == 2
    assert "not a folder" in capsys.readouterr().err
    assert generate(tmp_path / "out", "doors", "--dim", "3d") == 2
    assert "2D only" in capsys.readouterr().err
    assert not (tmp_path / "out").exists()


def test_paper_grids_have_the_papers_sizes() -> None:
    from tampddl.bench import delivery, doors, maze, rovers

    assert len(doors.GRIDS["paper"]) == 24
    assert len(maze.GRIDS["paper"]) == 100
    assert len(rovers.GRIDS["paper"]) == 25
    assert len(delivery.SETUPS) == 50  # the published grid's parcel setups


def test_fetch_grid_spans_the_sizes_and_every_pose_is_clear(tmp_path: Path) -> None:
    """Every robot configuration is free of the walls and of every box and chair where they
    start and where they go; every box and chair pose is free of the walls."""
    from tampddl.bench import fetch
    from tampddl.frontend import load
    from tampddl.motion.checkers import make_checker
    from tampddl.motion.types import Obstacle

    sizes = fetch.GRIDS["paper"]
    assert len(sizes) == 32 and {b for b, _, _ in sizes} == {1, 2, 3, 4}
    assert {r for _, r, _ in sizes} == {2, 3, 4} and {c for _, _, c in sizes} == {0, 1, 2}
    domain, problem = fetch.write_instance(tmp_path, 4, 3, 2)
    task = load(domain, [problem]).tasks[0]
    manifest = task.manifest
    conf = {name: tuple(values) for name, values in manifest.configurations.items()}
    things = [(f"b{j}", "box", c) for j in range(4) for c in (f"p{j}", f"d{j}")] + \
        [(f"h{i}", "chair", c) for i in range(2) for c in (f"c{i}", f"cd{i}")]
    obstacles = [Obstacle(f"{n}@{c}", manifest.geometry_for(n, [ty]), conf[c])
                 for n, ty, c in things]
    robot = make_checker(manifest.workspace, manifest.geometry_for("r1", ["robot"]), obstacles)
    for name in [n for n in conf if n.startswith(("s", "k"))]:
        assert robot.check(conf[name]).free, (name, robot.check(conf[name]))
    for name, ty, c in things:
        alone = make_checker(manifest.workspace, manifest.geometry_for(name, [ty]))
        assert not alone.check(conf[c]).fixed, (name, c)


def test_a_small_fetch_instance_solves_and_validates(tmp_path: Path) -> None:
    assert generate(tmp_path, "fetch") == 0
    solve_and_validate(tmp_path, "fetch-1b-2r-0c", "tampest")


def test_a_small_doors_instance_solves_and_validates(tmp_path: Path) -> None:
    assert generate(tmp_path, "doors") == 0
    solve_and_validate(tmp_path, "doors-1-0-0", "tamer")


@pytest.mark.slow
@pytest.mark.parametrize("name,planner", [("maze-1-0", "tamer"), ("rovers-2-0", "tampest"),
                                          ("delivery-1-1000-1", "tamer")])
def test_small_instances_of_the_other_domains_solve_and_validate(tmp_path: Path, name: str,
                                                                 planner: str) -> None:
    """A minute or more each on this machine (Maze and Delivery maps are 236 m wide)."""
    assert generate(tmp_path, name.split("-")[0]) == 0
    solve_and_validate(tmp_path, name, planner)


def test_rovers_is_ipcs_domain_with_motion(tmp_path: Path) -> None:
    """IPC's action names and parameter types, a path on navigate and open only, and the
    original setup's objects: n/2 soil and n/2 rock samples, a rover equipped for each."""
    from collections import Counter

    from tampddl.frontend import load

    assert generate(tmp_path, "rovers") == 0
    task = load(tmp_path / "domain.pddl", [tmp_path / "rovers-4-1.pddl"]).tasks[0]
    w = "waypoint"
    ipc = {"navigate": ["rover", w, w], "sample_soil": ["rover", "store", w],
           "sample_rock": ["rover", "store", w], "drop": ["rover", "store"],
           "calibrate": ["rover", "camera", "objective", w],
           "take_image": ["rover", w, "objective", "camera", "mode"],
           "communicate_soil_data": ["rover", "lander", w, w, w],
           "communicate_rock_data": ["rover", "lander", w, w, w],
           "communicate_image_data": ["rover", "lander", "objective", "mode", w, w],
           "open": ["door", "door-conf", "door-conf"]}
    assert set(task.actions) == set(ipc)
    for name, types in ipc.items():
        action = task.actions[name]
        assert [p.type[0] for p in action.parameters] == types, name
        assert len(action.motion) == (name in ("navigate", "open")), name
    facts = Counter(i.target.predicate.name for i in task.init if i.value is True)
    assert facts["at_soil_sample"] == facts["at_rock_sample"] == 2
    assert facts["equipped_for_soil_analysis"] == facts["equipped_for_rock_analysis"] == 2
    assert facts["calibration_target"] == 4 and facts["store_of"] == facts["on_board"] == 4
    problem = (tmp_path / "rovers-4-1.pddl").read_text()
    assert problem.count("high_res)") == 4 + 4   # supported by each camera, the 4 goals


def solve_and_validate(folder: Path, name: str, planner: str) -> None:
    plan, paths = folder / "plan", folder / "paths.json"
    args = [str(folder / "domain.pddl"), str(folder / f"{name}.pddl")]
    assert main(["solve", *args, "--planner", planner, "--timeout", "300",
                 "--plan-file", str(plan), "--paths-file", str(paths)]) == 0
    assert main(["validate", *args, str(plan), str(paths)]) == 0


# ------------------------------------------------------------------ against the paper's data


def black(path: Path) -> np.ndarray:
    from PIL import Image

    return np.array(Image.open(path).convert("L")) == 0


def within(a: np.ndarray, b: np.ndarray, cells: int) -> float:
    """The share of a's wall pixels with a wall pixel of b within `cells` pixels, the maps
    aligned at their origin (bottom left) and cut to the size they share."""
    from scipy.ndimage import binary_dilation

    rows, cols = min(a.shape[0], b.shape[0]), min(a.shape[1], b.shape[1])
    a, b = a[a.shape[0] - rows:, :cols], b[b.shape[0] - rows:, :cols]

    grown = binary_dilation(b, iterations=cells)
    return float((a & grown).sum() / max(1, a.sum()))


def pose(text: str) -> tuple[float, ...]:
    return tuple(float(v) for v in ast.literal_eval(text))


@needs_reference
def test_maze_matches_the_papers_map_and_poses(tmp_path: Path) -> None:
    from tampddl.bench import maze

    assert generate(tmp_path, "maze") == 0
    ours = black(tmp_path / "maze.png")
    theirs = black(BENCHMARKS / "maze" / "configs" / "resources" / "2D" / "maze.png")
    assert abs(ours.shape[0] - theirs.shape[0]) <= 10 and abs(ours.shape[1] - theirs.shape[1]) <= 10
    assert within(ours, theirs, 10) > 0.99 and within(theirs, ours, 10) > 0.99
    setup = yaml.safe_load((BENCHMARKS / "maze" / "configs" / "domain.yaml").read_text())["2D"]
    for door in setup["door_configs"]:
        closed, opened = maze.DOORS[door["name"]]
        assert np.allclose(closed, pose(door["close"])) and np.allclose(opened, pose(door["open"]))
    for conf in setup["robot_configs"]:
        assert np.allclose(maze.ROBOT_CONFS[conf["name"]], pose(conf["pose"]))


@needs_reference
@pytest.mark.parametrize("n", [1, 2, 4, 10])
def test_doors_map_sizes_and_walls_match_the_papers(tmp_path: Path, n: int) -> None:
    from tampddl.bench import doors

    ours = doors.walls(n)
    theirs = black(BENCHMARKS / "doors" / "configs" / "2D" / "maps" / f"{n}.png")
    assert ours.shape == theirs.shape
    # Their walls between rooms are 2 m thick, ours 1 m (centred on the door, with pocket
    # doors, as in the examples), so every wall of theirs lies within 2 m of one of ours.
    assert within(theirs, ours, 20) == 1.0
    assert within(theirs, ours, 5) < 0.9  # the comparison can fail: 0.5 m is not enough


@needs_reference
@pytest.mark.parametrize("n", [2, 4, 10])
def test_rovers_maps_match_the_papers(n: int) -> None:
    """Our columns are 109.6 m apart, as the published maps have them (not the original
    code's 112.25 m): sizes within 1 m and walls within 1 m, on the 10-rover map too."""
    from tampddl.bench import rovers

    ours = rovers.walls(n)
    theirs = black(BENCHMARKS / "rover" / "configs" / "resources" / "2D" / f"{n}rovers.png")
    assert abs(ours.shape[0] - theirs.shape[0]) <= 10 and abs(ours.shape[1] - theirs.shape[1]) <= 10
    assert within(ours, theirs, 10) > 0.99 and within(theirs, ours, 10) > 0.99
    # Each door's closed pose lies in its gap of the published map (the original's did not).
    for i in range(n):
        x, y, _ = rovers.column_poses(i)[f"c{i}"]
        row = theirs.shape[0] - 1 - int(45 / 0.1)
        assert not theirs[row, int(x / 0.1)], f"door {i} at x = {x} is not over a gap"


@needs_reference
@pytest.mark.parametrize("n,margin", [(2, 0), (4, 0), (10, 2)])
def test_rovers_poses_are_free_on_the_papers_maps(n: int, margin: int) -> None:
    """Every waypoint (the rover's 10 x 10 m square) and door pose (20 x 2 m) of the largest
    instance, `margin` cells in from its edges, covers no wall pixel of the published map;
    column 0's poses are the README's. The published 6- to 10-rover maps' bottom wall reaches
    y = 5.0-5.1 m (4.4-4.5 m on the 2- and 4-rover ones, 4.7 m on ours), so the original's
    lower image waypoints (y = 10, the rover down to y = 5) touch it there by a cell."""
    from tampddl.bench import rovers

    theirs = black(BENCHMARKS / "rover" / "configs" / "resources" / "2D" / f"{n}rovers.png")
    poses = yaml.safe_load(rovers.instance(n, 4, 0).manifest)["configurations"]
    assert len(poses) == n * (4 + 4) + 1
    assert poses["s0"] == [20, 120, 0] and poses["c0"] == [56.16, 52, 0]
    assert poses["o0"] == [76.16, 52, 0]
    top = theirs.shape[0]
    for name, (x, y, _) in poses.items():
        hx, hy = (100, 10) if name[0] in "co" else (50, 50)    # half sizes, in cells
        row, col = top - int(round(y / 0.1)), int(round(x / 0.1))
        covered = theirs[row - hy + margin:row + hy - margin, col - hx + margin:col + hx - margin]
        assert not covered.any(), f"{name} at ({x}, {y}) covers a wall"


@needs_reference
def test_delivery_matches_the_papers_map_poses_and_setups(tmp_path: Path) -> None:
    from tampddl.bench import delivery

    assert generate(tmp_path, "delivery") == 0
    ours = black(tmp_path / "delivery.png")
    configs = BENCHMARKS / "delivery" / "configs"
    theirs = black(configs / "resources" / "2D" / "delivery.png")
    assert abs(ours.shape[0] - theirs.shape[0]) <= 10 and abs(ours.shape[1] - theirs.shape[1]) <= 10
    assert within(ours, theirs, 10) > 0.99 and within(theirs, ours, 10) > 0.99
    setup = yaml.safe_load((configs / "domain.yaml").read_text())["2D"]
    for door in setup["door_configs"]:
        closed, opened = delivery.DOORS[door["name"]]
        assert np.allclose(closed, pose(door["close"])) and np.allclose(opened, pose(door["open"]))
    robots = delivery.PICKUPS | delivery.UNLOADS | {"c0": delivery.START}
    for conf in setup["robot_configs"]:
        assert np.allclose(robots[conf["name"]], pose(conf["pose"]))
    published = {tuple(ast.literal_eval(k)) for k in
                 yaml.safe_load((configs / "tests" / "parcels.yaml").read_text())}
    assert set(delivery.SETUPS) == published
