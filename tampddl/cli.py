"""The `tampddl` command line: one subcommand per user task, Fast Downward-style exit codes."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from tampddl import __version__
from tampddl.diagnostics import Diagnostic, Severity
from tampddl.report.formatters import (
    FORMATTERS, MAX_PER_FILE, SourceCache, format_capped, summary,
)

EXIT_CLEAN = 0
EXIT_FINDINGS = 1
EXIT_INPUT_ERROR = 2
EXIT_INTERNAL_ERROR = 3  # a bug in tampddl, never the user's input
DEFAULT_PLANNER = "tamer"  # fastest of the three on the examples: docs/solving.md


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="tampddl", description="Task-and-motion planning problems in PDDL with path "
        "constraints: lint, convert, solve, validate, render, fmt.")
    parser.add_argument("--version", action="version", version=f"tampddl {__version__}")
    commands = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    lint = commands.add_parser("lint", help="report every diagnostic, like a compiler")
    lint.add_argument("domain", type=Path, help="domain file (may also hold problems)")
    lint.add_argument("problems", type=Path, nargs="*", help="problem files")
    lint.add_argument("--format", choices=sorted(FORMATTERS), default="text")
    lint.add_argument("--fail-on", choices=["error", "warning"], default="warning",
                      help="lowest severity that makes the exit status 1 (default: warning)")
    lint.add_argument("--max-findings", type=int, default=MAX_PER_FILE, metavar="N",
                      help="findings shown per file by the text and github formats, "
                      f"0 for all (default: {MAX_PER_FILE})")
    lint.add_argument("--no-maps", action="store_true",
                      help="skip loading map manifests (names and types only)")
    lint.set_defaults(run=run_lint)

    convert = commands.add_parser("convert", help="lower a problem to another formalism")
    convert.add_argument("domain", type=Path)
    convert.add_argument("problem", type=Path, nargs="?")
    convert.add_argument("--to", choices=["up", "pddl", "pddlstream"], required=True)
    convert.add_argument("-o", "--output", type=Path,
                         help="output folder (default: print to standard output)")
    convert.add_argument("--force", action="store_true",
                         help="replace output files that already exist")
    convert.add_argument("--refinements", type=Path,
                         help="JSON file of learned refinements to inject (--to pddl)")
    convert.add_argument("--encoding", choices=["derived", "fluent"], default="derived",
                         help="--to pddlstream: how paths avoid movable obstacles "
                         "(default: derived; docs/pddlstream.md)")
    convert.set_defaults(run=run_convert)

    solve = commands.add_parser("solve", help="find a plan whose every motion is realisable")
    solve.add_argument("domain", type=Path)
    solve.add_argument("problem", type=Path)
    solve.add_argument("--planner", default=DEFAULT_PLANNER,
                       help="task planner: tamer, enhsp, fast-downward, any tamp[ENGINE], or "
                       "tampest (the incremental SMT planner), or pddlstream[:ALGORITHM] "
                       "(PDDLStream on the converted problem; adaptive, incremental, focused, "
                       "binding; docs/pddlstream.md) "
                       f"(default: {DEFAULT_PLANNER})")
    solve.add_argument("--planner-cmd", help="an IPC planner binary instead: "
                       "'PLANNER {domain} {problem} {plan}'")
    solve.add_argument("--motion-planner", default="auto",
                       help="OMPL planner, e.g. rrtconnect, rrt, rrtstar, prm, kpiece1 "
                       "(default: auto, RRTConnect or RRT for Dubins cars)")
    solve.add_argument("--refinements", choices=["all", "reachable", "obstacles", "none"],
                       default="all")
    solve.add_argument("--motion-proofs", choices=["on", "off"], default="on",
                       help="prove impossible 2D motions from the map before any search, and "
                       "reuse paths across obstacle placements (default: on; off: the "
                       "paper's exact behaviour)")
    solve.add_argument("--timeout", type=float, default=300.0,
                       help="wall-clock limit of the whole run in seconds (default: 300)")
    solve.add_argument("--motion-timeout", type=float, default=1.0,
                       help="first time limit of one motion query in seconds (default: 1)")
    solve.add_argument("--seed", type=int, default=0)
    solve.add_argument("--horizon", type=int, default=30,
                       help="--planner tampest: the largest number of steps (default: 30)")
    solve.add_argument("--plan-file", type=Path, help="write the plan (IPC format)")
    solve.add_argument("--paths-file", type=Path, help="write the motion paths (JSON)")
    solve.add_argument("--stats-file", type=Path, help="write statistics (JSON)")
    solve.add_argument("--render", type=Path, help="write a picture of the problem (PNG)")
    solve.set_defaults(run=run_solve)

    check = commands.add_parser("validate", help="check a plan and its paths independently")
    check.add_argument("domain", type=Path)
    check.add_argument("problem", type=Path)
    check.add_argument("plan", type=Path, help="IPC plan file")
    check.add_argument("paths", type=Path, nargs="?", help="paths JSON written by solve")
    check.set_defaults(run=run_validate)

    render = commands.add_parser("render", help="draw the map, movables and configurations")
    render.add_argument("domain", type=Path)
    render.add_argument("problem", type=Path)
    render.add_argument("plan", type=Path, nargs="?", help="IPC plan file to show")
    render.add_argument("-o", "--output", type=Path, required=True,
                        help="FILE.png (where the plan ends) or FILE.gif (one frame per step)")
    render.add_argument("--force", action="store_true", help="replace FILE if it exists")
    render.set_defaults(run=run_render)

    fmt = commands.add_parser("fmt", help="canonical layout of PDDL files, comments kept "
                              "(prints the result; --write replaces the files)")
    fmt.add_argument("files", type=Path, nargs="+", metavar="FILE",
                     help="PDDL files; - reads standard input")
    action = fmt.add_mutually_exclusive_group()
    action.add_argument("--check", action="store_true",
                        help="change nothing; exit status 1 if a file would change")
    action.add_argument("-w", "--write", action="store_true",
                        help="replace each file that changes by its formatted text")
    fmt.add_argument("--diff", action="store_true",
                     help="print a unified diff instead of the formatted text")
    fmt.set_defaults(run=run_fmt)

    lsp = commands.add_parser("lsp", help="language server for editors (LSP over stdio)")
    lsp.set_defaults(run=run_lsp)

    from tampddl.bench.generate import add_parser as add_bench

    add_bench(commands)
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return args.run(args)
    except KeyboardInterrupt:
        return 130
    except MemoryError:  # past what X003 estimates before reading the input
        print("tampddl: out of memory; the input is too large for the memory available",
              file=sys.stderr)
        return EXIT_INPUT_ERROR
    except Exception as error:  # a bug: say so plainly instead of a traceback
        print(f"tampddl: internal error ({type(error).__name__}: {error}); "
              "please report it with the input files", file=sys.stderr)
        return EXIT_INTERNAL_ERROR


def run_lint(args: argparse.Namespace) -> int:
    from tampddl.frontend import load, lowering_diagnostics

    result = load(args.domain, args.problems, bind_maps=not args.no_maps)
    diagnostics = result.diagnostics
    if not args.no_maps:  # lowering needs the geometry the manifest gives
        diagnostics = sorted(diagnostics + lowering_diagnostics(result), key=Diagnostic.sort_key)
    sys.stdout.write(format_capped(diagnostics, args.format, max(0, args.max_findings),
                                   SourceCache()))
    if args.format == "text":
        print(summary(diagnostics) if diagnostics else "no findings")
    if any(d.code.startswith("X") for d in diagnostics):
        return EXIT_INPUT_ERROR
    threshold = {Severity.ERROR} if args.fail_on == "error" else {Severity.ERROR,
                                                                  Severity.WARNING}
    return EXIT_FINDINGS if any(d.severity in threshold for d in diagnostics) else EXIT_CLEAN


def run_convert(args: argparse.Namespace) -> int:
    from tampddl.frontend import load

    problems = [args.problem] if args.problem else []
    result = load(args.domain, problems)
    report_to_stderr(result.diagnostics)
    if result.has_errors or not result.tasks:
        if not result.has_errors:
            print("tampddl: no problem given (pass a problem file)", file=sys.stderr)
        return EXIT_INPUT_ERROR
    if args.to == "pddlstream":
        return convert_to_pddlstream(args, result.tasks[0])
    from tampddl.lower.up import LoweringError, describe_motion, lower_to_up

    try:
        lowered = lower_to_up(result.tasks[0])
    except LoweringError as error:
        report_to_stderr(error.sink.items)
        return EXIT_INPUT_ERROR
    if args.to == "pddl":
        return convert_to_pddl(args, lowered.problem)
    text = "\n".join(filter(None, [str(lowered.problem), describe_motion(lowered.problem)]))
    if args.output is None:
        sys.stdout.write(text + "\n")
        return EXIT_CLEAN
    target = args.output / f"{result.tasks[0].problem_name}.up.txt"
    problem = output_problem(args.output, target, args.force)
    if problem:
        print(f"tampddl: {problem}", file=sys.stderr)
        return EXIT_INPUT_ERROR
    args.output.mkdir(parents=True, exist_ok=True)
    target.write_text(text + "\n", encoding="utf-8")
    print(f"wrote {target}")
    return EXIT_CLEAN


def run_solve(args: argparse.Namespace) -> int:
    from tampddl.solve.command import solve_command

    return solve_command(args)


def run_validate(args: argparse.Namespace) -> int:
    from tampddl.solve.command import validate_command

    return validate_command(args)


def run_render(args: argparse.Namespace) -> int:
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
            from tampddl.solve.outputs import read_plan

            steps = read_plan(args.plan)
        print(f"wrote {render_problem(result.tasks[0], args.output, steps)}")
    except (RenderError, OSError, ValueError, KeyError) as error:
        print(f"tampddl: {error}", file=sys.stderr)
        return EXIT_INPUT_ERROR
    return EXIT_CLEAN


def run_fmt(args: argparse.Namespace) -> int:
    from tampddl.format.command import run_fmt as format_files

    return format_files(args)


def run_lsp(args: argparse.Namespace) -> int:
    from tampddl.lsp.server import serve

    return serve()


def convert_to_pddl(args: argparse.Namespace, problem) -> int:
    from tampddl.diagnostics import DiagnosticSink
    from tampddl.lower.pddl import lower_to_pddl
    from tampddl.solve.abstraction import Refinements
    from tampddl.solve.refinements import load_refinements

    refinements = Refinements()
    if args.refinements is not None:
        sink = DiagnosticSink()
        explanations = load_refinements(args.refinements, problem, sink)
        if explanations is None:
            report_to_stderr(sink.items)
            return EXIT_INPUT_ERROR
        for explanation in explanations:
            refinements.add(explanation)
    plain = lower_to_pddl(problem, refinements)
    if args.output is None:
        sys.stdout.write(plain.domain + "\n" + plain.problem + "\n")
        return EXIT_CLEAN
    if args.output.exists() and not args.output.is_dir():
        print(f"tampddl: {args.output} exists and is not a folder", file=sys.stderr)
        return EXIT_INPUT_ERROR
    try:
        written = plain.write(args.output, force=args.force)
    except FileExistsError as error:
        print(f"tampddl: {error} exists; pass --force to replace it", file=sys.stderr)
        return EXIT_INPUT_ERROR
    print("wrote " + ", ".join(str(p) for p in written))
    return EXIT_CLEAN


def convert_to_pddlstream(args: argparse.Namespace, task) -> int:
    from tampddl.lower.pddlstream import lower_to_pddlstream
    from tampddl.lower.up import LoweringError

    if args.output is None:
        print("tampddl: --to pddlstream writes a folder; pass -o DIR", file=sys.stderr)
        return EXIT_INPUT_ERROR
    if args.output.exists() and not args.output.is_dir():
        print(f"tampddl: {args.output} exists and is not a folder", file=sys.stderr)
        return EXIT_INPUT_ERROR
    try:
        written = lower_to_pddlstream(task, args.encoding).write(args.output, args.force)
    except LoweringError as error:
        report_to_stderr(error.sink.items)
        return EXIT_INPUT_ERROR
    except FileExistsError as error:
        print(f"tampddl: {error} exists; pass --force to replace it", file=sys.stderr)
        return EXIT_INPUT_ERROR
    print("wrote " + ", ".join(str(p) for p in written))
    return EXIT_CLEAN


def output_problem(folder: Path, target: Path, force: bool) -> str | None:
    """Why the output cannot be written, or None; nothing is replaced without --force."""
    if folder.exists() and not folder.is_dir():
        return f"{folder} exists and is not a folder"
    if target.exists() and not force:
        return f"{target} exists; pass --force to replace it"
    return None


def report_to_stderr(diagnostics: list[Diagnostic]) -> None:
    if diagnostics:
        sys.stderr.write(format_capped(diagnostics))


if __name__ == "__main__":
    sys.exit(main())
