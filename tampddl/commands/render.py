"""`tampddl render DOMAIN PROBLEM [PLAN] -o FILE.png|FILE.gif`: a picture of the problem."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from tampddl.commands.common import report_to_stderr
from tampddl.exit_codes import EXIT_INPUT_ERROR, EXIT_SUCCESS


def add_parser(commands, help_line: str) -> None:
    render = commands.add_parser("render", help=help_line)
    render.add_argument("domain", type=Path)
    render.add_argument("problem", type=Path)
    render.add_argument("plan", type=Path, nargs="?", help="IPC plan file to show")
    render.add_argument("-o", "--output", type=Path, required=True,
                        help="FILE.png (where the plan ends) or FILE.gif (one frame per step)")
    render.add_argument("--force", action="store_true", help="replace FILE if it exists")
    render.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    from tampddl.frontend import load
    from tampddl.render import RenderError, render_problem

    if args.output.suffix.lower() not in (".png", ".gif"):
        print("tampddl: render writes FILE.png or FILE.gif", file=sys.stderr)
        return EXIT_INPUT_ERROR
    if args.output.exists() and not args.force:
        print(f"tampddl: {args.output} exists; pass --force to replace it", file=sys.stderr)
        return EXIT_INPUT_ERROR
    result = load(args.domain, [args.problem])
    report_to_stderr(result.diagnostics)
    if result.has_errors or not result.tasks:
        return EXIT_INPUT_ERROR
    try:
        steps = None
        if args.plan is not None:
            from tampddl.plan_files import read_plan

            steps = read_plan(args.plan)
        print(f"wrote {render_problem(result.tasks[0], args.output, steps)}")
    except (RenderError, OSError, ValueError, KeyError) as error:
        print(f"tampddl: {error}", file=sys.stderr)
        return EXIT_INPUT_ERROR
    return EXIT_SUCCESS
