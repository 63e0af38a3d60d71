"""`tampddl solve`: one run of the meta-engine in a child process of its own.

The child starts a new session, so every process it starts (ENHSP's Java, Fast Downward's
translator and search, a `--planner-cmd` binary) is in its process group; at the wall-clock
limit the parent kills that whole group, which also stops planners that ignore time limits.
The parent validates what comes back before printing anything.
"""

from __future__ import annotations

import multiprocessing
import os
import signal
import time
from dataclasses import dataclass, field

from tampddl.solve.meta import Outcome, Statistics

GRACE = 0.5  # seconds the parent allows past the limit for the child to report


@dataclass
class RunReport:
    """What crosses the process boundary: names only, no UP objects."""

    outcome: Outcome
    steps: list[tuple[str, tuple[str, ...]]] = field(default_factory=list)
    paths: dict[int, list[list[tuple[float, ...]]]] = field(default_factory=dict)
    statistics: Statistics = field(default_factory=Statistics)
    message: str = ""
    solver_pid: int | None = None  # the child, whose process group was killed at the end


def run_in_child(work, timeout: float | None) -> RunReport:
    """`work()` returns a RunReport; it runs in a forked child killed at `timeout`."""
    context = multiprocessing.get_context("fork")
    receiver, sender = context.Pipe(duplex=False)
    child = context.Process(target=child_main, args=(work, sender), daemon=False)
    started = time.monotonic()
    child.start()
    sender.close()
    wait = None if timeout is None else timeout + GRACE
    try:
        if receiver.poll(wait):
            report = receiver.recv()
        else:
            report = RunReport(Outcome.TIMEOUT, message="the time limit ran out")
    except EOFError:
        report = RunReport(Outcome.ERROR, message="the solver process died")
    finally:
        kill_group(child.pid)
        child.join()
    report.statistics.total_time = time.monotonic() - started
    report.solver_pid = child.pid
    return report


def child_main(work, sender) -> None:
    os.setsid()  # a process group of our own, for the parent to kill as one
    try:
        report = work()
    except MemoryError:
        report = RunReport(Outcome.ERROR, message="out of memory")
    except Exception as error:  # reported by the parent, never as a traceback
        report = RunReport(Outcome.ERROR, message=f"{type(error).__name__}: {error}")
    sender.send(report)
    sender.close()


def kill_group(pid: int) -> None:
    try:
        os.killpg(pid, signal.SIGKILL)
    except (ProcessLookupError, PermissionError):
        pass
