"""`solve --explain` and `tampddl explain`: why a run ended as it did, in words, as JSON and
as a picture, on real runs of the walled-in goal (doors-1 with a box of walls round g)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from PIL import Image

from tampddl.cli import main
from tampddl.explain import (START_PART, WALLED_PART, draw_explanation, explanation_document,
                             explanation_lines, failed_motion)
from tampddl.frontend import load
from tampddl.render import TARGET_WIDTH, RenderError

from test_solve import DOORS, walled_in_goal


def run(capsys, *words: str) -> tuple[int, str, str]:
    status = main([str(w) for w in words])
    printed = capsys.readouterr()
    return status, printed.out, printed.err


def pixel(task, picture: Image.Image, x: float, y: float) -> tuple[int, int, int]:
    """The picture's colour at world point (x, y): the map is drawn TARGET_WIDTH wide."""
    (xmin, _), (xmax, ymax) = task.manifest.workspace.grid.bounds
    scale = TARGET_WIDTH / (xmax - xmin)
    return picture.getpixel((round((x - xmin) * scale), round((ymax - y) * scale)))[:3]


def test_solve_explain_png_on_the_walled_in_goal(capsys, tmp_path: Path) -> None:
    folder = walled_in_goal(tmp_path)
    picture = tmp_path / "why.png"
    status, _, err = run(capsys, "solve", folder / "domain.pddl", folder / "doors-1.pddl",
                         "--explain", picture)
    assert status == 11, err
    assert "no plan makes visited(g) true" in err
    assert "the fixed map walls g off from every configuration r1 can reach (b0, s)" in err
    assert err.count("no plan makes visited(g) true") == 1  # the report, not the proof twice
    task = load(folder / "domain.pddl", [folder / "doors-1.pddl"]).tasks[0]
    image = Image.open(picture).convert("RGB")
    inside_box, left_room = pixel(task, image, 27.5, 24.5), pixel(task, image, 5.0, 10.0)
    assert inside_box == WALLED_PART and left_room == START_PART


def test_solve_explain_json_holds_the_proof(capsys, tmp_path: Path) -> None:
    folder = walled_in_goal(tmp_path)
    written = tmp_path / "why.json"
    status, _, _ = run(capsys, "solve", folder / "domain.pddl", folder / "doors-1.pddl",
                       "--explain", written)
    assert status == 11
    document = json.loads(written.read_text())
    assert document["outcome"] == "unsolvable"
    assert document["proof"]["goals"][0]["goal"] == "visited(g)"
    assert document["proof"]["reachable"] == {"r1": ["b0", "s"]}
    assert document["lines"][0].startswith("unsolvable (proven from the map")


def test_a_bad_explain_file_is_refused_before_solving(capsys, tmp_path: Path) -> None:
    folder = walled_in_goal(tmp_path)
    status, out, err = run(capsys, "solve", folder / "domain.pddl", folder / "doors-1.pddl",
                           "--explain", tmp_path / "why.txt")
    assert status == 2
    assert "--explain" in err and "FILE.png or FILE.json" in err
    assert "Task planner calls" not in out  # nothing was solved
    existing = tmp_path / "why.png"
    existing.write_bytes(b"mine")
    status, _, err = run(capsys, "solve", folder / "domain.pddl", folder / "doors-1.pddl",
                         "--explain", existing)
    assert status == 2 and "exists; pass --force" in err
    assert existing.read_bytes() == b"mine"


def test_explain_command_proves_the_walled_in_goal(capsys, tmp_path: Path) -> None:
    folder = walled_in_goal(tmp_path)
    status, out, _ = run(capsys, "explain", folder / "domain.pddl", folder / "doors-1.pddl")
    assert status == 11
    assert "walls g off from every configuration r1 can reach" in out
    assert "walls enclose g: there r1 can only be within x 24.2 to 27.9 m" in out
    status, out, _ = run(capsys, "explain", folder / "domain.pddl", folder / "doors-1.pddl",
                         "--format", "json")
    proof = json.loads(out)["proof"]
    assert status == 11 and proof["goals"][0]["goal"] == "visited(g)"
    assert proof["extents"]["r1"][str(proof["parts"]["r1"]["g"])] == [24.2, 24.1, 27.9, 27.8]


def test_explain_command_says_in_one_line_when_nothing_is_proven(capsys, tmp_path: Path) -> None:
    status, out, _ = run(capsys, "explain", DOORS / "domain.pddl", DOORS / "doors-1.pddl",
                         "--picture", tmp_path / "parts.png")
    assert status == 0
    assert out.splitlines() == ["the map and the task alone do not decide it: no proof that "
                                "no plan exists (solve searches for one)"]
    assert (tmp_path / "parts.png").is_file()


def test_explain_command_refuses_bad_inputs(capsys, tmp_path: Path) -> None:
    domain, problem = DOORS / "domain.pddl", DOORS / "doors-1.pddl"
    assert run(capsys, "explain", domain, problem, tmp_path / "none.json")[0] == 2
    (tmp_path / "list.json").write_text("[1, 2]")
    status, _, err = run(capsys, "explain", domain, problem, tmp_path / "list.json")
    assert status == 2 and "not a statistics file" in err
    status, _, err = run(capsys, "explain", domain, problem, "--picture", tmp_path / "x.gif")
    assert status == 2 and "FILE.png" in err


def test_solve_explain_after_a_time_out_says_what_was_learned(capsys, tmp_path: Path) -> None:
    """Without motion proofs a walled-in goal can only time out; the report says what the
    run learned, its last plan, the motion that broke it and where the time went, and the
    same report comes back from the statistics file."""
    folder = walled_in_goal(tmp_path)
    stats = tmp_path / "stats.json"
    status, _, err = run(capsys, "solve", folder / "domain.pddl", folder / "doors-1.pddl",
                         "--timeout", "3", "--motion-proofs", "off", "--explain",
                         "--stats-file", stats)
    assert status == 23, err
    lines = [line.removeprefix("tampddl: ") for line in err.splitlines()]
    assert "time-out: the time limit ran out before a plan was found" in lines
    learned = next(line for line in lines if line.startswith("learned "))
    assert "0 proven from the map" in learned and "from failed searches" in learned
    assert any(line.startswith("  r1 cannot go from s to g") for line in lines)
    assert any(line.startswith("time: ") and line.endswith(" in all") for line in lines)
    for part in ("task planning:", "motion planning:", "failed searches:", "grounding:",
                 "no-plan checks:"):
        assert any(line.strip().startswith(part) for line in lines), part
    status, out, _ = run(capsys, "explain", folder / "domain.pddl", folder / "doors-1.pddl",
                         stats, "--picture", tmp_path / "why.png")
    assert status == 0 and out.splitlines()[1] == learned
    assert (tmp_path / "why.png").is_file()


# -- the report from a document, without a run ----------------------------------------


def test_a_success_reports_its_time_and_what_it_learned() -> None:
    document = {"outcome": "solved", "planner": "tamer", "total_time": 2.5,
                "task_planning_time": 0.25, "task_planner_calls": 3, "motion_queries": 4,
                "motion_proofs": 2, "motion_proof_time": 0.02, "refinements_learned": 1,
                "learned": ["r1 cannot go from s to g while d0 stands at c0 (proven from the map)"]}
    lines = explanation_lines(document)
    assert lines[0].startswith("solved")
    assert "learned 1 refinement(s): 1 proven from the map, 0 from failed searches" in lines
    assert "  task planning: 0.25 s, 3 call(s)" in lines
    assert "    proofs: 2, 20 ms" in lines
    assert not any(line.startswith("last abstract plan") for line in lines)


def test_an_old_statistics_file_names_its_failure_from_the_words() -> None:
    words = "step 2 (move): r1 from b0 to g: no path found in time"
    assert failed_motion(words) == {"step": 2, "movable": "r1", "through": ["b0", "g"],
                                    "answer": "no path"}
    report = explanation_document({"outcome": "time-out", "last_plan": ["(move r1 b0 g)"],
                                   "last_failure": words})
    assert f"it broke at {words}" in report["lines"]


def test_a_3d_world_is_not_drawn(tmp_path: Path) -> None:
    assert main(["bench", "generate", "maze", "--dim", "3d", "--grid", "small", "-o",
                 str(tmp_path)]) == 0
    problem = tmp_path / (tmp_path / "index.tsv").read_text().splitlines()[1].split("\t")[1]
    task = load(tmp_path / "domain.pddl", [problem]).tasks[0]
    with pytest.raises(RenderError, match="not drawn for a 3D world"):
        draw_explanation(task, {"outcome": "time-out"}, tmp_path / "why.png")
