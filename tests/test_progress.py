"""`tampddl solve`'s progress on standard error: the live line and `-v`'s lines from given
statistics, and end to end on doors-2 (standard output unchanged, the line erased)."""

from __future__ import annotations

import io
import os
import pty
import subprocess
import sys
import time
from pathlib import Path

import pytest

from tampddl.cli import main
from tampddl.commands.progress import CLEAR, Display, call_line, engine_label, progress_line
from tampddl.solve.result import Statistics
from tampddl.solve.tampest.search import TampestStatistics

DOORS = Path(__file__).resolve().parents[1] / "examples" / "doors"
DOORS_2 = [str(DOORS / "domain.pddl"), str(DOORS / "doors-2.pddl")]


def figures(kind=Statistics, **values) -> Statistics:
    stats = kind(task_planner_calls=3, refinements_learned=2, motion_queries=9,
                 motion_proofs=2, motion_searches=4, motion_failed_searches=1, cache_hits=2)
    for name, value in values.items():
        setattr(stats, name, value)
    return stats


def test_the_line_of_the_meta_engine() -> None:
    line = progress_line(figures(last_call="plan of 5 steps"), engine_label("tamer", None),
                         12.4, 300.0)
    assert line == ("tampddl: meta-engine, tamer | 3 task-planner calls (last: plan of 5 steps)"
                    " | 2 refinements | motions 9 (2 proven, 4 searched, 1 failed, 2 cached)"
                    " | 12s of 300s, 288s left")


def test_the_line_of_tampest_has_its_horizon_and_checks() -> None:
    stats = figures(TampestStatistics, horizon=7, solver_checks=10)
    line = progress_line(stats, engine_label("tampest", None), 1.0, None)
    assert "| TAMPEST | horizon 7, 10 checks |" in f"| {line[len('tampddl: '):]}"
    assert line.endswith("| 1s")
    # before TAMPEST's first figures arrive the parent holds plain statistics
    assert "horizon 0, 0 checks" in progress_line(Statistics(), "TAMPEST", 0.0, 10.0)


def test_the_time_left_never_goes_below_zero() -> None:
    assert progress_line(Statistics(), "x", 31.0, 30.0).endswith("31s of 30s, 0s left")


def test_a_planner_command_is_named_as_such() -> None:
    assert engine_label("tamer", "fd {domain} {problem} {plan}") == "meta-engine, --planner-cmd"


def test_a_call_line_has_its_outcome_only_when_it_is_the_latest() -> None:
    stats = figures(last_call="no plan (proven)")
    assert call_line(3, stats, 2.25) == ("task-planner call 3: no plan (proven) | 2 refinements"
                                         " | motions 9 (2 proven, 4 searched, 1 failed, "
                                         "2 cached) | 2.2s")
    assert call_line(2, stats, 2.25).startswith("task-planner call 2 | ")
    assert call_line(10, figures(TampestStatistics, task_planner_calls=10,
                                 last_call="plan at horizon 7"), 0.5).startswith(
        "check 10: plan at horizon 7 | ")


def test_the_display_prints_each_call_once_and_erases_its_line() -> None:
    stream = io.StringIO()
    display = Display(stream, "meta-engine, tamer", 300.0, live=True, verbose=True)
    display.show(figures(task_planner_calls=1))
    display.show(figures(task_planner_calls=1))
    display.show(figures(task_planner_calls=3))
    display.erase()
    text = stream.getvalue()
    calls = [line for line in text.replace(CLEAR, "\n").splitlines()
             if line.startswith("tampddl: task-planner call")]
    assert [c.split(" |")[0] for c in calls] == [f"tampddl: task-planner call {n}"
                                                  for n in (1, 2, 3)]
    assert text.endswith(CLEAR) and text.count("3 task-planner calls") == 1


def test_verbose_alone_writes_lines_and_no_live_line() -> None:
    stream = io.StringIO()
    display = Display(stream, "meta-engine, tamer", 300.0, live=False, verbose=True)
    display.show(figures(task_planner_calls=2))
    display.erase()
    assert "\r" not in stream.getvalue() and stream.getvalue().count("\n") == 2


def test_a_hanging_child_is_still_shown_and_stopped_at_its_limit() -> None:
    """The display is called while the figures do not change (its clock moves), sees the
    last figures the child sent, and the run still ends at the limit."""
    from tampddl.commands.child import run_in_child
    from tampddl.solve.result import Outcome

    def work(watch):
        statistics = Statistics()
        watch(statistics)
        statistics.task_planner_calls = 4
        time.sleep(600)

    seen: list[int] = []
    report = run_in_child(work, 1.0, lambda stats: seen.append(stats.task_planner_calls))
    assert report.outcome is Outcome.TIMEOUT and report.statistics.task_planner_calls == 4
    assert seen.count(4) >= 2 and seen[-1] == 4


def solve(capsys, *options: str) -> tuple[int, list[str], str]:
    status = main(["solve", *DOORS_2, *options])
    out, err = capsys.readouterr()
    return status, [line for line in out.splitlines() if not line.startswith("Total time")], err


def test_progress_and_verbose_on_doors_2(capsys) -> None:
    status, plain, err = solve(capsys)
    assert status == 0 and "\r" not in err and "task-planner call" not in err  # no terminal
    status, shown, err = solve(capsys, "--progress", "-v")
    assert status == 0 and shown == plain  # standard output is exactly as without
    calls = int(next(line for line in plain if line.startswith("Task planner calls:"))
                .split()[-1])
    lines = [line for line in err.replace(CLEAR, "\n").splitlines() if line]
    assert [line.split(" |")[0].split(":")[1] for line in lines
            if line.startswith("tampddl: task-planner call ")] == [
        f" task-planner call {n}" for n in range(1, calls + 1)]
    assert any(line.startswith("tampddl: meta-engine, tamer | ") for line in lines)
    assert err.endswith(CLEAR)  # erased before the plan was printed
    status, _, err = solve(capsys, "--progress", "--quiet")
    assert status == 0 and err == ""


@pytest.mark.slow
def test_on_a_terminal_the_line_is_shown_unless_quiet() -> None:
    """Standard error a real pseudo-terminal, standard output a pipe (two processes)."""
    def run(*options: str) -> tuple[str, str]:
        leader, follower = pty.openpty()
        done = subprocess.run([sys.executable, "-m", "tampddl", "solve", *DOORS_2, *options],
                              stdout=subprocess.PIPE, stderr=follower, text=True, timeout=120)
        os.close(follower)
        err = b""
        try:
            while chunk := os.read(leader, 65536):
                err += chunk
        except OSError:  # the terminal's other end is closed: all read
            pass
        os.close(leader)
        assert done.returncode == 0
        return done.stdout, err.decode()

    out, err = run()
    assert "tampddl: meta-engine, tamer | " in err and err.endswith(CLEAR)
    assert "\x1b" not in out and "meta-engine" not in out
    _, quiet = run("--quiet")
    assert "meta-engine" not in quiet
