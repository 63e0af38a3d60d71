"""`tampddl convert DOMAIN PROBLEM --to up|pddl|pddlstream [-o DIR]`: the lowered problem,
printed or written to a folder (nothing replaced without --force)."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from tampddl.commands.common import folder_problem, output_problem, report_to_stderr
from tampddl.exit_codes import EXIT_INPUT_ERROR, EXIT_SUCCESS


def add_parser(commands, help_line: str) -> None:
    convert = commands.add_parser("convert", help=help_line)
    convert.add_argument("domain", type=Path, help="domain file (may also hold the problem)")
    convert.add_argument("problem", type=Path, nargs="?",
                         help="problem file (default: the one in the domain file)")
    convert.add_argument("--to", choices=["up", "pddl", "pddlstream"], required=True,
                         help="up: the UP problem with its motion constraints; pddl: plain "
                         "PDDL for any IPC planner; pddlstream: a PDDLStream problem folder")
    convert.add_argument("-o", "--output", type=Path,
                         help="output folder (default: print to standard output)")
    convert.add_argument("--force", action="store_true",
                         help="replace output files that already exist")
    convert.add_argument("--refinements", type=Path,
                         help="JSON file of learned refinements to inject (--to pddl)")
    convert.add_argument("--encoding", choices=["derived", "fluent"], default="derived",
                         help="--to pddlstream: how paths avoid movable obstacles "
                         "(default: derived; docs/pddlstream.md)")
    convert.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    from tampddl.frontend import load

    problems = [args.problem] if args.problem else []
    result = load(args.domain, problems)
    report_to_stderr(result.diagnostics)
    if result.has_errors or not result.tasks:
        if not result.has_errors:
            print("tampddl: no problem given (pass a problem file)", file=sys.stderr)
        return EXIT_INPUT_ERROR
    if args.to == "pddlstream":
        return to_pddlstream(args, result.tasks[0])
    from tampddl.lower.up import LoweringError, describe_motion, lower_to_up

    try:
        lowered = lower_to_up(result.tasks[0])
    except LoweringError as error:
        report_to_stderr(error.sink.items)
        return EXIT_INPUT_ERROR
    if args.to == "pddl":
        return to_pddl(args, lowered.problem)
    text = "\n".join(filter(None, [str(lowered.problem), describe_motion(lowered.problem)]))
    if args.output is None:
        sys.stdout.write(text + "\n")
        return EXIT_SUCCESS
    target = args.output / f"{result.tasks[0].problem_name}.up.txt"
    problem = output_problem(args.output, target, args.force)
    if problem:
        print(f"tampddl: {problem}", file=sys.stderr)
        return EXIT_INPUT_ERROR
    args.output.mkdir(parents=True, exist_ok=True)
    target.write_text(text + "\n", encoding="utf-8")
    print(f"wrote {target}")
    return EXIT_SUCCESS


def to_pddl(args: argparse.Namespace, problem) -> int:
    from tampddl.diagnostics import DiagnosticSink
    from tampddl.lower.pddl import lower_to_pddl
    from tampddl.abstraction.problem import Refinements
    from tampddl.abstraction.refinements import load_refinements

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
        return EXIT_SUCCESS
    return write_folder(args, lambda: plain.write(args.output, force=args.force))


def to_pddlstream(args: argparse.Namespace, task) -> int:
    from tampddl.lower.pddlstream import lower_to_pddlstream
    from tampddl.lower.up import LoweringError

    if args.output is None:
        print("tampddl: --to pddlstream writes a folder; pass -o DIR", file=sys.stderr)
        return EXIT_INPUT_ERROR
    try:
        converted = lower_to_pddlstream(task, args.encoding)
    except LoweringError as error:
        report_to_stderr(error.sink.items)
        return EXIT_INPUT_ERROR
    return write_folder(args, lambda: converted.write(args.output, args.force))


def write_folder(args: argparse.Namespace, write) -> int:
    """Run `write()` (which returns the files written) into the folder `args.output`."""
    problem = folder_problem(args.output)
    if problem:
        print(f"tampddl: {problem}", file=sys.stderr)
        return EXIT_INPUT_ERROR
    try:
        written = write()
    except FileExistsError as error:
        print(f"tampddl: {error} exists; pass --force to replace it", file=sys.stderr)
        return EXIT_INPUT_ERROR
    print("wrote " + ", ".join(str(p) for p in written))
    return EXIT_SUCCESS
