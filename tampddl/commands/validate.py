"""`tampddl validate DOMAIN PROBLEM PLAN [PATHS]`: check a plan and its paths independently
of the planner that found them."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from tampddl import plan_files
from tampddl.exit_codes import EXIT_INPUT_ERROR


def add_parser(commands) -> None:
    check = commands.add_parser("validate", help="check a plan and its paths independently")
    check.add_argument("domain", type=Path)
    check.add_argument("problem", type=Path)
    check.add_argument("plan", type=Path, help="IPC plan file")
    check.add_argument("paths", type=Path, nargs="?", help="paths JSON written by solve")
    check.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    """`tampddl validate`: exit 0 when valid, 1 with the problems found, 2 for bad input."""
    from tampddl.frontend import load
    from tampddl.lower.up import LoweringError, lower_to_up
    from tampddl.lower.up_temporal import solve_refusal
    from tampddl.report.formatters import format_text
    from tampddl.validate import validate

    result = load(args.domain, [args.problem])
    if result.diagnostics:
        sys.stderr.write(format_text(result.diagnostics))
    if result.has_errors or not result.tasks:
        return EXIT_INPUT_ERROR
    try:
        lowered = lower_to_up(result.tasks[0], define_costs=True)
        steps = plan_files.read_plan(args.plan)
        paths = plan_files.read_paths(args.paths) if args.paths else None
    except LoweringError as error:
        sys.stderr.write(format_text(error.sink.items))
        return EXIT_INPUT_ERROR
    except (OSError, ValueError) as error:
        print(f"tampddl: {error}", file=sys.stderr)
        return EXIT_INPUT_ERROR
    task = result.tasks[0]
    if solve_refusal(task):
        print(f"tampddl: {solve_refusal(task)}", file=sys.stderr)
        return EXIT_INPUT_ERROR
    workspace = task.manifest.workspace if task.manifest is not None else None
    report = validate(lowered.problem, steps, paths, workspace, lowered.up_step)
    for line in report.problems:
        print(f"invalid: {line}")
    if report.valid:
        print(f"valid: {len(steps)} steps, {report.motions_checked} motions, "
              f"{report.states_checked} states checked")
    return 0 if report.valid else 1
