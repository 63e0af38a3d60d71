"""Timed plan files (the IPC temporal format) and timed paths files, written and read back,
and every kind of bad line named at its file and line."""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest

from tampddl.plan_files import (
    TimedStep, is_timed_plan_file, read_paths, read_plan, read_timed_paths, read_timed_plan,
    timed_paths_document, timed_plan_lines, write_paths, write_plan, write_timed_paths,
    write_timed_plan,
)

STEPS = [TimedStep(5.0, "open", ("r1", "d0"), 2.25), TimedStep(0.0, "move", ("r1", "s", "g"), 12.5),
         TimedStep(0.0, "move", ("r2", "a", "b"), 17.25)]


def test_lines_are_sorted_by_start_then_by_order_with_the_makespan() -> None:
    assert timed_plan_lines(STEPS) == ["0.000: (move r1 s g) [12.500]",
                                       "0.000: (move r2 a b) [17.250]",
                                       "5.000: (open r1 d0) [2.250]",
                                       "; makespan = 17.250"]
    assert timed_plan_lines(STEPS, makespan_comment=False)[-1] == "5.000: (open r1 d0) [2.250]"
    assert STEPS[0].end == 7.25


def test_a_timed_plan_reads_back_as_written(tmp_path: Path) -> None:
    plan = tmp_path / "plan"
    write_timed_plan(plan, STEPS)
    assert read_timed_plan(plan) == sorted(STEPS, key=lambda step: step.start)
    assert is_timed_plan_file(plan)


def test_comments_blank_lines_upper_case_and_spacing_are_read(tmp_path: Path) -> None:
    plan = tmp_path / "plan"
    plan.write_text("; found by a planner\n\n0.5 : ( MOVE R1 S G )  [ 3 ]  ; first\n"
                    "1e1: (Stop R1) [.5]\n", encoding="utf-8")
    assert read_timed_plan(plan) == [TimedStep(0.5, "move", ("r1", "s", "g"), 3.0),
                                     TimedStep(10.0, "stop", ("r1",), 0.5)]


@pytest.mark.parametrize("line", ["(move r1 s g)", "0.0 (move r1 s g) [1]", "0.0: move r1 [1]",
                                  "0.0: () [1]", "0.0: (move (r1)) [1]", "x: (move r1) [1]",
                                  "0.0: (move r1) [1] extra", "0.0: (move r1) [nan]"])
def test_a_malformed_line_is_named_at_its_line(tmp_path: Path, line: str) -> None:
    plan = tmp_path / "plan"
    plan.write_text(f"0.0: (move r1 s g) [1.0]\n{line}\n", encoding="utf-8")
    with pytest.raises(ValueError) as error:
        read_timed_plan(plan)
    assert str(error.value) == (f"{plan}:2: expected `TIME: (action arg ...) [DURATION]`, "
                                f"found `{line}`")


def test_a_step_without_duration_is_named_as_needing_one(tmp_path: Path) -> None:
    plan = tmp_path / "plan"
    plan.write_text("; a comment\n0.0: (move r1 s g)\n", encoding="utf-8")
    with pytest.raises(ValueError, match=rf"^{re.escape(str(plan))}:2: a duration is needed"):
        read_timed_plan(plan)


@pytest.mark.parametrize("line", ["-1.0: (move r1 s g) [2]", "1.0: (move r1 s g) [-2]"])
def test_negative_times_and_durations_are_errors(tmp_path: Path, line: str) -> None:
    plan = tmp_path / "plan"
    plan.write_text(line + "\n", encoding="utf-8")
    with pytest.raises(ValueError, match=rf"^{re.escape(str(plan))}:1: .*negative"):
        read_timed_plan(plan)


def test_timed_and_sequential_plan_files_are_told_apart(tmp_path: Path) -> None:
    sequential, timed, empty = tmp_path / "seq", tmp_path / "timed", tmp_path / "empty"
    write_plan(sequential, [("move", ("r1", "s", "g"))])
    timed.write_text("; makespan first\n\n  0.000: (move r1 s g) [1.000]\n", encoding="utf-8")
    empty.write_text("; nothing\n", encoding="utf-8")
    assert not is_timed_plan_file(sequential) and is_timed_plan_file(timed)
    assert not is_timed_plan_file(empty)
    assert read_plan(sequential) == [("move", ("r1", "s", "g"))]  # unchanged


PATHS = {1: [[(0.0, 0.0, 0.0), (1.0, 0.0, 0.0), (2.0, 0.0, 0.5)]]}
TIMES = {1: [[0.0, 1.0, 2.5]]}


def test_timed_paths_read_back_and_read_paths_reads_them_too(tmp_path: Path) -> None:
    file = tmp_path / "paths.json"
    write_timed_paths(file, STEPS, PATHS, TIMES)
    entry = json.loads(file.read_text(encoding="utf-8"))["2"]
    assert entry["action"] == "(move r1 s g)" and entry["start"] == 0.0
    assert entry["times"] == [[0.0, 1.0, 2.5]]
    assert read_timed_paths(file) == (PATHS, TIMES)
    assert read_paths(file) == PATHS


def test_sequential_paths_are_not_timed_paths(tmp_path: Path) -> None:
    file = tmp_path / "paths.json"
    write_paths(file, [(s.name, s.args) for s in STEPS], PATHS)
    assert read_paths(file) == PATHS
    with pytest.raises(ValueError, match=r"step 2: no list of times per path"):
        read_timed_paths(file)


@pytest.mark.parametrize("times, message", [
    ([[0.0, 1.0]], "path 1 has 2 times for 3 poses"),
    ([[0.0, 1.0, 2.0], [0.0]], "2 lists of times for 1 paths"),
    ([[0.0, 2.0, 1.0]], "non-decreasing"),
    ([[-1.0, 0.0, 1.0]], "non-negative"),
])
def test_times_that_do_not_fit_their_poses_are_errors(tmp_path: Path, times, message) -> None:
    file = tmp_path / "paths.json"
    document = timed_paths_document(STEPS, PATHS, TIMES)
    document["2"]["times"] = times
    file.write_text(json.dumps(document), encoding="utf-8")
    with pytest.raises(ValueError, match=rf"^{re.escape(str(file))}: step 2: .*{message}"):
        read_timed_paths(file)
    with pytest.raises(ValueError, match=message):
        timed_paths_document(STEPS, PATHS, {1: times})
