"""What `tampddl solve` shows on standard error while it works.

A live line, rewritten in place (`\\r` and clear-to-end-of-line), on a terminal or with
`--progress`: the engine and planner, the task-planner call (TAMPEST: horizon and checks),
refinements, motion queries, and the time against `--timeout`. With `-v`, one line per
task-planner call (TAMPEST: per check) as well, also when standard error is not a terminal.
Both come from the statistics the solver's child streams (`child.Channel.stream`); standard
output is never written to, and the live line is erased before the plan is printed.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from contextlib import contextmanager
from typing import TYPE_CHECKING, Callable, Iterator, TextIO

from tampddl.processes import command_seconds

if TYPE_CHECKING:  # only read, never built here
    from tampddl.solve.result import Statistics

TAMPEST = "TAMPEST"
CLEAR = "\r\x1b[K"  # back to the line's start, and clear to its end
SEPARATOR = " | "
UNKNOWN_WIDTH = 200  # characters of the live line where the terminal's width is not known


def add_options(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--progress", action="store_true", default=None,
                        help="show a progress line on standard error even when it is not a "
                        "terminal (default: only on a terminal)")
    parser.add_argument("--quiet", dest="progress", action="store_false", default=None,
                        help="no progress line (standard output is the same either way)")
    parser.add_argument("-v", "--verbose", action="store_true",
                        help="one line per task-planner call (TAMPEST: per check) on "
                        "standard error")


def engine_label(planner: str | None, planner_cmd: str | None) -> str:
    if planner_cmd:
        return "meta-engine, --planner-cmd"
    if planner == "tampest":
        return TAMPEST
    return f"meta-engine, {planner}"


def is_tampest(stats: Statistics) -> bool:
    return hasattr(stats, "solver_checks")  # TampestStatistics, read without importing it


def motions(stats: Statistics) -> str:
    return (f"motions {stats.motion_queries} ({stats.motion_proofs} proven, "
            f"{stats.motion_searches} searched, {stats.motion_failed_searches} failed, "
            f"{stats.cache_hits} cached)")


def clock(elapsed: float, timeout: float | None) -> str:
    if timeout is None:
        return f"{elapsed:.0f}s"
    return f"{elapsed:.0f}s of {timeout:g}s, {max(0.0, timeout - elapsed):.0f}s left"


def progress_line(stats: Statistics, engine: str, elapsed: float,
                  timeout: float | None) -> str:
    """The live line for the statistics as they are `elapsed` seconds into the run."""
    if engine == TAMPEST or is_tampest(stats):  # before the first figures arrive too
        search = (f"horizon {getattr(stats, 'horizon', 0)}, "
                  f"{getattr(stats, 'solver_checks', 0)} checks")
    else:
        search = f"{stats.task_planner_calls} task-planner calls"
    if stats.last_call:
        search += f" (last: {stats.last_call})"
    return "tampddl: " + SEPARATOR.join([engine, search,
                                         f"{stats.refinements_learned} refinements",
                                         motions(stats), clock(elapsed, timeout)])


def call_line(call: int, stats: Statistics, elapsed: float) -> str:
    """`-v`'s line for task-planner call `call` (TAMPEST: check); the outcome is known only
    for the latest call the statistics saw end."""
    name = "check" if is_tampest(stats) else "task-planner call"
    head = f"{name} {call}"
    if call == stats.task_planner_calls and stats.last_call:
        head += f": {stats.last_call}"
    return SEPARATOR.join([head, f"{stats.refinements_learned} refinements",
                           motions(stats), f"{elapsed:.1f}s"])


class Display:
    """The live line and the `-v` lines on one stream; `show` is given the statistics."""

    def __init__(self, stream: TextIO, engine: str, timeout: float | None, live: bool,
                 verbose: bool, started: float | None = None):
        """`started`: the `time.monotonic()` the clock counts from (now if None); `solve`
        gives the command's start, from which `--timeout` counts too."""
        self.stream, self.engine, self.timeout = stream, engine, timeout
        self.live, self.verbose = live, verbose
        self.started = time.monotonic() if started is None else started
        self.calls_shown = 0
        self.drawn = ""  # the live line on the screen now, "" when none

    def show(self, stats: Statistics) -> None:
        elapsed = time.monotonic() - self.started
        lines = []
        if self.verbose:
            lines = [call_line(call, stats, elapsed)
                     for call in range(self.calls_shown + 1, stats.task_planner_calls + 1)]
            self.calls_shown = max(self.calls_shown, stats.task_planner_calls)
        line = progress_line(stats, self.engine, elapsed, self.timeout)[:self.width()]
        if lines:
            self.write(self.erasure() + "".join(f"tampddl: {text}\n" for text in lines))
            self.drawn = ""
        if self.live and line != self.drawn:
            self.write(CLEAR + line)
            self.drawn = line

    def erase(self) -> None:
        if self.drawn:
            self.write(CLEAR)
            self.drawn = ""

    def erasure(self) -> str:
        return CLEAR if self.drawn else ""

    def width(self) -> int:
        """One character less than the terminal: a line that wraps cannot be rewritten."""
        try:
            columns = os.get_terminal_size(self.stream.fileno()).columns
        except (AttributeError, OSError, ValueError):
            columns = 0
        return columns - 1 if columns > 20 else UNKNOWN_WIDTH  # a size of 0: not known

    def write(self, text: str) -> None:
        try:
            self.stream.write(text)
            self.stream.flush()
        except (OSError, ValueError):  # a closed or broken standard error: stop showing
            self.live = self.verbose = False


def wanted(args: argparse.Namespace, stream: TextIO) -> tuple[bool, bool]:
    """(live line, -v lines): the live line on a terminal unless --quiet, or with --progress."""
    forced = getattr(args, "progress", None)
    live = forced if forced is not None else stream_is_terminal(stream)
    return live, bool(getattr(args, "verbose", False))


def stream_is_terminal(stream: TextIO) -> bool:
    try:
        return stream.isatty()
    except (AttributeError, ValueError):
        return False


@contextmanager
def shown(args: argparse.Namespace) -> Iterator[Callable[[Statistics], None] | None]:
    """The callback for `run_in_child`'s `show`, or None when nothing is shown; the live
    line is erased on the way out, however the block ends."""
    stream = sys.stderr
    live, verbose = wanted(args, stream)
    if not (live or verbose):
        yield None
        return
    display = Display(stream, engine_label(args.planner, args.planner_cmd), args.timeout,
                      live, verbose, started=time.monotonic() - command_seconds())
    try:
        yield display.show
    finally:
        display.erase()
