"""`tampddl validate` without a paths file: it plans each motion itself, in the state where
the step starts, and checks the path found; it never calls geometry it did not look at
valid."""

from __future__ import annotations

from pathlib import Path

import pytest

from tampddl.cli import main
from tampddl.exit_codes import EXIT_FINDINGS, EXIT_SUCCESS

DOORS = Path(__file__).resolve().parents[1] / "examples" / "doors"
DOORS_1 = [str(DOORS / "domain.pddl"), str(DOORS / "doors-1.pddl")]
REAL_PLAN = "(move r1 s b0)\n(open r1 d0)\n(move r1 b0 g)\n"


def validate(capsys, tmp_path: Path, plan: str, *options: str) -> tuple[int, list[str]]:
    plan_file = tmp_path / "plan"
    plan_file.write_text(plan)
    status = main(["validate", *DOORS_1, str(plan_file), *options])
    return status, capsys.readouterr().out.splitlines()


def test_the_real_plan_is_valid_with_its_motions_planned(capsys, tmp_path: Path) -> None:
    status, lines = validate(capsys, tmp_path, REAL_PLAN, "--motion-timeout", "5")
    assert status == EXIT_SUCCESS, lines
    assert len(lines) == 1 and lines[0].startswith(
        "valid: 3 steps, 2 motions planned by validate, 0 checked from the paths file, ")


def test_driving_through_the_closed_door_is_proven_invalid(capsys, tmp_path: Path) -> None:
    status, lines = validate(capsys, tmp_path, "(move r1 s g)\n")
    assert status == EXIT_FINDINGS
    assert lines[0] == ("invalid: step 1 (move r1): no path from `s` to `g` exists (proven: "
                        "disconnected by d0)")
    assert lines[-1].startswith("invalid: 1 steps, 0 motions planned by validate")


def test_a_wrong_task_plan_is_reported_before_any_motion(capsys, tmp_path: Path) -> None:
    status, lines = validate(capsys, tmp_path, "(open r1 d0)\n")
    assert status == EXIT_FINDINGS and lines[0].startswith("invalid: task plan: step 1 ")


@pytest.mark.parametrize("seconds", ["0", "-1", "soon", "inf"])
def test_a_motion_timeout_that_is_no_time_is_refused(capsys, tmp_path: Path,
                                                     seconds: str) -> None:
    with pytest.raises(SystemExit) as stopped:
        validate(capsys, tmp_path, REAL_PLAN, "--motion-timeout", seconds)
    assert stopped.value.code == 2
    assert "not a positive number of seconds" in capsys.readouterr().err


def test_motions_neither_given_nor_planned_are_not_shown_valid() -> None:
    """The library call without paths and without a motion planner checks the task plan
    only, and says so: every motion stays unshown, so the plan is not valid."""
    from tampddl.frontend import load
    from tampddl.lower.up import lower_to_up
    from tampddl.validate import validate as check

    task = load(Path(DOORS_1[0]), [Path(DOORS_1[1])]).tasks[0]
    lowered = lower_to_up(task, define_costs=True)
    steps = [("move", ("r1", "s", "b0")), ("open", ("r1", "d0")), ("move", ("r1", "b0", "g"))]
    report = check(lowered.problem, steps, None, task.manifest.workspace, lowered.up_step)
    assert not report.valid and not report.problems
    assert report.unshown == ["step 1 (move r1): no path given, none planned",
                              "step 3 (move r1): no path given, none planned"]


def test_a_path_with_poses_of_the_wrong_size_is_invalid(capsys, tmp_path: Path) -> None:
    """A paths file whose poses have two values for a robot in SE(2): an invalid path, said
    in one line, not an internal error."""
    (tmp_path / "plan").write_text(REAL_PLAN)
    paths = tmp_path / "paths.json"
    paths.write_text('{"1": {"action": "(move r1 s b0)", "paths": [[[3, 26], [12.2, 15]]]},'
                     ' "3": {"action": "(move r1 b0 g)", "paths": [[[12.2, 15], [36, 26]]]}}')
    status = main(["validate", str(DOORS / "domain.pddl"), str(DOORS / "doors-1.pddl"),
                   str(tmp_path / "plan"), str(paths)])
    out = capsys.readouterr().out
    assert status == EXIT_FINDINGS, out
    assert "state 1 has 2 values, not 3" in out
