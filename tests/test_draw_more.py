"""`solve` draws more from a manifest's regions when no plan came with the draws it has."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import numpy as np
import pytest

from tampddl.bench.draw import write_map
from tampddl.cli import main

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"

# Two rooms, 10 x 5 m at 0.1 m, a wall between them at x = 4.9..5.1 m without a door. The
# region spans both; with seed 30 its first 3 draws are in the right room, where the robot
# (in the left one) cannot go, and the 4th in the left room.
MANIFEST = """version: 1
workspace: {map: rooms.map.yaml}
objects:
  r1:
    footprint: [[-0.3, -0.2], [0.3, -0.2], [0.3, 0.2], [-0.3, 0.2]]
    motion: {model: se2}
configurations:
  s: [2.0, 2.5, 0]
regions:
  spot:
    type: robot-conf
    for: r1
    box: [[1, 1], [9, 4]]
    count: 2
    seed: 30
    predicate: in-dock
"""


@pytest.fixture
def rooms(tmp_path: Path) -> Path:
    walls = np.zeros((50, 100), dtype=bool)  # rows top-down, 0.1 m each
    walls[[0, -1], :] = walls[:, [0, -1]] = True
    walls[:, 49:51] = True
    write_map(walls, tmp_path, "rooms")
    (tmp_path / "rooms.yaml").write_text(MANIFEST)
    shutil.copy(EXAMPLES / "regions" / "domain.pddl", tmp_path / "domain.pddl")
    problem = (EXAMPLES / "regions" / "park.pddl").read_text()
    (tmp_path / "rooms.pddl").write_text(problem.replace('"park.yaml"', '"rooms.yaml"'))
    return tmp_path


def solve(folder: Path, *options: str) -> tuple[int, dict]:
    stats = folder / "stats.json"
    stats.unlink(missing_ok=True)
    status = main(["solve", str(folder / "domain.pddl"), str(folder / "rooms.pddl"),
                   "--timeout", "60", "--stats-file", str(stats), "--quiet", *options])
    return status, json.loads(stats.read_text())


def test_a_placement_that_only_more_draws_give_solves(rooms: Path, capsys) -> None:
    status, stats = solve(rooms, "--plan-file", str(rooms / "plan.txt"))
    assert status == 0
    assert "tampddl: no plan with 2 draws per region; drawing 4" in capsys.readouterr().err
    assert stats["draw_rounds"] >= 2 and stats["draws"] == {"spot": 4}
    assert "(move r1 s spot-3)" in (rooms / "plan.txt").read_text()


def test_no_more_draws_than_max_draws_and_no_claim_beyond_them(rooms: Path, capsys) -> None:
    status, stats = solve(rooms, "--max-draws", "2")
    assert status == 12  # unsolved: more draws could still give a plan
    err = capsys.readouterr().err
    assert "unsolvable with 2 draws per region" in err
    assert "drawing" not in err
    assert stats["outcome"] == "unsolved"
    assert stats["draw_rounds"] == 1 and stats["draws"] == {"spot": 2}


def test_max_draws_is_a_positive_count(rooms: Path, capsys) -> None:
    with pytest.raises(SystemExit) as stopped:
        main(["solve", str(rooms / "domain.pddl"), str(rooms / "rooms.pddl"),
              "--max-draws", "0"])
    assert stopped.value.code == 2
    assert "not a positive whole number" in capsys.readouterr().err
