"""`tampddl solve --planner pddlstream[:ALGORITHM]`: the problem converted by
`tampddl.lower.pddlstream`, solved by its own `problem.py` in a fresh process and working
directory (PDDLStream keeps global state and files in its working directory between runs).

The process starts a session of its own; at the wall-clock limit its whole process group is
killed (PDDLStream's `max_time` is checked only between its iterations, and Fast Downward runs
as a child process). The plan and paths it writes are read back and validated by the caller.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from tampddl import plan_files
from tampddl.exit_codes import EXIT_OUT_OF_TIME, EXIT_UNSOLVED_INCOMPLETE
from tampddl.processes import GRACE, kill_tree
from tampddl.solve.result import TIME_RAN_OUT, Outcome, RunReport, Statistics

ALGORITHMS = ("adaptive", "incremental", "focused", "binding")
DEFAULT_ALGORITHM = {"derived": "incremental", "fluent": "adaptive"}  # docs/pddlstream.md
DEFAULT_HOME = Path.home() / ".local" / "share" / "tampddl" / "pddlstream"
INSTALL_HINT = ("build it with `make pddlstream` in tampddl's source tree (docs/pddlstream.md) "
                "and set PDDLSTREAM_HOME to the folder it was built in")


def pddlstream_home() -> Path:
    """Where PDDLStream is looked for: $PDDLSTREAM_HOME, else the default of `make pddlstream`."""
    return Path(os.environ.get("PDDLSTREAM_HOME") or DEFAULT_HOME)


def missing_pddlstream() -> str | None:
    """Why PDDLStream cannot be used, or None when it is there and built."""
    home = pddlstream_home()
    if not (home / "pddlstream" / "algorithms" / "meta.py").is_file():
        return f"PDDLStream is not installed in {home}; {INSTALL_HINT}"
    if not (home / "downward" / "builds" / "release" / "bin").is_dir():
        return f"PDDLStream's Fast Downward is not built in {home}; {INSTALL_HINT}"
    return None


def parse_planner(name: str) -> str | None:
    """`pddlstream` or `pddlstream:ALGORITHM` -> the algorithm ("" for the default), or None
    when `name` is not a PDDLStream planner."""
    if name == "pddlstream":
        return ""
    if name.startswith("pddlstream:"):
        return name.split(":", 1)[1]
    return None


def run_pddlstream(converted, algorithm: str, timeout: float, motion_timeout: float,
                   seed: int, proofs: str = "on") -> RunReport:
    """Write the converted problem (a `PddlStreamProblem`) to a scratch folder, run its
    problem.py there under `timeout`, and read back the results."""
    started = time.monotonic()
    folder = Path(tempfile.mkdtemp(prefix="tampddl-pddlstream-"))
    encoding = converted.encoding
    try:
        converted.write(folder / "problem")
        command = [sys.executable, str(folder / "problem" / "problem.py"),
                   "--algorithm", algorithm or DEFAULT_ALGORITHM[encoding],
                   "--max-time", f"{timeout:g}", "--motion-timeout", f"{motion_timeout:g}",
                   "--seed", str(seed), "--motion-proofs", proofs, "--plan-file", str(folder / "plan"),
                   "--paths-file", str(folder / "paths.json"),
                   "--stats-file", str(folder / "stats.json")]
        status, pid, log = run_killed_at(command, folder, timeout + GRACE, seed)
        report = read_report(folder, status, log)
        report.solver_pid = pid
    finally:
        shutil.rmtree(folder, ignore_errors=True)
    report.statistics.total_time = time.monotonic() - started
    return report


def run_killed_at(command: list[str], folder: Path, limit: float,
                  seed: int) -> tuple[int | None, int, str]:
    """(exit status or None at the time limit, the process id = its group, its output)."""
    env = {**os.environ, "PDDLSTREAM_HOME": str(pddlstream_home()), "PYTHONHASHSEED": str(seed)}
    log_path = folder / "log"
    with open(log_path, "wb") as log:
        process = subprocess.Popen(command, cwd=folder, env=env, stdout=log,
                                   stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL,
                                   start_new_session=True)
        try:
            status = process.wait(limit)
        except subprocess.TimeoutExpired:
            status = None
        finally:
            kill_tree(process.pid)  # Fast Downward and anything else it left behind
            process.wait()
    return status, process.pid, log_path.read_text(encoding="utf-8", errors="replace")


def read_report(folder: Path, status: int | None, log: str) -> RunReport:
    statistics = Statistics()
    stats_file = folder / "stats.json"
    if stats_file.is_file():
        counts = json.loads(stats_file.read_text())
        statistics.motion_queries = counts["motion_calls"] + counts["tests"]
        statistics.motion_searches = counts["motion_calls"] - counts["motion_failures"]
        statistics.motion_failed_searches = counts["motion_failures"]
        statistics.motion_planning_time = counts["motion_time"] + counts["test_time"]
    if status is None or status == EXIT_OUT_OF_TIME:
        return RunReport(Outcome.TIMEOUT, statistics=statistics,
                         message=TIME_RAN_OUT)
    if status == EXIT_UNSOLVED_INCOMPLETE:
        return RunReport(Outcome.UNSOLVED, statistics=statistics,
                         message="PDDLStream gave up without a plan (not a proof)")
    if status != 0 or not (folder / "plan").is_file():
        tail = " | ".join(log.strip().splitlines()[-3:])
        return RunReport(Outcome.ERROR, statistics=statistics,
                         message=f"PDDLStream's run failed (exit status {status}): {tail}")
    steps = plan_files.read_plan(folder / "plan")
    paths = plan_files.read_paths(folder / "paths.json")
    return RunReport(Outcome.SOLVED, steps, paths, statistics)

