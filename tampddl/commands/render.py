"""`tampddl render DOMAIN PROBLEM [PLAN] [--paths PATHS.json] -o FILE.png|FILE.gif
[--gantt FILE.png]`: a picture of the problem, or of a plan with its motions; a timed plan
on one clock, and its Gantt chart."""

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
    render.add_argument("plan", type=Path, nargs="?",
                        help="IPC plan file to show, sequential or temporal")
    render.add_argument("--paths", type=Path,
                        help="the plan's motion paths (JSON, as `solve --paths-file` writes "
                        "them): drawn, and in a GIF followed frame by frame")
    render.add_argument("-o", "--output", type=Path, required=True,
                        help="FILE.png (where the plan ends) or FILE.gif (one frame per step; "
                        "for a temporal plan, one frame every 0.5 s of plan time)")
    render.add_argument("--gantt", type=Path, metavar="FILE.png",
                        help="a temporal plan: also its Gantt chart, a row per movable moved")
    render.add_argument("--force", action="store_true", help="replace FILE if it exists")
    render.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    from tampddl.frontend import load

    refusal = arguments_problem(args)
    if refusal:
        print(f"tampddl: {refusal}", file=sys.stderr)
        return EXIT_INPUT_ERROR
    result = load(args.domain, [args.problem])
    report_to_stderr(result.diagnostics)
    if result.has_errors or not result.tasks:
        return EXIT_INPUT_ERROR
    try:
        for written in draw(args, result.tasks[0]):
            print(f"wrote {written}")
    except (OSError, ValueError, KeyError) as error:
        print(f"tampddl: {error}", file=sys.stderr)
        return EXIT_INPUT_ERROR
    return EXIT_SUCCESS


def arguments_problem(args: argparse.Namespace) -> str | None:
    """Why the files given cannot be drawn or written, before the problem is loaded."""
    if args.output.suffix.lower() not in (".png", ".gif"):
        return "render writes FILE.png or FILE.gif"
    for path in (args.output, args.gantt):
        if path is not None and path.exists() and not args.force:
            return f"{path} exists; pass --force to replace it"
    if args.gantt is not None:
        if args.gantt.suffix.lower() != ".png":
            return f"--gantt {args.gantt}: the chart is written as FILE.png"
        if args.gantt.resolve() == args.output.resolve():
            return f"--gantt {args.gantt}: also given to -o"
        if args.plan is None:
            return "--gantt needs a temporal plan file"
        if sequential_plan(args.plan):
            return (f"--gantt {args.gantt}: {args.plan} is a sequential plan; a Gantt chart "
                    "needs a temporal one (`START: (action ...) [DURATION]` lines)")
    if args.paths is not None and args.plan is None:
        return "--paths needs the plan they belong to"
    return None


def sequential_plan(plan: Path) -> bool:
    """Whether `plan` reads as a sequential plan (False when it cannot be read: reading it
    later says why)."""
    from tampddl.plan_files import is_timed_plan_file

    try:
        return not is_timed_plan_file(plan)
    except (OSError, ValueError):
        return False


def draw(args: argparse.Namespace, task) -> list[Path]:
    """The files written; ValueError (said in one line) for a file that cannot be read or
    drawn."""
    from tampddl.plan_files import is_timed_plan_file, read_paths, read_plan
    from tampddl.render import RenderError, render_problem

    try:
        if args.plan is not None and is_timed_plan_file(args.plan):
            return draw_timed(args, task)
        steps = read_plan(args.plan) if args.plan is not None else None
        paths = read_paths(args.paths) if args.paths is not None else None
        check_steps(paths, steps, args.paths)
        return [render_problem(task, args.output, steps, paths)]
    except RenderError as error:
        raise ValueError(str(error)) from None


def draw_timed(args: argparse.Namespace, task) -> list[Path]:
    from tampddl.plan_files import read_timed_paths, read_timed_plan
    from tampddl.render_timed import draw_plan_gantt, render_timed

    steps = read_timed_plan(args.plan)
    paths, times = read_timed_paths(args.paths) if args.paths is not None else (None, None)
    check_steps(paths, steps, args.paths)
    written = [render_timed(task, args.output, steps, paths, times)]
    if args.gantt is not None:
        draw_plan_gantt(task, steps, args.gantt)
        written.append(args.gantt)
    return written


def check_steps(paths, steps, where: Path | None) -> None:
    if paths and max(paths) >= len(steps):
        raise ValueError(f"{where}: step {max(paths) + 1} is past the plan's end")
