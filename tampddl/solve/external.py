"""Any IPC-style planner binary as the task planner: `--planner-cmd 'PLANNER {domain}
{problem} {plan}'`. The command runs without a shell in a session of its own, so that on a
time-out the whole process group is killed, and its plan file is read back by name."""

from __future__ import annotations

import os
import shlex
import signal
import subprocess
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

import unified_planning.model as upm
from unified_planning.engines import PlanGenerationResultStatus as Status

from tampddl.lower.pddl import plain_pddl
from tampddl.solve.task_planner import TaskPlanResult

PLACEHOLDERS = ("{domain}", "{problem}", "{plan}")


class PlannerCommandError(ValueError):
    pass


def check_command(template: str) -> list[str]:
    try:
        words = shlex.split(template)
    except ValueError as error:
        raise PlannerCommandError(f"cannot split the planner command: {error}") from None
    missing = [p for p in PLACEHOLDERS if not any(p in w for w in words)]
    if not words or missing:
        raise PlannerCommandError("the planner command must mention " + ", ".join(missing or
                                                                              PLACEHOLDERS))
    return words


@dataclass
class ExternalPlanner:
    template: str
    name: str = "external"
    grounded: bool = True  # plain PDDL without disjunctions over parameters suits any planner
    calls: int = 0

    def solve(self, problem: upm.Problem, timeout: float | None) -> TaskPlanResult:
        start = time.perf_counter()
        self.calls += 1
        plain = plain_pddl(problem)
        with tempfile.TemporaryDirectory(prefix="tampddl-") as folder:
            files = {name: Path(folder) / f"{name}.pddl" for name in ("domain", "problem")}
            files["domain"].write_text(plain.domain)
            files["problem"].write_text(plain.problem)
            plan_file = Path(folder) / "plan"
            command = [w.format(domain=files["domain"], problem=files["problem"], plan=plan_file)
                       for w in check_command(self.template)]
            finished = run_killing_group(command, timeout, cwd=folder)
            elapsed = time.perf_counter() - start
            if not finished:
                return TaskPlanResult(Status.TIMEOUT, None, elapsed)
            plans = sorted(Path(folder).glob("plan*"))  # some planners write plan.1, plan.2
            if not plans:
                return TaskPlanResult(Status.UNSOLVABLE_INCOMPLETELY, None, elapsed)
            return TaskPlanResult(Status.SOLVED_SATISFICING,
                                  plain.read_plan(plans[-1].read_text()), elapsed)


def run_killing_group(command: list[str], timeout: float | None, cwd: str) -> bool:
    """Run to completion (True) or kill the command's whole process group at the time-out."""
    process = subprocess.Popen(command, cwd=cwd, stdin=subprocess.DEVNULL,
                               stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                               start_new_session=True)
    try:
        process.wait(timeout=timeout)
        return True
    except subprocess.TimeoutExpired:
        return False
    finally:
        kill_group(process)


def kill_group(process: subprocess.Popen) -> None:
    """Children the planner left behind (translator, search) go too."""
    try:
        os.killpg(process.pid, signal.SIGKILL)
    except (ProcessLookupError, PermissionError):
        pass
    process.wait()
