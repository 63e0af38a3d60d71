"""`tampddl bench generate timed-doors` and `timed-delivery`: the grids' sizes, every instance
lints clean, the robots' starts (and goals) are clear of the walls, the closed doors and each
other, and one instance of each solves with robots moving at once and validates from its plan
and paths files."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from tampddl.bench import timed
from tampddl.cli import main
from tampddl.plan_files import read_timed_plan


def generate(folder: Path, grid: str = "paper", domain: str = "timed-doors") -> list[Path]:
    """The grid's problem files, as its index lists them."""
    assert main(["bench", "generate", domain, "--grid", grid, "-o", str(folder)]) == 0
    rows = (folder / "index.tsv").read_text().splitlines()[1:]
    return [folder / row.split("\t")[1] for row in rows]


def tampddl(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "tampddl", *args], capture_output=True,
                          text=True, timeout=600)


def test_grid_is_one_or_two_doors_by_one_to_three_robots() -> None:
    assert timed.GRIDS["paper"] == [(d, r) for d in (1, 2) for r in (1, 2, 3)]


def test_every_instance_lints_clean(tmp_path: Path) -> None:
    """In a process of its own, as tests/test_bench_generate.py lints (state left behind)."""
    found = generate(tmp_path)
    assert [p.stem for p in found] == [f"timed-doors-{d}d-{r}r" for d in (1, 2) for r in (1, 2, 3)]
    done = tampddl("lint", str(tmp_path / "domain.pddl"), *map(str, found))
    assert done.returncode == 0, done.stdout[-2000:]
    assert done.stdout.strip().endswith("no findings")


def test_starts_and_goals_are_clear_of_walls_doors_and_each_other(tmp_path: Path) -> None:
    from tampddl.frontend import load
    from tampddl.motion.checkers import make_checker
    from tampddl.motion.types import Obstacle

    domain, problem = timed.write_instance(tmp_path, 2, 3)
    manifest = load(domain, [problem]).tasks[0].manifest
    conf = {name: tuple(values) for name, values in manifest.configurations.items()}
    robot = manifest.geometry_for("r1", ["robot"])
    doors = [Obstacle(f"d{i}", manifest.geometry_for(f"d{i}", ["door"]), conf[f"c{i}"])
             for i in range(2)]
    for group in (["s1", "s2", "s3"], ["g1", "g2", "g3"]):
        for name in group:
            others = [Obstacle(o, robot, conf[o]) for o in group if o != name]
            check = make_checker(manifest.workspace, robot, doors + others).check(conf[name])
            assert check.free, (name, check)


def lint_delivery(folder: Path, *options: str) -> None:
    found = generate(folder, domain="timed-delivery")
    assert [p.stem for p in found] == [f"timed-delivery-{s}-{r}r" for s in ("1100", "3000")
                                       for r in (1, 2, 3)]
    done = tampddl("lint", *options, str(folder / "domain.pddl"), *map(str, found))
    assert done.returncode == 0, done.stdout[-2000:]
    assert done.stdout.strip().endswith("no findings")


def test_every_timed_delivery_instance_lints_clean(tmp_path: Path) -> None:
    """Maps and manifests checked; the proofs that goals are unreachable are left to the
    slow test below (grounding the Delivery problems takes seconds each)."""
    lint_delivery(tmp_path, "--no-proofs")


@pytest.mark.slow
def test_no_timed_delivery_goal_is_proven_unreachable(tmp_path: Path) -> None:
    lint_delivery(tmp_path)


def test_delivery_starts_are_clear_of_walls_and_each_other(tmp_path: Path) -> None:
    from tampddl.frontend import load
    from tampddl.motion.checkers import make_checker
    from tampddl.motion.types import Obstacle

    domain, problem = timed.write_delivery_instance(tmp_path, (3, 0, 0, 0), 3)
    manifest = load(domain, [problem]).tasks[0].manifest
    conf = {name: tuple(values) for name, values in manifest.configurations.items()}
    robot = manifest.geometry_for("r1", ["robot"])
    starts = ["s1", "s2", "s3"]
    for name in starts:
        others = [Obstacle(o, robot, conf[o]) for o in starts if o != name]
        check = make_checker(manifest.workspace, robot, others).check(conf[name])
        assert check.free, (name, check)


def test_validate_wants_a_timed_plan_for_a_temporal_problem(tmp_path: Path, capsys) -> None:
    domain, problem = timed.write_instance(tmp_path, 1, 1)
    plan = tmp_path / "plan.txt"
    plan.write_text("(move r1 s1 g1)\n", encoding="utf-8")
    assert main(["validate", str(domain), str(problem), str(plan)]) == 2
    assert "a sequential plan file for a temporal problem" in capsys.readouterr().err


@pytest.mark.slow
def test_two_robots_through_one_door_solve_move_at_once_and_validate(tmp_path: Path) -> None:
    """About 10 s: Tamer, and the motions of four steps."""
    domain, problem = timed.write_instance(tmp_path, 1, 2)
    plan, paths = tmp_path / "plan.txt", tmp_path / "paths.json"
    solved = tampddl("solve", str(domain), str(problem), "--timeout", "300", "--plan-file",
                     str(plan), "--paths-file", str(paths))
    assert solved.returncode == 0, solved.stderr[-2000:]
    steps = read_timed_plan(plan)
    assert any(a.start < b.end and b.start < a.end
               for i, a in enumerate(steps) for b in steps[i + 1:]), plan.read_text()
    checked = tampddl("validate", str(domain), str(problem), str(plan), str(paths))
    assert checked.returncode == 0, checked.stdout + checked.stderr
    assert checked.stdout.splitlines()[-1].startswith("valid:")


@pytest.mark.slow
@pytest.mark.xfail(reason="the temporal engine learns the moves' durations a few per task "
                   "planner call and has not finished within 420 s on this instance", strict=True)
def test_two_robots_deliver_two_parcels_and_validate(tmp_path: Path) -> None:
    """Minutes: Kairos (Tamer finds no first plan here), and every duration learned."""
    domain, problem = timed.write_delivery_instance(tmp_path, (1, 1, 0, 0), 2)
    plan, paths = tmp_path / "plan.txt", tmp_path / "paths.json"
    solved = tampddl("solve", str(domain), str(problem), "--planner", "kairos", "--timeout",
                     "540", "--plan-file", str(plan), "--paths-file", str(paths))
    assert solved.returncode == 0, solved.stderr[-2000:]
    checked = tampddl("validate", str(domain), str(problem), str(plan), str(paths))
    assert checked.returncode == 0, checked.stdout + checked.stderr
    assert checked.stdout.splitlines()[-1].startswith("valid:")
