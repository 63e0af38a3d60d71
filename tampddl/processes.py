"""Process trees: find every process descended from one (through /proc) and kill them all,
whatever process group or session each is in. Used by `tampddl solve`'s child process and by
the engines that run a solver of their own (PDDLStream, `--planner-cmd`)."""

from __future__ import annotations

import functools
import os
import signal
import time

GRACE = 0.5  # seconds allowed past a time limit for a solver process to report
IMPORTED = time.monotonic()  # the fallback start where /proc cannot say


@functools.lru_cache(maxsize=None)  # read once: a forked child keeps its parent's start
def process_start() -> float:
    """When this process started, on `time.monotonic()`'s clock: the kernel's start time of
    the process (/proc/self/stat, in clock ticks since boot, 10 ms on Linux) set against the
    time since boot (/proc/uptime), so it counts the interpreter's own start and every
    import. Where /proc cannot say, when this module was imported."""
    try:
        with open("/proc/self/stat") as stat, open("/proc/uptime") as uptime:
            # the command's name, field 2, may hold spaces: count fields after its ")"
            ticks = int(stat.read().rsplit(")", 1)[1].split()[19])
            since_boot = float(uptime.read().split()[0])
        age = since_boot - ticks / os.sysconf("SC_CLK_TCK")
    except (OSError, ValueError, IndexError):
        return IMPORTED
    return time.monotonic() - max(0.0, age)


COMMAND_START: list[float] = []  # when the command that runs in this process started


def start_command(at: float) -> None:
    """Say when the command started: `cli.main` does, with the process's start when it runs
    the process's own arguments, else (called in-process, by tests or a script) the call's."""
    COMMAND_START[:] = [at]


def command_seconds() -> float:
    """Seconds since the command started (the process's start if none was said)."""
    return time.monotonic() - (COMMAND_START[0] if COMMAND_START else process_start())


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
