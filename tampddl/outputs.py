"""What `solve` writes: an IPC plan file, the motion paths as JSON keyed by plan step, and a
statistics JSON; and the Fast Downward-style exit codes and summary lines."""

from __future__ import annotations

import json
import os
from dataclasses import asdict
from pathlib import Path

from tampddl.solve.meta import Outcome, Statistics

# Fast Downward's driver/returncodes.py, so that Downward Lab's parsers read our runs.
EXIT_SOLVED = 0
EXIT_INPUT_ERROR = 2
EXIT_INTERNAL_ERROR = 3
EXIT_UNSOLVABLE = 11  # proven
EXIT_UNSOLVED_INCOMPLETE = 12
EXIT_OUT_OF_MEMORY = 22
EXIT_OUT_OF_TIME = 23

EXIT_CODES = {Outcome.SOLVED: EXIT_SOLVED, Outcome.UNSOLVABLE: EXIT_UNSOLVABLE,
              Outcome.UNSOLVED: EXIT_UNSOLVED_INCOMPLETE,
              Outcome.TIMEOUT: EXIT_OUT_OF_TIME, Outcome.UNSUPPORTED: EXIT_INPUT_ERROR,
              Outcome.ERROR: EXIT_INTERNAL_ERROR}

SUMMARY = {Outcome.SOLVED: "Solution found.",
           Outcome.UNSOLVABLE: "Search stopped without finding a solution.",
           Outcome.UNSOLVED: "Search stopped without finding a solution.",
           Outcome.TIMEOUT: "Time limit has been reached.",
           Outcome.UNSUPPORTED: "Unsupported problem.",
           Outcome.ERROR: "Planner error."}


def plan_lines(steps: list[tuple[str, tuple[str, ...]]], metric=None) -> list[str]:
    """IPC format: one `(action arg ...)` per line, then the cost comment, as Fast Downward
    writes it: the metric's value where the problem has one, else the number of steps."""
    lines = ["(" + " ".join([name, *args]) + ")" for name, args in steps]
    if metric is None:
        return lines + [f"; cost = {len(steps)} (unit cost)"]
    return lines + [f"; cost = {metric} (general cost)", f"; steps = {len(steps)}"]


def write_plan(path: Path, steps: list[tuple[str, tuple[str, ...]]], metric=None) -> None:
    path.write_text("\n".join(plan_lines(steps, metric)) + "\n", encoding="utf-8")


def unwritable(path: Path) -> str | None:
    """Why `path` cannot be created as a new file, or None; an existing file is never
    replaced."""
    folder = path.parent
    if path.is_dir():
        return "is a folder"
    if path.exists():
        return "exists; solve never replaces a file (remove it first)"
    if not folder.exists():
        return f"the folder `{folder}` does not exist"
    if not folder.is_dir():
        return f"`{folder}` is not a folder"
    if not os.access(folder, os.W_OK | os.X_OK):
        return f"the folder `{folder}` is not writable"
    return None


def paths_document(steps, paths: dict[int, list[list[tuple[float, ...]]]]) -> dict:
    """{"1": {"action": "(move r1 s g)", "paths": [[[x, y, yaw], ...]]}, ...} (1-based)."""
    document = {}
    for step, poses in sorted(paths.items()):
        name, args = steps[step]
        document[str(step + 1)] = {"action": "(" + " ".join([name, *args]) + ")",
                                   "paths": [[list(p) for p in path] for path in poses]}
    return document


def write_json(path: Path, document) -> None:
    path.write_text(json.dumps(document, indent=2) + "\n", encoding="utf-8")


def statistics_document(outcome: str, statistics: Statistics, planner: str,
                        refinements: str, seed: int) -> dict:
    """`outcome`: an Outcome's value, or "interrupted" for a run stopped by a signal."""
    return {"outcome": outcome, "planner": planner, "refinement_mode": refinements,
            "seed": seed, **asdict(statistics)}


def read_plan(path: Path) -> list[tuple[str, tuple[str, ...]]]:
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


def read_paths(path: Path) -> dict[int, list[list[tuple[float, ...]]]]:
    """The paths JSON of `paths_document`, back to 0-based steps."""
    document = json.loads(path.read_text(encoding="utf-8"))
    try:
        return {int(step) - 1: [[tuple(map(float, pose)) for pose in p] for p in entry["paths"]]
                for step, entry in document.items()}
    except (AttributeError, KeyError, TypeError) as error:
        raise ValueError(f"{path}: not a paths file written by `tampddl solve` ({error})") \
            from None
