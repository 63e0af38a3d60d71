"""`tampddl solve`'s child process: one run of an engine in a process group of its own.

The child starts a new session, so every process it starts (ENHSP's Java, Fast Downward's
translator and search, a `--planner-cmd` binary) is in its process group; at the wall-clock
limit, and when the parent is sent SIGTERM, SIGHUP or SIGINT, the parent kills that whole group,
which also stops planners that ignore time limits, and every process descended from the child
in another group (UP starts ENHSP and Fast Downward in sessions of their own). Should the parent die without a chance to do
so (SIGKILL), a guardian process in the group, holding the read end of a pipe only the parent
writes, sees the pipe close and kills the group. The child sends its statistics as they change,
so that a run killed at the limit still says where its time went. The parent validates what
comes back before printing anything.
"""

from __future__ import annotations

import copy
import multiprocessing
import os
import signal
import threading
import time
from dataclasses import asdict
from typing import Callable

from tampddl.processes import GRACE, kill_tree, wait_for_group
from tampddl.solve.result import TIME_RAN_OUT, Outcome, RunReport, Statistics

PROGRESS_PERIOD = 0.2  # seconds between two looks at the child's statistics
TERMINATING = (signal.SIGTERM, signal.SIGHUP, signal.SIGINT)


class Interrupted(Exception):
    """The parent was sent a terminating signal; the solver's group is already killed."""

    def __init__(self, signum: int):
        super().__init__(signal.Signals(signum).name)
        self.signum = signum
        self.statistics = Statistics()  # the child's last, set once it has been killed


Watch = Callable[[Statistics], None]  # the child calls it with the statistics it updates
DIED = "the solver process died"


def ending(exitcode: int | None) -> str:
    """How a child that sent no report ended: a signal (SIGKILL is what the kernel's
    out-of-memory killer sends, SIGSEGV a crash in z3 or OMPL) or an exit code."""
    if exitcode is None:
        return "still running"
    if exitcode < 0:
        name = signal.Signals(-exitcode).name
        return f"killed by {name}" + (", e.g. out of memory" if name == "SIGKILL" else "")
    return f"exit code {exitcode}"


def run_in_child(work: Callable[[Watch], RunReport], timeout: float | None,
                 show: Watch | None = None) -> RunReport:
    """`work(watch)` returns a RunReport; it runs in a forked child killed at `timeout`.
    Raises Interrupted (after killing the child's group) on SIGTERM, SIGHUP or SIGINT, with
    the child's last statistics. `show`, when given, is called in this process with the
    child's latest statistics at least every PROGRESS_PERIOD, and with the report's."""
    context = multiprocessing.get_context("fork")
    receiver, sender = context.Pipe(duplex=False)
    lifeline_read, lifeline_write = os.pipe()
    child = context.Process(target=child_main, args=(work, sender, lifeline_read,
                                                     lifeline_write), daemon=False)
    started = time.monotonic()
    progress = RunReport(Outcome.TIMEOUT, message=TIME_RAN_OUT)
    previous = install_handlers(child)
    try:
        child.start()
        sender.close()
        os.close(lifeline_read)
        report = receive(receiver, timeout, progress, show)
    except Interrupted as interrupted:
        interrupted.statistics = progress.statistics
        raise
    finally:
        kill_tree(child.pid)
        restore_handlers(previous)
        if child.pid is not None:
            child.join()
            wait_for_group(child.pid)
        os.close(lifeline_write)
        progress.statistics.total_time = time.monotonic() - started
    if report.message == DIED:
        report.message = f"{DIED} ({ending(child.exitcode)})"
    report.statistics.total_time = time.monotonic() - started
    report.solver_pid = child.pid
    return report


def receive(receiver, timeout: float | None, progress: RunReport,
            show: Watch | None = None) -> RunReport:
    """The child's report; `progress`, holding its last statistics, when it does not report
    in time."""
    deadline = None if timeout is None else time.monotonic() + timeout + GRACE
    while True:
        left = None if deadline is None else max(0.0, deadline - time.monotonic())
        # with a display, wake up every period: its clock moves while the figures do not
        wait = left if show is None else min(PROGRESS_PERIOD, PROGRESS_PERIOD if left is None
                                             else left)
        try:
            if not receiver.poll(wait):
                if show is None or (deadline is not None and time.monotonic() >= deadline):
                    return progress
                show(progress.statistics)
                continue
            kind, payload = receiver.recv()
        except EOFError:
            return RunReport(Outcome.ERROR, statistics=progress.statistics, message=DIED)
        if kind == "report":
            if show is not None:
                show(payload.statistics)
            return payload
        progress.statistics = payload
        if show is not None:
            show(payload)


def install_handlers(child) -> dict[int, object] | None:
    """Kill the child's group, then raise Interrupted; only the main thread may do this."""
    if threading.current_thread() is not threading.main_thread():
        return None

    def on_signal(signum: int, frame) -> None:
        kill_tree(child.pid)
        raise Interrupted(signum)

    return {signum: signal.signal(signum, on_signal) for signum in TERMINATING}


def restore_handlers(previous: dict[int, object] | None) -> None:
    for signum, handler in (previous or {}).items():
        signal.signal(signum, handler)


def child_main(work, sender, lifeline_read: int, lifeline_write: int) -> None:
    for signum in TERMINATING:
        signal.signal(signum, signal.SIG_DFL)
    os.setsid()  # a process group of our own, for the parent to kill as one
    os.close(lifeline_write)
    start_guardian(lifeline_read, sender)
    channel = Channel(sender)
    try:
        report = work(channel.watch)
    except MemoryError:
        report = RunReport(Outcome.ERROR, message="out of memory")
    except Exception as error:  # reported by the parent, never as a traceback
        report = RunReport(Outcome.ERROR, message=f"{type(error).__name__}: {error}")
    channel.send("report", report)
    sender.close()


def start_guardian(lifeline: int, sender) -> None:
    """A process in the child's group that kills the group once the parent is gone: the
    pipe's write end, held by the parent only, closes when it dies, however it dies."""
    solver = os.getpid()
    if os.fork() == 0:
        # not the report's pipe: held open here, a solver that dies without a report (the
        # out-of-memory killer, a crash in z3) would look like one still running
        sender.close()
        try:
            while os.read(lifeline, 1):
                pass
            if os.getppid() == solver:
                kill_tree(solver)
            else:  # the solver is gone already (its pid may be reused): only our group
                os.killpg(0, signal.SIGKILL)
        finally:
            os._exit(0)
    os.close(lifeline)


class Channel:
    """The child's end of the pipe, shared by the report and the statistics thread."""

    def __init__(self, connection):
        self.connection = connection
        self.lock = threading.Lock()

    def send(self, kind: str, payload) -> None:
        with self.lock:
            self.connection.send((kind, payload))

    def watch(self, statistics: Statistics) -> None:
        threading.Thread(target=self.stream, args=(statistics,), daemon=True).start()

    def stream(self, statistics: Statistics) -> None:
        """Send a copy of the statistics whenever they have changed."""
        last = None
        while True:
            time.sleep(PROGRESS_PERIOD)
            current = copy.copy(statistics)
            if asdict(current) == last:
                continue
            last = asdict(current)
            try:
                self.send("statistics", current)
            except OSError:  # the parent has stopped listening
                return
