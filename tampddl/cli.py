"""The `tampddl` command line: one subcommand per user task (each a module of
`tampddl.commands`), Fast Downward-style exit codes, never a traceback.

Only the module of the command being run is imported: the others are listed by name and
one-line help alone, so `tampddl --help` or `tampddl lint` never pays for the engines' imports
(docs/performance.md#start-up)."""

from __future__ import annotations

import argparse
import importlib
import os
import signal
import sys
import time

from tampddl import __version__
from tampddl.commands.startup import (
    BUILD_ENGINES_FIRST,
    build_engine_factory,
    defer_configspace,
    defer_networkx,
)
from tampddl.exit_codes import EXIT_INPUT_ERROR, EXIT_INTERNAL_ERROR, signalled
from tampddl.processes import process_start, start_command

COMMANDS = {  # in --help's order: name → the one line `tampddl --help` shows
    "lint": "report every diagnostic, like a compiler",
    "convert": "lower a problem to another formalism",
    "solve": "find a plan whose every motion is realisable",
    "explain": "why no plan exists (from the map, no search), or why a solve run ended so",
    "planners": "list the task planners, or those that take a problem",
    "validate": "check a plan and its paths independently",
    "render": "draw the map, movables and configurations",
    "fmt": "canonical layout of PDDL files, comments kept (prints the result; --write "
           "replaces the files)",
    "lsp": "language server for editors (LSP over stdio)",
    "bench": "benchmark instances: the paper's four domains",
}


def requested_command(argv: list[str]) -> str | None:
    """The command named on the line: the first word that is no option (the top level's
    options, -h and --version, take no value)."""
    return next((word for word in argv if not word.startswith("-")), None)


def build_parser(command: str | None = None) -> argparse.ArgumentParser:
    """The whole parser for `command` (every command's when None), the others by name."""
    parser = argparse.ArgumentParser(
        prog="tampddl", description="Task-and-motion planning problems in PDDL with path "
        "constraints: " + ", ".join(COMMANDS) + ".")
    parser.add_argument("--version", action="version", version=f"tampddl {__version__}")
    commands = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for name, help_line in COMMANDS.items():
        if command is None or name == command:
            module = importlib.import_module(f"tampddl.commands.{name}")
            module.add_parser(commands, help_line)
        else:
            commands.add_parser(name, help=help_line)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Run the command `argv` names. With None, the process's own arguments, and the process
    ends when the command has: its output flushed, without the interpreter's teardown, which
    takes a second after a large problem (freeing its objects one by one) and would push a
    run past its --timeout."""
    if argv is not None:
        return run_command(argv, time.monotonic())
    code = run_command(sys.argv[1:], process_start())
    for stream in (sys.stdout, sys.stderr):
        try:
            stream.flush()
        except BrokenPipeError:  # the reader is gone (`| head`): what it did not read is lost
            code = signalled(signal.SIGPIPE)
        except ValueError:  # a stream the command closed itself (the language server's)
            pass
    os._exit(code)


def run_command(argv: list[str], started: float) -> int:
    start_command(started)
    command = requested_command(argv)
    if command not in COMMANDS:
        command = ""  # a typo or none: argparse lists the commands, importing none of them
    defer_configspace()
    defer_networkx()
    if command in BUILD_ENGINES_FIRST:
        build_engine_factory()
    args = build_parser(command).parse_args(argv)
    try:
        return args.run(args)
    except KeyboardInterrupt:
        return signalled(signal.SIGINT)
    except BrokenPipeError:  # the reader of the output is gone (`| head`): as a shell's tools
        return signalled(signal.SIGPIPE)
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
