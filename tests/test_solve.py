"""`tampddl solve` and `validate` end to end, and the `tamp[...]` UP engines, with real
planners (Fast Downward, ENHSP, Tamer), real OMPL and real files."""

from __future__ import annotations

import json
import math
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
import up_fast_downward

from tampddl.cli import main
from tampddl.commands.child import PROGRESS_PERIOD

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
DOORS = EXAMPLES / "doors"
FAST_DOWNWARD = Path(up_fast_downward.__file__).parent / "downward" / "fast-downward.py"
FD_COMMAND = (f"{sys.executable} {FAST_DOWNWARD} --plan-file {{plan}} {{domain}} {{problem}} "
              "--search 'lazy_greedy([ff()], preferred=[ff()])'")


def solve(capsys, domain: Path, problem: Path, *options: str) -> tuple[int, list[str]]:
    status = main(["solve", str(domain), str(problem), *options])
    return status, capsys.readouterr().out.splitlines()


def plan_steps(lines: list[str]) -> list[str]:
    return [line for line in lines if line.startswith("(")]


@pytest.mark.parametrize("planner", ["fast-downward", "enhsp", "tamer", "tamp[enhsp]",
                                     "tamp[enhsp-any]"])
def test_doors_1_is_solved_with_each_task_planner(capsys, planner: str) -> None:
    status, lines = solve(capsys, DOORS / "domain.pddl", DOORS / "doors-1.pddl",
                          "--planner", planner, "--timeout", "120")
    assert status == 0, lines
    assert plan_steps(lines) == ["(move r1 s b0)", "(open r1 d0)", "(move r1 b0 g)"]
    assert "Solution found." in lines and lines[-1] == "tampddl: solved (exit code 0)"


def test_fast_downward_opt_solves_doors_2_without_conditional_effects(capsys) -> None:
    """Object fluents compiled away make conditional effects that LM-cut lacks; they are
    compiled away in turn, and the plan mapped back through both compilations."""
    status, lines = solve(capsys, DOORS / "domain.pddl", DOORS / "doors-2.pddl",
                          "--planner", "fast-downward-opt", "--timeout", "120")
    assert status == 0, lines
    assert plan_steps(lines)[:2] == ["(move r1 s b0)", "(open r1 d0)"]
    assert plan_steps(lines)[-1].endswith(" g)") and len(plan_steps(lines)) == 5


def test_planner_command_around_fast_downward(capsys) -> None:
    status, lines = solve(capsys, DOORS / "domain.pddl", DOORS / "doors-1.pddl",
                          "--planner-cmd", FD_COMMAND, "--timeout", "120")
    assert status == 0, lines
    assert "(open r1 d0)" in plan_steps(lines)


def test_outputs_are_written_and_validate_independently(capsys, tmp_path: Path) -> None:
    files = {name: tmp_path / name for name in ("plan", "paths.json", "stats.json", "plan.png")}
    status, _ = solve(capsys, DOORS / "domain.pddl", DOORS / "doors-1.pddl", "--planner", "tamer",
                      "--plan-file", str(files["plan"]), "--paths-file", str(files["paths.json"]),
                      "--stats-file", str(files["stats.json"]), "--render", str(files["plan.png"]))
    assert status == 0
    plan = files["plan"].read_text().splitlines()
    assert plan[-1] == "; cost = 3 (unit cost)"
    paths = json.loads(files["paths.json"].read_text())
    assert sorted(paths) == ["1", "3"] and paths["1"]["action"] == "(move r1 s b0)"
    assert paths["1"]["paths"][0][0] == pytest.approx([3, 26, -math.pi / 2], abs=1e-3)
    stats = json.loads(files["stats.json"].read_text())
    assert stats["outcome"] == "solved" and stats["task_planner_calls"] >= 2
    assert stats["refinements_learned"] >= 1 and files["plan.png"].stat().st_size > 1000
    args = ["validate", str(DOORS / "domain.pddl"), str(DOORS / "doors-1.pddl"), str(files["plan"])]
    assert main(args + [str(files["paths.json"])]) == 0
    # a path that jumps through the closed door is rejected
    broken = json.loads(files["paths.json"].read_text())
    broken["1"]["paths"][0] = [broken["1"]["paths"][0][0], [26, 26, 1.5708]]
    files["paths.json"].write_text(json.dumps(broken))
    assert main(args + [str(files["paths.json"])]) == 1
    # and a plan that skips opening the door: fine as a task plan, but validate plans its
    # motion itself and the door is proven to block it
    capsys.readouterr()
    files["plan"].write_text("(move r1 s g)\n")
    assert main(args) == 1
    out = capsys.readouterr().out.splitlines()
    assert out == ["invalid: step 1 (move r1): no path from `s` to `g` exists (proven: "
                   "disconnected by d0)",
                   "invalid: 1 steps, 0 motions planned by validate, 0 checked from the paths "
                   "file, 0 states checked"]
    files["plan"].write_text("(open r1 d0)\n")
    assert main(args) == 1  # r1 is not at the button


def test_solve_never_replaces_a_file_without_force(capsys, tmp_path: Path) -> None:
    plan = tmp_path / "plan"
    plan.write_text("mine\n")
    status = main(["solve", str(DOORS / "domain.pddl"), str(DOORS / "doors-1.pddl"),
                   "--plan-file", str(plan)])
    assert status == 2 and plan.read_text() == "mine\n"
    assert f"--plan-file {plan}: exists; pass --force to replace it" in capsys.readouterr().err


def test_force_replaces_every_output(capsys, tmp_path: Path) -> None:
    files = [tmp_path / name for name in ("plan", "paths.json", "stats.json", "plan.gif")]
    for file in files:
        file.write_text("mine\n")
    options = [item for option, file in zip(("--plan-file", "--paths-file", "--stats-file",
                                             "--render"), files) for item in (option, str(file))]
    status, lines = solve(capsys, DOORS / "domain.pddl", DOORS / "doors-1.pddl",
                          "--planner", "fast-downward", "--force", *options)
    assert status == 0, lines
    assert files[0].read_text().startswith("(move r1 s b0)")
    assert json.loads(files[2].read_text())["outcome"] == "solved"
    assert files[3].read_bytes()[:6] == b"GIF89a"


@pytest.mark.parametrize("target", [".", "no-such-dir/plan.txt"])
def test_force_still_refuses_a_folder_or_a_missing_folder(capsys, tmp_path: Path, monkeypatch,
                                                         target: str) -> None:
    monkeypatch.chdir(tmp_path)
    status = main(["solve", str(DOORS / "domain.pddl"), str(DOORS / "doors-1.pddl"),
                   "--force", "--plan-file", target])
    assert status == 2 and f"--plan-file {target}:" in capsys.readouterr().err
    assert list(tmp_path.iterdir()) == []


def test_an_input_error_prints_no_statistics(capsys, workspace) -> None:
    """After the diagnostics, only what Downward Lab reads: `Input error.` and the exit line;
    no block of zero counts."""
    ws = workspace.copy("doors").edit("doors-1.pddl", "(:goal (visited g))", "(:goal (visitd g))")
    status = main(["solve", str(ws.path("domain.pddl")), str(ws.path("doors-1.pddl"))])
    captured = capsys.readouterr()
    assert status == 2 and "N001" in captured.err
    assert captured.out.splitlines() == ["Input error.", "tampddl: error (exit code 2)"]


def test_a_run_prints_its_statistics(capsys) -> None:
    status, lines = solve(capsys, DOORS / "domain.pddl", DOORS / "doors-1.pddl",
                          "--planner", "fast-downward")
    assert status == 0
    assert any(line.startswith("Task planner calls: ") for line in lines)
    assert any(line.startswith("Total time: ") for line in lines)


@pytest.mark.parametrize("option,target", [
    ("--plan-file", "no-such-dir/plan.txt"), ("--paths-file", "a-file/paths.json"),
    ("--stats-file", "."), ("--render", "a-file"), ("--stats-file", "plan.txt")])
def test_every_output_is_checked_before_the_solve(capsys, tmp_path: Path, monkeypatch,
                                                  option: str, target: str) -> None:
    """A folder missing, a file as folder, a folder as file, an existing file, two outputs
    on one file: an input error before any solving, and nothing written."""
    monkeypatch.chdir(tmp_path)
    (tmp_path / "a-file").write_text("mine\n")
    status = main(["solve", str(DOORS / "domain.pddl"), str(DOORS / "doors-1.pddl"),
                   "--plan-file", "plan.txt", option, target])
    captured = capsys.readouterr()
    assert status == 2 and "Input error." in captured.out.splitlines(), captured
    assert plan_steps(captured.out.splitlines()) == [] and f"{option} {target}:" in captured.err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a-file"]
    assert (tmp_path / "a-file").read_text() == "mine\n"


def test_statistics_survive_a_child_that_overruns_its_limit() -> None:
    """The child updates its figures and then hangs (as Tamer does past a time limit): the
    report the parent makes at the limit carries the last figures sent."""
    from tampddl.solve.result import Outcome, Statistics
    from tampddl.commands.child import run_in_child

    def work(watch):
        statistics = Statistics()
        watch(statistics)
        statistics.task_planner_calls, statistics.motion_queries = 17, 37
        time.sleep(600)

    report = run_in_child(work, 1.0)
    assert report.outcome is Outcome.TIMEOUT
    assert (report.statistics.task_planner_calls, report.statistics.motion_queries) == (17, 37)
    assert processes_in_group(report.solver_pid) == []


def test_a_solver_process_that_dies_says_how() -> None:
    """A child killed without a report (as by the out-of-memory killer) is an error whose
    message names the signal, not an empty one."""
    from tampddl.solve.result import Outcome
    from tampddl.commands.child import run_in_child

    def work(watch):
        os.kill(os.getpid(), signal.SIGKILL)

    report = run_in_child(work, 30.0)
    assert report.outcome is Outcome.ERROR
    assert report.message == "the solver process died (killed by SIGKILL, e.g. out of memory)"


def test_same_seed_same_plan_and_paths(capsys, tmp_path: Path) -> None:
    outputs = []
    for run in range(2):
        plan, paths = tmp_path / f"plan{run}", tmp_path / f"paths{run}.json"
        status, _ = solve(capsys, DOORS / "domain.pddl", DOORS / "doors-1.pddl", "--planner",
                          "tamer", "--seed", "7", "--plan-file", str(plan),
                          "--paths-file", str(paths))
        assert status == 0
        outputs.append((plan.read_text(), paths.read_text()))
    assert outputs[0] == outputs[1]


def test_input_errors_exit_2(capsys, tmp_path: Path) -> None:
    broken = tmp_path / "d.pddl"
    broken.write_text("(define (domain d)")
    status, lines = solve(capsys, broken, DOORS / "doors-1.pddl")
    assert status == 2 and "Input error." in lines
    status, _ = solve(capsys, DOORS / "domain.pddl", DOORS / "doors-1.pddl", "--planner", "nope")
    assert status == 2


def walled_in_goal(tmp_path: Path) -> Path:
    """doors-1 with its goal inside a closed box of walls: no motion can ever reach it."""
    for name in ("domain.pddl", "doors-1.pddl", "doors-1.yaml", "doors-1.map.yaml"):
        (tmp_path / name).write_bytes((DOORS / name).read_bytes())
    from PIL import Image, ImageDraw

    image = Image.open(DOORS / "doors-1.png").convert("L")
    draw = ImageDraw.Draw(image)
    gx, gy = 260, 300 - 260  # g at (26, 26) m, 0.1 m per pixel, rows from the top
    draw.rectangle([gx - 25, gy - 25, gx + 25, gy + 25], outline=0, width=3)
    image.save(tmp_path / "doors-1.png")
    return tmp_path


def live_processes() -> list[tuple[int, int, int]]:
    """(pid, parent pid, process group) of every process that is not a zombie."""
    found = []
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            fields = (entry / "stat").read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        if fields[0] != "Z":
            found.append((int(entry.name), int(fields[1]), int(fields[2])))
    return found


def processes_in_group(group: int) -> list[int]:
    return [pid for pid, _, pgrp in live_processes() if pgrp == group]


def wait_until(condition, seconds: float) -> bool:
    """Poll `condition` every 50 ms; whether it held within `seconds`."""
    deadline = time.monotonic() + seconds
    while time.monotonic() < deadline:
        if condition():
            return True
        time.sleep(0.05)
    return condition()


def test_timeout_on_an_unsolvable_instance_kills_everything(capsys, tmp_path: Path,
                                                           monkeypatch) -> None:
    import tampddl.commands.solve as command

    reports = []
    original = command.run_in_child
    monkeypatch.setattr(command, "run_in_child",
                        lambda work, timeout, *show: reports.append(
                            original(work, timeout, *show)) or reports[-1])
    folder = walled_in_goal(tmp_path)
    started = time.monotonic()
    status, lines = solve(capsys, folder / "domain.pddl", folder / "doors-1.pddl",
                          "--planner", "enhsp", "--timeout", "5", "--motion-proofs", "off")
    assert time.monotonic() - started < 7
    assert status == 23, lines  # without proofs a walled-in goal can only time out
    assert plan_steps(lines) == []
    (report,) = reports
    assert report.statistics.task_planner_calls >= 1  # it did try
    assert processes_in_group(report.solver_pid) == []  # ENHSP's Java went with the solver


def solve_with_statistics(capsys, folder: Path, planner: str) -> tuple[int, object, dict]:
    """`solve` of FOLDER/doors-1.pddl: its exit status, what it printed, its statistics."""
    stats = folder / "stats.json"
    status = main(["solve", str(folder / "domain.pddl"), str(folder / "doors-1.pddl"),
                   "--planner", planner, "--timeout", "60", "--stats-file", str(stats),
                   "--force"])
    return status, capsys.readouterr(), json.loads(stats.read_text())


@pytest.mark.parametrize("planner", ["enhsp", "fast-downward", "tamer", "tampest"])
def test_a_walled_in_goal_is_proven_unsolvable(capsys, tmp_path: Path, planner: str) -> None:
    """The map walls the goal off: every planner ends the run as unsolvable (11) before its
    first call, from the proof that no plan exists (`abstraction/no_plan.py`), and says why."""
    status, printed, document = solve_with_statistics(capsys, walled_in_goal(tmp_path), planner)
    assert status == 11, printed
    assert document["task_planner_calls"] == 0 and document["motion_queries"] == 0
    assert document["no_plan_checks"] == 1
    assert document["proof"]["goals"][0]["goal"] == "visited(g)"
    assert "the fixed map walls g off from every configuration r1 can reach (b0, s)" \
        in printed.err
    assert "walls enclose g: there r1 can only be within x 24.2 to 27.9 m, y 24.1 to 27.8 m" in printed.err


def solver_group(parent: int) -> int | None:
    """The solver child of `parent`: the child that leads a process group of its own."""
    for pid, ppid, pgrp in live_processes():
        if ppid == parent and pgrp == pid:
            return pid
    return None


def planner_of(solver: int) -> int | None:
    """ENHSP's Java started by the solver (UP gives it a session of its own)."""
    for pid, ppid, _ in live_processes():
        try:
            if ppid == solver and b"enhsp" in Path(f"/proc/{pid}/cmdline").read_bytes():
                return pid
        except OSError:
            pass
    return None


@pytest.mark.parametrize("signum", [signal.SIGTERM, signal.SIGHUP, signal.SIGINT,
                                    signal.SIGKILL])
def test_a_signal_to_solve_ends_the_solver_and_its_planner(tmp_path: Path, signum) -> None:
    """ENHSP's Java is running when the signal comes; afterwards neither it nor anything of
    the solver's group is left, and the exit status is 128 + the signal's number (SIGKILL:
    the solver's guardian sees the parent gone and ends the rest). The statistics file says
    how far the run got."""
    folder = walled_in_goal(tmp_path)
    stats = tmp_path / "stats.json"
    run = subprocess.Popen([sys.executable, "-m", "tampddl", "solve", str(folder / "domain.pddl"),
                            str(folder / "doors-1.pddl"), "--planner", "enhsp",
                            "--timeout", "120", "--motion-proofs", "off",  # else it ends at once
                            "--stats-file", str(stats)],
                           stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    try:
        assert wait_until(lambda: solver_group(run.pid) is not None, 60)
        group = solver_group(run.pid)
        assert wait_until(lambda: planner_of(group) is not None, 60)
        java = planner_of(group)
        time.sleep(2 * PROGRESS_PERIOD)  # the child has (most likely) streamed its figures
        os.kill(run.pid, signum)
        _, err = run.communicate(timeout=60)
    finally:
        run.kill()
    expected = -signal.SIGKILL if signum == signal.SIGKILL else 128 + signum
    assert run.returncode == expected, err
    gone = lambda: processes_in_group(group) == [] and all(  # noqa: E731
        pid != java for pid, _, _ in live_processes())
    assert wait_until(gone, 10), (processes_in_group(group), java)
    if signum != signal.SIGKILL:
        assert f"stopped by {signal.Signals(signum).name}".encode() in err
        written = json.loads(stats.read_text())
        assert written["outcome"] == "interrupted" and written["planner"] == "enhsp"
        assert written["total_time"] > 0 and "task_planner_calls" in written


INSTANCES = [("doors", "doors-1"), ("doors", "doors-2"), ("doors", "doors-4"), ("maze", "problem")]


@pytest.mark.slow
@pytest.mark.parametrize("planner", ["tamp[fast-downward]", "tamp[enhsp]", "tamp[tamer]", "cmd"])
@pytest.mark.parametrize("folder,problem", INSTANCES)
def test_every_example_with_every_planner(capsys, tmp_path: Path, folder: str, problem: str,
                                          planner: str) -> None:
    domain, instance = EXAMPLES / folder / "domain.pddl", EXAMPLES / folder / f"{problem}.pddl"
    choice = ["--planner-cmd", FD_COMMAND] if planner == "cmd" else ["--planner", planner]
    plan, paths = tmp_path / "plan", tmp_path / "paths.json"
    status, lines = solve(capsys, domain, instance, *choice, "--timeout", "300",
                          "--plan-file", str(plan), "--paths-file", str(paths))
    assert status == 0, lines
    assert main(["validate", str(domain), str(instance), str(plan), str(paths)]) == 0


@pytest.mark.parametrize("line", ["(fly r1 s)", "(move r9 s g)", "(move r1 s)", "(move d0 s g)"])
def test_validate_reports_a_plan_with_wrong_names_or_types(capsys, tmp_path: Path,
                                                          line: str) -> None:
    plan = tmp_path / "plan"
    plan.write_text(line + "\n")
    status = main(["validate", str(DOORS / "domain.pddl"), str(DOORS / "doors-1.pddl"), str(plan)])
    assert status == 1
    assert capsys.readouterr().out.startswith("invalid: task plan: step 1:")


@pytest.mark.slow
@pytest.mark.parametrize("planner", ["enhsp", "tampest"])
def test_timeout_bounds_the_whole_process(tmp_path: Path, planner: str) -> None:
    """--timeout T counts from the process's start, loading and lowering included: the
    process has exited T + 1 s after it started at the latest, and says how long it took."""
    folder = walled_in_goal(tmp_path)
    limit = 6.0
    started = time.monotonic()
    run = subprocess.run([sys.executable, "-m", "tampddl", "solve", str(folder / "domain.pddl"),
                          str(folder / "doors-1.pddl"), "--planner", planner,
                          "--timeout", str(limit), "--motion-proofs", "off"],
                         capture_output=True, text=True, timeout=60)
    wall = time.monotonic() - started
    assert run.returncode == 23, run.stdout + run.stderr
    assert wall <= limit + 1.0
    (total,) = [line for line in run.stdout.splitlines() if line.startswith("Total time:")]
    assert float(total.split()[-1].rstrip("s")) <= wall


def test_a_timeout_spent_while_loading_is_a_time_out_with_its_statistics(capsys,
                                                                        tmp_path: Path):
    """`--timeout` counts from the command's start: when loading alone spends it, no solver
    starts, the exit code is a time-out's and the statistics file is still written."""
    stats = tmp_path / "stats.json"
    status, lines = solve(capsys, EXAMPLES / "doors" / "domain.pddl",
                          EXAMPLES / "doors" / "doors-1.pddl", "--timeout", "0.01",
                          "--stats-file", str(stats))
    assert status == 23, lines
    assert json.loads(stats.read_text())["outcome"] == "time-out"
