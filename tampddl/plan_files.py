"""The files a plan travels in, read and written by `solve`, `validate`, `render` and the
PDDLStream script alike: an IPC plan file (`(action arg ...)` lines, then `; cost = N` as Fast
Downward writes it) and the motion paths as JSON keyed by 1-based plan step; for a temporal
plan, the IPC temporal plan file (`START: (action arg ...) [DURATION]` lines) and the paths
JSON with the time of every pose."""

from __future__ import annotations

import json
import re
from dataclasses import dataclass
from pathlib import Path

from tampddl.sources import read_input_text

Steps = list[tuple[str, tuple[str, ...]]]  # [("move", ("r1", "s", "g")), ...]
Paths = dict[int, list[list[tuple[float, ...]]]]  # 0-based step -> the step's paths


def plan_lines(steps: Steps, metric=None) -> list[str]:
    """IPC format: one `(action arg ...)` per line, then the cost comment, as Fast Downward
    writes it: the metric's value where the problem has one, else the number of steps."""
    lines = ["(" + " ".join([name, *args]) + ")" for name, args in steps]
    if metric is None:
        return lines + [f"; cost = {len(steps)} (unit cost)"]
    return lines + [f"; cost = {metric} (general cost)", f"; steps = {len(steps)}"]


def write_plan(path: Path, steps: Steps, metric=None) -> None:
    path.write_text("\n".join(plan_lines(steps, metric)) + "\n", encoding="utf-8")


def paths_document(steps: Steps, paths: Paths) -> dict:
    """{"1": {"action": "(move r1 s g)", "paths": [[[x, y, yaw], ...]]}, ...} (1-based)."""
    document = {}
    for step, poses in sorted(paths.items()):
        name, args = steps[step]
        document[str(step + 1)] = {"action": "(" + " ".join([name, *args]) + ")",
                                   "paths": [[list(p) for p in path] for path in poses]}
    return document


def write_paths(path: Path, steps: Steps, paths: Paths) -> None:
    path.write_text(json.dumps(paths_document(steps, paths), indent=2) + "\n", encoding="utf-8")


def read_plan(path: Path) -> Steps:
    """An IPC plan file: `(action arg ...)` lines; `;` comments and blank lines skipped."""
    steps = []
    for number, line in enumerate(read_input_text(path, "utf-8").splitlines(), 1):
        line = line.split(";", 1)[0].strip()
        if not line:
            continue
        if not (line.startswith("(") and line.endswith(")")):
            raise ValueError(f"{path}:{number}: expected `(action arg ...)`, found `{line}`")
        name, *args = line[1:-1].lower().split()
        steps.append((name, tuple(args)))
    return steps


def read_paths(path: Path) -> Paths:
    """The paths JSON of `paths_document`, back to 0-based steps."""
    document = json.loads(read_input_text(path, "utf-8"))
    try:
        return {int(step) - 1: [[tuple(map(float, pose)) for pose in p] for p in entry["paths"]]
                for step, entry in document.items()}
    except (AttributeError, KeyError, TypeError) as error:
        raise ValueError(f"{path}: not a paths file written by `tampddl solve` ({error})") \
            from None


# -- timed plans: PDDL 2.1 durative actions ----------------------------------------------
#
# The IPC temporal format: `START: (action arg ...) [DURATION]` per line, then
# `; makespan = M`; the timed paths JSON is the paths JSON with, per step, its `start` and
# one list of times per path (one time per pose, from the step's start, as `solve` writes
# them).

Times = dict[int, list[list[float]]]  # 0-based step -> per path, a time per pose from its start

_NUMBER = r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?"
_TIMED_LINE = re.compile(rf"({_NUMBER})\s*:\s*\(([^()]*)\)\s*(?:\[\s*({_NUMBER})\s*\])?")
_TIMED_PREFIX = re.compile(rf"\s*{_NUMBER}\s*:")


@dataclass(frozen=True)
class TimedStep:
    """A durative action of a plan: it starts at `start` and lasts `duration` seconds."""

    start: float
    name: str
    args: tuple[str, ...]
    duration: float

    @property
    def end(self) -> float:
        return self.start + self.duration


TimedSteps = list[TimedStep]


def action_text(name: str, args: tuple[str, ...]) -> str:
    """`(name arg ...)`, as a plan file writes a step."""
    return "(" + " ".join([name, *args]) + ")"


def makespan(steps: TimedSteps) -> float:
    """When the last step ends (0 for no step)."""
    return max((step.end for step in steps), default=0.0)


def timed_plan_lines(steps: TimedSteps, makespan_comment: bool = True) -> list[str]:
    """IPC temporal format: `0.000: (move r1 s g) [12.500]` by start time (steps that start
    together keep their order), then `; makespan = M` when asked."""
    ordered = sorted(steps, key=lambda step: step.start)  # stable: ties keep their order
    lines = [f"{step.start:.3f}: {action_text(step.name, step.args)} [{step.duration:.3f}]"
             for step in ordered]
    return lines + ([f"; makespan = {makespan(steps):.3f}"] if makespan_comment else [])


def write_timed_plan(path: Path, steps: TimedSteps) -> None:
    path.write_text("\n".join(timed_plan_lines(steps)) + "\n", encoding="utf-8")


def read_timed_plan(path: Path) -> TimedSteps:
    """A timed plan file: `TIME: (action arg ...) [DURATION]` lines, in the file's order;
    `;` comments and blank lines skipped, names lowered. ValueError (file:line) on any other
    line, a step without its duration, or a negative time or duration."""
    steps = []
    for number, line in enumerate(read_input_text(path, "utf-8").splitlines(), 1):
        line = line.split(";", 1)[0].strip()
        if line:
            steps.append(_timed_step(line, f"{path}:{number}"))
    return steps


def _timed_step(line: str, where: str) -> TimedStep:
    match = _TIMED_LINE.fullmatch(line)
    words = match.group(2).lower().split() if match else []
    if not words:
        raise ValueError(f"{where}: expected `TIME: (action arg ...) [DURATION]`, "
                         f"found `{line}`")
    if match.group(3) is None:
        raise ValueError(f"{where}: a duration is needed: `{line} [DURATION]` "
                         "(a timed plan gives each step how long it lasts)")
    start, duration = float(match.group(1)), float(match.group(3))
    if start < 0 or duration < 0:
        raise ValueError(f"{where}: times and durations cannot be negative, found `{line}`")
    return TimedStep(start, words[0], tuple(words[1:]), duration)


def is_timed_plan_file(path: Path) -> bool:
    """Whether a plan file is timed: its first line that is not blank or a comment starts
    with `TIME:` (a sequential plan's lines start with `(`)."""
    for line in read_input_text(path, "utf-8").splitlines():
        line = line.split(";", 1)[0]
        if line.strip():
            return _TIMED_PREFIX.match(line) is not None
    return False


def timed_paths_document(steps: TimedSteps, paths: Paths, times: Times) -> dict:
    """The paths JSON of `paths_document`, each step with its `start` and, beside its
    `paths`, their `times`: {"1": {"action": "(move r1 s g)", "start": 0.0,
    "paths": [[[x, y, yaw], ...]], "times": [[0.0, 1.5, ...]]}, ...} (1-based).
    ValueError when a step's times do not match its poses in count."""
    document = {}
    for step, poses in sorted(paths.items()):
        timed = steps[step]
        step_times = times.get(step, [])
        _check_times(poses, step_times, f"step {step + 1}")
        document[str(step + 1)] = {"action": action_text(timed.name, timed.args),
                                   "start": timed.start,
                                   "paths": [[list(p) for p in path] for path in poses],
                                   "times": [list(map(float, ts)) for ts in step_times]}
    return document


def write_timed_paths(path: Path, steps: TimedSteps, paths: Paths, times: Times) -> None:
    path.write_text(json.dumps(timed_paths_document(steps, paths, times), indent=2) + "\n",
                    encoding="utf-8")


def read_timed_paths(path: Path) -> tuple[Paths, Times]:
    """A timed paths JSON back to 0-based steps: (paths, times). ValueError when a step has
    no times, or its times do not match its poses in count, or are negative or decreasing."""
    paths = read_paths(path)
    document = json.loads(read_input_text(path, "utf-8"))
    times: Times = {}
    for step, poses in paths.items():
        entry = document[str(step + 1)]
        try:
            step_times = [[float(t) for t in ts] for ts in entry["times"]]
        except (KeyError, TypeError, ValueError) as error:
            raise ValueError(f"{path}: step {step + 1}: no list of times per path, as a timed "
                             f"paths file has ({error})") from None
        _check_times(poses, step_times, f"{path}: step {step + 1}")
        times[step] = step_times
    return paths, times


def _check_times(poses: list, times: list[list[float]], where: str) -> None:
    """One list of times per path, one time per pose, not negative, never decreasing."""
    if len(times) != len(poses):
        raise ValueError(f"{where}: {len(times)} lists of times for {len(poses)} paths")
    for number, (path, path_times) in enumerate(zip(poses, times), 1):
        if len(path_times) != len(path):
            raise ValueError(f"{where}: path {number} has {len(path_times)} times for "
                             f"{len(path)} poses")
        if any(t < 0 for t in path_times) or any(
                later < earlier for earlier, later in zip(path_times, path_times[1:])):
            raise ValueError(f"{where}: path {number}'s times must be non-negative and "
                             "non-decreasing")
