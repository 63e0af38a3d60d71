"""`tampddl render DOMAIN PROBLEM [PLAN] [--paths PATHS.json] -o FILE.png|FILE.gif`: a picture
of the problem, or of a plan with its motions."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from tampddl.commands.common import report_to_stderr
from tampddl.exit_codes import EXIT_INPUT_ERROR, EXIT_SUCCESS


def add_parser(commands, help_line: str) -> None:
    render = commands.add_parser("render", help=help_line)
    render.add_argument("domain", type=Path, help="domain file")
    render.add_argument("problem", type=Path, help="problem file")
    render.add_argument("plan", type=Path, nargs="?", help="IPC plan file to show")
    render.add_argument("--paths", type=Path,
                        help="the plan's motion paths (JSON, as `solve --paths-file` writes "
                        "them): drawn, and in a GIF followed frame by frame")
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
    if args.paths is not None and args.plan is None:
        print("tampddl: --paths needs the plan they belong to", file=sys.stderr)
        return EXIT_INPUT_ERROR
    try:
        from tampddl.plan_files import read_paths, read_plan

        steps = read_plan(args.plan) if args.plan is not None else None
        paths = read_paths(args.paths) if args.paths is not None else None
        if paths and max(paths) >= len(steps):
            raise ValueError(f"{args.paths}: step {max(paths) + 1} is past the plan's end")
        print(f"wrote {render_problem(result.tasks[0], args.output, steps, paths)}")
    except (RenderError, OSError, ValueError, KeyError) as error:
        print(f"tampddl: {error}", file=sys.stderr)
        return EXIT_INPUT_ERROR
    return EXIT_SUCCESS
