"""The paper's own Doors maps (../shared/reference-data, read in place, never copied),
solved end to end from our problem files, which re-create the original poses and footprints:
robot 2 x 1 m, Reeds-Shepp with a 2 m turning radius, doors 1 x 6 m, door i closed at
(16.3 + 10i, 15), open at (16.3 + 10i, 21), its button at (12.2 + 10i, 15)."""

from __future__ import annotations

from pathlib import Path

import pytest

from tampddl.cli import main

PROJECT = Path(__file__).resolve().parents[1]
MAPS = PROJECT.parent / "shared" / "reference-data" / "tampest-2024" / "benchmarks" / "doors" / \
    "configs" / "2D" / "maps"
pytestmark = pytest.mark.skipif(not MAPS.exists(), reason="../shared/reference-data is absent")


def write_problem(folder: Path, doors: int) -> tuple[Path, Path]:
    (folder / "domain.pddl").write_bytes((PROJECT / "examples" / "doors" / "domain.pddl")
                                         .read_bytes())
    names = [f"d{i}" for i in range(doors)]
    confs = " ".join(f"c{i} o{i}" for i in range(doors))
    init = " ".join(f"(= (door-pose d{i}) c{i}) (= (open-pose d{i}) o{i}) (= (button d{i}) b{i})"
                    for i in range(doors))
    buttons = " ".join(f"b{i}" for i in range(doors))
    (folder / "problem.pddl").write_text(f"""(define (problem paper-doors-{doors}) (:domain doors)
  (:map "manifest.yaml")
  (:objects r1 - robot {' '.join(names)} - door s g {buttons} - robot-conf {confs} - door-conf)
  (:init (= (pose r1) s) {init})
  (:goal (visited g)))""")
    poses = ["  s: [3, 26, -1.5708]", f"  g: [{26 + 10 * (doors - 1)}, 26, 1.5708]"]
    for i in range(doors):
        poses += [f"  b{i}: [{12.2 + 10 * i:.1f}, 15, -1.5708]",
                  f"  c{i}: [{16.3 + 10 * i:.1f}, 15, 0]", f"  o{i}: [{16.3 + 10 * i:.1f}, 21, 0]"]
    (folder / "manifest.yaml").write_text(f"""version: 1
workspace: {{map: {MAPS / f'{doors}.yaml'}}}
types:
  door: {{footprint: [[-0.5, -3], [0.5, -3], [0.5, 3], [-0.5, 3]]}}
objects:
  r1:
    footprint: [[-1, -0.5], [1, -0.5], [1, 0.5], [-1, 0.5]]
    motion: {{model: reeds-shepp, turning_radius: 2.0}}
configurations:
""" + "\n".join(poses) + "\n")
    return folder / "domain.pddl", folder / "problem.pddl"


@pytest.mark.parametrize("doors", [1, pytest.param(2, marks=pytest.mark.slow),
                                   pytest.param(4, marks=pytest.mark.slow)])
def test_paper_doors_map_is_solved_and_validates(tmp_path: Path, capsys, doors: int) -> None:
    domain, problem = write_problem(tmp_path, doors)
    assert main(["lint", str(domain), str(problem), "--fail-on", "error"]) == 0
    plan = tmp_path / "plan"
    status = main(["solve", str(domain), str(problem), "--planner", "tamer", "--timeout", "300",
                   "--plan-file", str(plan), "--paths-file", str(tmp_path / "paths.json")])
    out = capsys.readouterr().out
    assert status == 0, out
    steps = [line for line in plan.read_text().splitlines() if line.startswith("(")]
    assert [s for s in steps if s.startswith("(open")] == [f"(open r1 d{i})" for i in range(doors)]
    assert main(["validate", str(domain), str(problem), str(plan), str(tmp_path / "paths.json")]) == 0
