"""Temporal TAMP: durative actions whose `(over all (path ...))` motions take time, solved by
the temporal meta-engine over Tamer (real OMPL, real files), and `validate` on timed plans:
a move shorter than its path's time, a robot in the doorway after the door closed, and two
robots that meet are each rejected."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from tampddl import plan_files
from tampddl.cli import main

TIMED = Path(__file__).resolve().parents[1] / "examples" / "timed"
DOMAIN = TIMED / "domain.pddl"


def solve(capsys, tmp_path: Path, problem: str, *options: str):
    plan, paths = tmp_path / f"{problem}.plan", tmp_path / f"{problem}.json"
    status = main(["solve", str(DOMAIN), str(TIMED / f"{problem}.pddl"), "--plan-file",
                   str(plan), "--paths-file", str(paths), "--timeout", "120", *options])
    captured = capsys.readouterr()
    return status, captured.out.splitlines(), captured.err, plan, paths


@pytest.fixture(scope="module", params=["tamer", "kairos"])
def hold_door(tmp_path_factory, request):
    """hold-door solved by each temporal planner."""
    folder = tmp_path_factory.mktemp(f"hold-door-{request.param}")
    plan, paths = folder / "plan", folder / "paths.json"
    status = main(["solve", str(DOMAIN), str(TIMED / "hold-door.pddl"), "--plan-file",
                   str(plan), "--paths-file", str(paths), "--timeout", "120", "--planner",
                   request.param])
    assert status == 0
    return plan, paths


def validate(problem: str, plan: Path, paths: Path) -> int:
    return main(["validate", str(DOMAIN), str(TIMED / f"{problem}.pddl"), str(plan),
                 str(paths)])


def test_hold_door_moves_r2_while_r1_holds_the_door(hold_door, capsys) -> None:
    plan, paths = hold_door
    steps = {s.name: s for s in plan_files.read_timed_plan(plan) if s.name == "hold"}
    moves = [s for s in plan_files.read_timed_plan(plan) if s.args[0] == "r2"]
    (hold,), (move,) = steps.values(), moves
    assert hold.start < move.start and move.end < hold.end  # required concurrency
    assert validate("hold-door", plan, paths) == 0
    assert capsys.readouterr().out.startswith("valid: 3 steps")
    timed = json.loads(paths.read_text())
    assert all("times" in entry for entry in timed.values())


def test_sequential_planners_say_it_needs_a_temporal_one(capsys, tmp_path: Path) -> None:
    for planner in ("fast-downward", "tampest"):
        status, _, err, plan, _ = solve(capsys, tmp_path, "hold-door", "--planner", planner)
        assert status == 2 and not plan.exists()
        (line,) = err.splitlines()
        assert "sequential" in line and "needs a temporal" in line and "tamer" in line


def edited(plan: Path, target: Path, who: str, start: float | None = None,
           duration: float | None = None) -> Path:
    steps = [plan_files.TimedStep(start if s.args[0] == who and start is not None else s.start,
                                  s.name, s.args,
                                  duration if s.args[0] == who and duration is not None
                                  else s.duration)
             if s.name == "move" else s for s in plan_files.read_timed_plan(plan)]
    plan_files.write_timed_plan(target, steps)
    return target


def test_validate_rejects_a_move_shorter_than_its_path(hold_door, tmp_path, capsys) -> None:
    plan, paths = hold_door
    short = edited(plan, tmp_path / "short", "r2", duration=5.0)
    assert validate("hold-door", short, paths) == 1
    out = capsys.readouterr().out
    assert "longer than the step's duration 5.000 s" in out and "(move r2" in out


def test_validate_rejects_a_robot_in_the_doorway_after_the_door_closed(hold_door, tmp_path,
                                                                       capsys) -> None:
    plan, paths = hold_door
    late = edited(plan, tmp_path / "late", "r2", start=30.0)  # the door shuts at about 34
    assert validate("hold-door", late, paths) == 1
    assert "it meets d0, which stands at c0 from 34.0" in capsys.readouterr().out


def straight(x0: float, x1: float) -> list[tuple[float, float, float]]:
    count = round(abs(x1 - x0) / 0.2)
    return [(x0 + (x1 - x0) * i / count, 2.0, 0.0) for i in range(count + 1)]


def test_validate_rejects_two_robots_that_meet(tmp_path, capsys) -> None:
    steps = [plan_files.TimedStep(0.0, "move", ("r1", "w", "e"), 24.0),
             plan_files.TimedStep(0.0, "move", ("r2", "e", "w"), 24.0)]
    paths = {0: [straight(1.5, 12.5)], 1: [straight(12.5, 1.5)]}
    times = {k: [[24.0 * i / (len(p[0]) - 1) for i in range(len(p[0]))]] for k, p in paths.items()}
    plan_files.write_timed_plan(tmp_path / "plan", steps)
    plan_files.write_timed_paths(tmp_path / "paths.json", steps, paths, times)
    assert validate("two-robots", tmp_path / "plan", tmp_path / "paths.json") == 1
    out = capsys.readouterr().out
    assert "steps 1 and 2: r1 and r2 meet at" in out
    # one after the other they never meet in motion; r1 then drives into r2, which stands
    later = [steps[0], plan_files.TimedStep(24.01, "move", ("r2", "e", "w"), 24.0)]
    plan_files.write_timed_plan(tmp_path / "apart", later)
    assert validate("two-robots", tmp_path / "apart", tmp_path / "paths.json") == 1
    out = capsys.readouterr().out
    assert " meet at " not in out and "step 1 (move r1): the path at" in out \
        and "collides with r2" in out


def test_the_door_that_closes_at_25_s_is_passed_before(capsys, tmp_path: Path) -> None:
    status, lines, _, plan, paths = solve(capsys, tmp_path, "deadline")
    assert status == 0, lines
    (move,) = plan_files.read_timed_plan(plan)
    assert move.end < 25
    assert validate("deadline", plan, paths) == 0


@pytest.mark.slow
def test_two_robots_swap_through_the_bay_and_validate(capsys, tmp_path: Path) -> None:
    status, lines, _, plan, paths = solve(capsys, tmp_path, "two-robots")
    assert status == 0, lines
    assert validate("two-robots", plan, paths) == 0


def test_motion_time_needs_a_motion_and_a_top_speed(tmp_path: Path, capsys) -> None:
    text = DOMAIN.read_text()
    (tmp_path / "domain.pddl").write_text(text.replace(
        ":duration (= ?duration 30)", ":duration (= ?duration (motion-time))"))
    assert main(["lint", str(tmp_path / "domain.pddl")]) == 1
    assert "D004 error: `(motion-time)` is the time of the action's motion, and `hold` has " \
        "none" in capsys.readouterr().out
    for name in ("hold-door.pddl", "hold-door.yaml", "rooms.png", "rooms.map.yaml"):
        (tmp_path / name).write_bytes((TIMED / name).read_bytes())
    (tmp_path / "domain.pddl").write_text(text)
    manifest = tmp_path / "hold-door.yaml"
    manifest.write_text(manifest.read_text().replace(", max_speed: 0.5, max_turn_rate: 1.0", ""))
    assert main(["lint", str(tmp_path / "domain.pddl"), str(tmp_path / "hold-door.pddl")]) == 1
    assert "M016 error: movable `r1` moves in `move`, whose duration is `(motion-time)`" in \
        capsys.readouterr().out


def test_ups_validator_of_timed_plans_checks_the_task_part_too() -> None:
    from unified_planning.plans import ActionInstance

    from tampddl.frontend import load
    from tampddl.lower.up import lower_to_up
    from tampddl.solve.temporal import Scheduled
    from tampddl.validate import Validation
    from tampddl.validate_timed import cross_check

    task = load(DOMAIN, [TIMED / "hold-door.pddl"]).tasks[0]
    problem = lower_to_up(task, define_costs=True).problem
    move, hold = problem.action("move"), problem.action("hold")
    r1, r2, d0, s1, b0, s2, g2 = (problem.object(n) for n in
                                  ("r1", "r2", "d0", "s1", "b0", "s2", "g2"))

    def report(*steps: Scheduled) -> list[str]:
        found = Validation()
        cross_check(problem, list(steps), found)
        return found.problems

    assert report(Scheduled(0.0, ActionInstance(move, (r1, s1, b0)), 4.0),
                  Scheduled(4.01, ActionInstance(hold, (r1, d0)), 30.0),
                  Scheduled(4.02, ActionInstance(move, (r2, s2, g2)), 15.678)) == []
    # r1 holds the button before it stands there
    (problem_found,) = report(Scheduled(0.0, ActionInstance(hold, (r1, d0)), 30.0),
                              Scheduled(0.01, ActionInstance(move, (r2, s2, g2)), 15.678))
    assert problem_found.startswith("task plan: UP's validator of timed plans rejects it")
