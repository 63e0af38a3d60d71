"""`tampddl validate DOMAIN PROBLEM PLAN [PATHS]`: check a plan and its paths independently
of the planner that found them; without PATHS, plan each motion and check the path found."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from tampddl import plan_files
from tampddl.exit_codes import (EXIT_FINDINGS, EXIT_INPUT_ERROR, EXIT_SUCCESS,
                                EXIT_UNSOLVED_INCOMPLETE)

DEFAULT_MOTION_TIMEOUT = 5.0  # seconds per motion: more than solve's first limit, as one
# query decides here where solve could retry with twice the time


def add_parser(commands, help_line: str) -> None:
    check = commands.add_parser("validate", help=help_line)
    check.add_argument("domain", type=Path, help="domain file")
    check.add_argument("problem", type=Path, help="problem file")
    check.add_argument("plan", type=Path, help="IPC plan file")
    check.add_argument("paths", type=Path, nargs="?", help="paths JSON written by solve "
                       "(without it, each motion is planned and its path checked)")
    check.add_argument("--motion-timeout", type=positive_seconds,
                       default=DEFAULT_MOTION_TIMEOUT,
                       help="without PATHS: time limit of planning one motion in seconds "
                       f"(default: {DEFAULT_MOTION_TIMEOUT:g})")
    check.add_argument("--seed", type=int, default=0, help="without PATHS: OMPL's seed")
    check.set_defaults(run=run)


def positive_seconds(text: str) -> float:
    try:
        seconds = float(text)
    except ValueError:
        seconds = -1.0
    if not seconds > 0 or seconds == float("inf"):
        raise argparse.ArgumentTypeError(f"not a positive number of seconds: {text!r}")
    return seconds


def run(args: argparse.Namespace) -> int:
    """`tampddl validate`: exit 0 when valid, 1 with the problems found, 12 when a motion's
    path was not found within --motion-timeout (not shown valid, nor invalid), 2 for bad
    input."""
    from tampddl.frontend import load
    from tampddl.lower.up import LoweringError, lower_to_up
    from tampddl.report.formatters import format_text
    from tampddl.validate import validate
    from tampddl.validate_timed import validate_timed

    result = load(args.domain, [args.problem])
    if result.diagnostics:
        sys.stderr.write(format_text(result.diagnostics))
    if result.has_errors or not result.tasks:
        return EXIT_INPUT_ERROR
    task = result.tasks[0]
    try:
        lowered = lower_to_up(task, define_costs=True)
        steps, schedule = read_plan(args.plan, task.is_temporal)
        paths = plan_files.read_paths(args.paths) if args.paths else None
    except LoweringError as error:
        sys.stderr.write(format_text(error.sink.items))
        return EXIT_INPUT_ERROR
    except (OSError, ValueError) as error:
        print(f"tampddl: {error}", file=sys.stderr)
        return EXIT_INPUT_ERROR
    workspace = task.manifest.workspace if task.manifest is not None else None
    planning = None if paths is not None or schedule else \
        motion_planning(lowered.problem, workspace, args)
    report = validate_timed(lowered.problem, steps, schedule, paths, workspace,
                            lowered.up_step) if schedule else \
        validate(lowered.problem, steps, paths, workspace, lowered.up_step, planning)
    for line in report.problems:
        print(f"invalid: {line}")
    for line in report.unshown:
        print(f"not shown valid: {line}")
    print(summary(report, len(steps)))
    if report.problems:
        return EXIT_FINDINGS
    return EXIT_SUCCESS if report.valid else EXIT_UNSOLVED_INCOMPLETE


def read_plan(path: Path, temporal: bool):
    """(steps, schedule): a sequential plan file, or an IPC temporal one with the (start,
    duration) of each step; ValueError when the file's kind is not the problem's."""
    timed = plan_files.is_timed_plan_file(path)
    if timed != temporal:
        raise ValueError(f"{path}: a {'temporal' if timed else 'sequential'} plan file for a "
                         f"{'temporal' if temporal else 'sequential'} problem")
    if not timed:
        return plan_files.read_plan(path), []
    steps = plan_files.read_timed_plan(path)
    return ([(s.name, s.args) for s in steps], [(s.start, s.duration) for s in steps])


def motion_planning(problem, workspace, args: argparse.Namespace):
    """The motion layer as `solve` uses it: proofs, reuse, routes, then OMPL's search."""
    from tampddl.solve.motion_oracle import UpMotionOracle
    from tampddl.validate import MotionPlanning

    # `obstacles`: a proof's explanation names only the obstacles that separate
    oracle = UpMotionOracle(problem, None, "obstacles", args.seed, given_workspace=workspace)
    return MotionPlanning(oracle, args.motion_timeout)


def summary(report, steps: int) -> str:
    """The last line: the verdict, and where the geometry checked came from."""
    verdict = ("valid" if report.valid else "invalid" if report.problems
               else "not shown valid")
    return (f"{verdict}: {steps} steps, {report.motions_planned} motions planned by validate, "
            f"{report.motions_checked} checked from the paths file, "
            f"{report.states_checked} states checked")
