"""`tampddl solve`: one run of the meta-engine in a child process of its own.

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
from dataclasses import asdict, dataclass, field
from typing import Callable

from tampddl.solve.meta import Outcome, Statistics

GRACE = 0.5  # seconds the parent allows past the limit for the child to report
PROGRESS_PERIOD = 0.2  # seconds between two looks at the child's statistics
TERMINATING = (signal.SIGTERM, signal.SIGHUP, signal.SIGINT)


@dataclass
class RunReport:
    """What crosses the process boundary: names only, no UP objects."""

    outcome: Outcome
    steps: list[tuple[str, tuple[str, ...]]] = field(default_factory=list)
    paths: dict[int, list[list[tuple[float, ...]]]] = field(default_factory=dict)
    statistics: Statistics = field(default_factory=Statistics)
    message: str = ""
    solver_pid: int | None = None  # the child, whose process group was killed at the end
    metric: float | None = None  # the plan's value of the problem's metric, if it has one


class Interrupted(Exception):
    """The parent was sent a terminating signal; the solver's group is already killed."""

    def __init__(self, signum: int):
        super().__init__(signal.Signals(signum).name)
        self.signum = signum


Watch = Callable[[Statistics], None]  # the child calls it with the statistics it updates


def run_in_child(work: Callable[[Watch], RunReport], timeout: float | None) -> RunReport:
    """`work(watch)` returns a RunReport; it runs in a forked child killed at `timeout`.
    Raises Interrupted (after killing the child's group) on SIGTERM, SIGHUP or SIGINT."""
    context = multiprocessing.get_context("fork")
    receiver, sender = context.Pipe(duplex=False)
    lifeline_read, lifeline_write = os.pipe()
    child = context.Process(target=child_main, args=(work, sender, lifeline_read,
                                                     lifeline_write), daemon=False)
    started = time.monotonic()
    previous = install_handlers(child)
    try:
        child.start()
        sender.close()
        os.close(lifeline_read)
        report = receive(receiver, timeout)
    finally:
        kill_tree(child.pid)
        restore_handlers(previous)
        if child.pid is not None:
            child.join()
            wait_for_group(child.pid)
        os.close(lifeline_write)
    report.statistics.total_time = time.monotonic() - started
    report.solver_pid = child.pid
    return report


def receive(receiver, timeout: float | None) -> RunReport:
    """The child's report; its last statistics when it does not report in time."""
    deadline = None if timeout is None else time.monotonic() + timeout + GRACE
    statistics = Statistics()
    while True:
        left = None if deadline is None else max(0.0, deadline - time.monotonic())
        try:
            if not receiver.poll(left):
                return RunReport(Outcome.TIMEOUT, statistics=statistics,
                                 message="the time limit ran out")
            kind, payload = receiver.recv()
        except EOFError:
            return RunReport(Outcome.ERROR, statistics=statistics,
                             message="the solver process died")
        if kind == "report":
            return payload
        statistics = payload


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
    start_guardian(lifeline_read)
    channel = Channel(sender)
    try:
        report = work(channel.watch)
    except MemoryError:
        report = RunReport(Outcome.ERROR, message="out of memory")
    except Exception as error:  # reported by the parent, never as a traceback
        report = RunReport(Outcome.ERROR, message=f"{type(error).__name__}: {error}")
    channel.send("report", report)
    sender.close()


def start_guardian(lifeline: int) -> None:
    """A process in the child's group that kills the group once the parent is gone: the
    pipe's write end, held by the parent only, closes when it dies, however it dies."""
    solver = os.getpid()
    if os.fork() == 0:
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


def kill_tree(root: int | None) -> None:
    """The child, its group and every process descended from it, whatever group it is in:
    UP starts ENHSP and Fast Downward in sessions of their own. Each is stopped first, so
    that none starts another meanwhile, then killed."""
    if root is None:
        return
    me, frozen = os.getpid(), set()
    while new := ({root} | descendants(root)) - frozen - {me}:
        for pid in new:
            send_signal(os.kill, pid, signal.SIGSTOP)
        frozen |= new
    groups = {group_of(pid) for pid in frozen} - {None, root}
    if os.getpgrp() != root:
        groups.discard(os.getpgrp())  # the caller's own group, unless it is the child's
    for pid in frozen:
        send_signal(os.kill, pid, signal.SIGKILL)
    for group in [*groups, root]:  # last the child's group, which may hold the caller
        send_signal(os.killpg, group, signal.SIGKILL)


def descendants(root: int) -> set[int]:
    """Processes below `root`, read from /proc (empty where there is no /proc)."""
    children: dict[int, list[int]] = {}
    for pid, parent, _ in live_processes():
        children.setdefault(parent, []).append(pid)
    found, todo = set(), [root]
    while todo:
        for child in children.get(todo.pop(), ()):
            if child not in found:
                found.add(child)
                todo.append(child)
    return found


def live_processes() -> list[tuple[int, int, int]]:
    """(pid, parent pid, process group) of each process that is not a zombie, from /proc."""
    found = []
    for entry in os.scandir("/proc") if os.path.isdir("/proc") else ():
        if entry.name.isdigit():
            try:
                with open(f"/proc/{entry.name}/stat", "rb") as stat:
                    state, parent, group = stat.read().rsplit(b")", 1)[1].split()[:3]
            except (OSError, ValueError):
                continue
            if state != b"Z":
                found.append((int(entry.name), int(parent), int(group)))
    return found


def wait_for_group(group: int, seconds: float = 1.0) -> None:
    """Until the killed group has no live process left (dying takes a few milliseconds)."""
    deadline = time.monotonic() + seconds
    while time.monotonic() < deadline and any(g == group for _, _, g in live_processes()):
        time.sleep(0.01)


def group_of(pid: int) -> int | None:
    try:
        return os.getpgid(pid)
    except OSError:
        return None


def send_signal(kill, target: int, signum: int) -> None:
    try:
        kill(target, signum)
    except (ProcessLookupError, PermissionError):
        pass
