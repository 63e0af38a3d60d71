"""The `tampddl` command line: one subcommand per user task (each a module of
`tampddl.commands`), Fast Downward-style exit codes, never a traceback."""

from __future__ import annotations

import argparse
import sys

from tampddl import __version__
from tampddl.commands import (
    bench, convert, fmt, lint, lsp, planners, render, solve, validate,
)
from tampddl.exit_codes import EXIT_INPUT_ERROR, EXIT_INTERNAL_ERROR

COMMANDS = (lint, convert, solve, planners, validate, render, fmt, lsp, bench)  # in --help's order


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="tampddl", description="Task-and-motion planning problems in PDDL with path "
        "constraints: lint, convert, solve, planners, validate, render, fmt, lsp, bench.")
    parser.add_argument("--version", action="version", version=f"tampddl {__version__}")
    commands = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for command in COMMANDS:
        command.add_parser(commands)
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


if __name__ == "__main__":
    sys.exit(main())
