"""Plain PDDL for any IPC planner: written by `convert --to pddl`, solved by the Fast Downward
driver that up-fast-downward ships, run as an external command, and read back."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest
import up_fast_downward

from tampddl.cli import main
from tampddl.frontend import load
from tampddl.lower.pddl import lower_to_pddl
from tampddl.lower.up import lower_to_up
from tampddl.abstraction.problem import Refinements
from tampddl.abstraction.refinements import explanations_from_json

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
FAST_DOWNWARD = Path(up_fast_downward.__file__).parent / "downward" / "fast-downward.py"
BLOCKED = [{"movable": "r1", "start": start, "reached": [], "sigma": ["b1", "g"],
            "omega": [["d0", "c0"]]} for start in ("s", "b0")]


def doors_problem():
    task = load(EXAMPLES / "doors" / "domain.pddl", [EXAMPLES / "doors" / "doors-2.pddl"]).tasks[0]
    return lower_to_up(task).problem


def fast_downward(folder: Path) -> str:
    plan = folder / "plan"
    subprocess.run([sys.executable, str(FAST_DOWNWARD), "--plan-file", str(plan),
                    str(folder / "domain.pddl"), str(folder / "problem.pddl"),
                    "--search", "lazy_greedy([ff()], preferred=[ff()])"],
                   check=True, capture_output=True, timeout=120)
    return plan.read_text()


def steps(plan) -> list[str]:
    return [f"{a.action.name}({', '.join(map(str, a.actual_parameters))})" for a in plan.actions]


def test_plain_pddl_has_no_motion_and_no_object_fluents() -> None:
    plain = lower_to_pddl(doors_problem())
    assert "path" not in plain.domain and ":object-fluents" not in plain.domain
    assert "(pose ?r - robot ?robot-conf - robot-conf)" in plain.domain


def test_external_fast_downward_plan_maps_back(tmp_path: Path) -> None:
    plain = lower_to_pddl(doors_problem())
    plain.write(tmp_path)
    assert steps(plain.read_plan(fast_downward(tmp_path))) == ["move(r1, s, g)"]


def test_injected_refinements_change_the_plan(tmp_path: Path) -> None:
    problem = doors_problem()
    refinements = Refinements()
    for explanation in explanations_from_json(BLOCKED, problem):
        refinements.add(explanation)
    plain = lower_to_pddl(problem, refinements)
    plain.write(tmp_path)
    plan = steps(plain.read_plan(fast_downward(tmp_path)))
    assert "open(r1, d0)" in plan and "move(r1, s, g)" not in plan


PROVEN = [{"movable": "r1", "start": "s", "reached": [], "sigma": ["b1", "g"],
           "omega": [["d0", "c0"]], "starts": ["b0", "s"]}]


def test_a_proven_refinement_from_a_file_covers_both_starts(tmp_path: Path) -> None:
    """One proven refinement (the form `solve` learns from a disconnection proof) does what
    the two sampled ones of BLOCKED do."""
    problem = doors_problem()
    refinements = Refinements()
    for explanation in explanations_from_json(PROVEN, problem):
        refinements.add(explanation)
    plain = lower_to_pddl(problem, refinements)
    plain.write(tmp_path)
    plan = steps(plain.read_plan(fast_downward(tmp_path)))
    assert "move(r1, s, g)" not in plan
    to_goal = next(i for i, step in enumerate(plan) if step.endswith(", g)"))
    assert "open(r1, d0)" in plan[:to_goal]  # from s or b0, only once d0 is open


def test_convert_to_pddl_command_writes_three_files_once(tmp_path: Path, capsys) -> None:
    refinements = tmp_path / "refinements.json"
    refinements.write_text(json.dumps(BLOCKED))
    args = ["convert", str(EXAMPLES / "doors" / "domain.pddl"),
            str(EXAMPLES / "doors" / "doors-2.pddl"), "--to", "pddl", "-o", str(tmp_path / "out"),
            "--refinements", str(refinements)]
    assert main(args) == 0
    written = sorted(p.name for p in (tmp_path / "out").iterdir())
    assert written == ["domain.pddl", "names.json", "problem.pddl"]
    assert "open" in fast_downward(tmp_path / "out")
    assert main(args) == 2  # nothing is replaced without --force
    assert "--force" in capsys.readouterr().err
    assert main(args + ["--force"]) == 0


@pytest.mark.parametrize("text", ["[{", '[{"movable": "r9", "start": "s", "reached": [], '
                                  '"sigma": [], "omega": []}]', '{"a": 1}'])
def test_a_bad_refinements_file_is_x002(tmp_path: Path, capsys, text: str) -> None:
    refinements = tmp_path / "r.json"
    refinements.write_text(text)
    status = main(["convert", str(EXAMPLES / "doors" / "domain.pddl"),
                   str(EXAMPLES / "doors" / "doors-2.pddl"), "--to", "pddl",
                   "--refinements", str(refinements)])
    assert status == 2 and "X002" in capsys.readouterr().err


def test_external_planner_command_solves_the_abstract_problem() -> None:
    from tampddl.abstraction.problem import abstract_problem
    from tampddl.solve.external import ExternalPlanner

    problem = doors_problem()
    planner = ExternalPlanner(f"{sys.executable} {FAST_DOWNWARD} --plan-file {{plan}} "
                              "{domain} {problem} --search 'lazy_greedy([ff()], preferred=[ff()])'")
    result = planner.solve(abstract_problem(problem, Refinements()), timeout=60)
    assert result.status.name == "SOLVED_SATISFICING"
    assert steps(result.plan) == ["move(r1, s, g)"]


def test_external_planner_is_killed_with_its_children_at_the_time_out(tmp_path: Path) -> None:
    import time

    from tampddl.abstraction.problem import abstract_problem
    from tampddl.solve.external import ExternalPlanner

    marker = tmp_path / "child.pid"
    script = tmp_path / "slow_planner.sh"  # a planner that forks a child and never finishes
    script.write_text(f"#!/bin/sh\nsleep 60 &\necho $! > {marker}\nwait\n")
    script.chmod(0o755)
    planner = ExternalPlanner(f"{script} {{domain}} {{problem}} {{plan}}")
    started = time.monotonic()
    result = planner.solve(abstract_problem(doors_problem(), Refinements()), timeout=1)
    assert result.status.name == "TIMEOUT" and time.monotonic() - started < 10
    child = int(marker.read_text())
    time.sleep(0.2)
    assert not running(child)


def running(pid: int) -> bool:
    """Alive and not a zombie (an orphan's zombie lingers until PID 1 reaps it)."""
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except (FileNotFoundError, ProcessLookupError):
        return False
    return state != "Z"


def test_a_planner_command_without_placeholders_is_rejected() -> None:
    from tampddl.solve.external import PlannerCommandError, check_command

    with pytest.raises(PlannerCommandError):
        check_command("planner domain.pddl problem.pddl")
