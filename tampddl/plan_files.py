"""The files a plan travels in, read and written by `solve`, `validate`, `render` and the
PDDLStream script alike: an IPC plan file (`(action arg ...)` lines, then `; cost = N` as Fast
Downward writes it) and the motion paths as JSON keyed by 1-based plan step."""

from __future__ import annotations

import json
from pathlib import Path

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
    for number, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1):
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
    document = json.loads(path.read_text(encoding="utf-8"))
    try:
        return {int(step) - 1: [[tuple(map(float, pose)) for pose in p] for p in entry["paths"]]
                for step, entry in document.items()}
    except (AttributeError, KeyError, TypeError) as error:
        raise ValueError(f"{path}: not a paths file written by `tampddl solve` ({error})") \
            from None
