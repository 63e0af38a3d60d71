"""Manifest regions: configurations drawn, collision-free and deterministic, that every
command sees as listed ones."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

from tampddl.cli import main
from tampddl.frontend import load
from tampddl.lower.up import lower_to_up
from tampddl.motion.regions import exact_check, inside

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


@pytest.fixture
def park(tmp_path: Path) -> Path:
    """A copy of examples/regions beside the doors map it names."""
    shutil.copytree(EXAMPLES / "regions", tmp_path / "regions")
    doors = tmp_path / "doors"
    doors.mkdir()
    for name in ("doors-1.map.yaml", "doors-1.png"):
        shutil.copy(EXAMPLES / "doors" / name, doors / name)
    return tmp_path / "regions"


def set_region(folder: Path, old: str, new: str) -> None:
    manifest = folder / "park.yaml"
    text = manifest.read_text()
    assert old in text
    manifest.write_text(text.replace(old, new, 1))


def loaded(folder: Path):
    result = load(folder / "domain.pddl", [folder / "park.pddl"])
    assert not result.has_errors, result.diagnostics
    return result.tasks[0]


def draws(folder: Path) -> dict[str, tuple[float, ...]]:
    manifest = loaded(folder).manifest
    return {name: manifest.configurations[name] for name in manifest.drawn}


def test_draws_are_objects_with_coordinates_and_the_region_predicate(park: Path) -> None:
    task = loaded(park)
    assert list(task.manifest.drawn) == ["dock-0", "dock-1", "dock-2"]
    assert all(task.objects[n].type == ("robot-conf",) for n in task.manifest.drawn)
    marked = sorted(v.target.args[0].name for v in task.init
                    if getattr(v.target, "predicate", None) and v.target.predicate.name == "in-dock")
    assert marked == ["dock-0", "dock-1", "dock-2"]
    problem = lower_to_up(task).problem
    objects = {o.name: o for o in problem.all_objects}
    assert tuple(objects["dock-1"].configuration) == task.manifest.configurations["dock-1"]


def test_draws_are_inside_the_region_and_collision_free(park: Path) -> None:
    task = loaded(park)
    region = task.manifest.regions["dock"]
    check = exact_check(task.manifest.workspace,
                        task.manifest.geometry_for("r1", ["robot"]))
    for pose in draws(park).values():
        assert inside(region.area, pose[0], pose[1])
        assert -3.1416 <= pose[2] <= 3.1416
        assert not check(pose).fixed


def test_the_same_seed_gives_the_same_draws_and_another_seed_others(park: Path) -> None:
    first = draws(park)
    assert draws(park) == first
    set_region(park, "count: 3", "count: 3\n    seed: 7")
    assert draws(park).keys() == first.keys() and draws(park) != first


def test_raising_the_count_keeps_the_earlier_draws(park: Path) -> None:
    three = draws(park)
    set_region(park, "count: 3", "count: 6")
    six = draws(park)
    assert len(six) == 6 and {name: six[name] for name in three} == three


def test_a_polygon_region_draws_inside_the_polygon(park: Path) -> None:
    set_region(park, "box: [[21, 20], [28, 28]]", "polygon: [[21, 20], [28, 20], [21, 28]]")
    region = loaded(park).manifest.regions["dock"]
    assert all(inside(region.area, x, y) for x, y, _ in draws(park).values())


@pytest.mark.parametrize("old, new, code", [
    ("box: [[21, 20], [28, 28]]", "box: [[21, 20], [28, 28]]\n    polygon: [[1, 1], [2, 1], [1, 2]]",
     "M002"),
    ("box: [[21, 20], [28, 28]]", "box: [[28, 20], [21, 28]]", "M002"),
    ("count: 3", "count: 0", "M002"),
    ("    box: [[21, 20], [28, 28]]\n", "", "M002"),
    ("for: r1", "for: s", "M014"),
    ("predicate: in-dock", "predicate: visited", "M014"),
    ("count: 3", "count: 3\n    z: 1", "M014"),
    ("type: robot-conf", "type: robot", "M014"),
    ("box: [[21, 20], [28, 28]]", "box: [[15.9, 2], [16.6, 10]]", "M013"),
])
def test_a_broken_region_is_diagnosed(park: Path, old: str, new: str, code: str) -> None:
    set_region(park, old, new)
    result = load(park / "domain.pddl", [park / "park.pddl"])
    assert code in {d.code for d in result.diagnostics if d.is_error}, result.diagnostics


def test_a_draw_named_as_a_written_object_is_diagnosed(park: Path) -> None:
    problem = park / "park.pddl"
    problem.write_text(problem.read_text().replace("s - robot-conf", "s dock-1 - robot-conf"))
    set_region(park, "s: [3, 26, -1.5708]", "s: [3, 26, -1.5708]\n  dock-1: [3, 20, 0]")
    result = load(park / "domain.pddl", [problem])
    (clash,) = [d for d in result.diagnostics if d.code == "M014"]
    assert "dock-1" in clash.message
    assert result.tasks[0].manifest.configurations["dock-1"] == (3.0, 20.0, 0.0)


def solve(folder: Path, out: Path) -> str:
    plan = out / "plan.txt"
    status = main(["solve", str(folder / "domain.pddl"), str(folder / "park.pddl"),
                   "--timeout", "120", "--plan-file", str(plan), "--quiet"])
    assert status == 0
    assert main(["validate", str(folder / "domain.pddl"), str(folder / "park.pddl"),
                 str(plan)]) == 0
    return plan.read_text()


def test_a_problem_whose_goal_places_come_from_a_region_solves(park: Path, tmp_path) -> None:
    assert "(move r1 s dock-" in solve(park, tmp_path)


@pytest.mark.slow
def test_the_same_seed_gives_the_same_plan(park: Path, tmp_path: Path) -> None:
    (tmp_path / "a").mkdir()
    (tmp_path / "b").mkdir()
    assert solve(park, tmp_path / "a") == solve(park, tmp_path / "b")


@pytest.mark.slow
def test_counts_3_and_6_both_solve(park: Path, tmp_path: Path) -> None:
    (tmp_path / "3").mkdir()
    (tmp_path / "6").mkdir()
    solve(park, tmp_path / "3")
    set_region(park, "count: 3", "count: 6")
    assert "dock-" in solve(park, tmp_path / "6")


def test_hover_on_a_draw_names_its_region_and_goes_to_it(park: Path) -> None:
    from tampddl.lsp.navigation import object_

    task = loaded(park)
    found = object_(task, "dock-2")
    assert "drawn from region `dock`" in found.geometry
    assert found.manifest.span == task.manifest.key_span_of("regions", "dock")
