"""`tampddl fmt`: print, check or rewrite files in the canonical layout.

Like gofmt, the formatted text goes to standard output unless the user asks for more:
`--write` replaces each file that changes, `--check` only says which files would change
(exit status 1), `--diff` shows how. A file with a syntax error is reported with its
diagnostics and left alone (exit status 2): formatting needs the file's structure.
"""

from __future__ import annotations

import argparse
import difflib
import os
import sys
import tempfile
from pathlib import Path

from tampddl.commands.common import report_to_stderr
from tampddl.exit_codes import EXIT_FINDINGS, EXIT_INPUT_ERROR, EXIT_SUCCESS
from tampddl.diagnostics import DiagnosticSink
from tampddl.format.source import Formatted, format_source
from tampddl.syntax.parser import read_source

STDIN = Path("-")


def add_parser(commands, help_line: str) -> None:
    fmt = commands.add_parser("fmt", help=help_line)
    fmt.add_argument("files", type=Path, nargs="+", metavar="FILE",
                     help="PDDL files; - reads standard input")
    action = fmt.add_mutually_exclusive_group()
    action.add_argument("--check", action="store_true",
                        help="change nothing; exit status 1 if a file would change")
    action.add_argument("-w", "--write", action="store_true",
                        help="replace each file that changes by its formatted text")
    fmt.add_argument("--diff", action="store_true",
                     help="print a unified diff instead of the formatted text")
    fmt.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    status = EXIT_SUCCESS
    for path in args.files:
        text = read_input(path, report_to_stderr)
        if text is None:
            status = EXIT_INPUT_ERROR
            continue
        formatted, errors = format_source(text, str(path))
        if formatted is None:
            report_to_stderr(errors)
            status = EXIT_INPUT_ERROR
            continue
        status = max(status, act_on(path, formatted, args))
    return status


def read_input(path: Path, report) -> str | None:
    if path == STDIN:
        return sys.stdin.read()
    sink = DiagnosticSink()
    text = read_source(path, sink)
    if text is None:
        report(sink.items)
    return text


def act_on(path: Path, formatted: Formatted, args: argparse.Namespace) -> int:
    """Print, compare or write one file; the exit status it earns."""
    if args.diff:
        sys.stdout.writelines(difflib.unified_diff(
            formatted.original.splitlines(keepends=True),
            formatted.text.splitlines(keepends=True), f"{path}", f"{path} (formatted)"))
    if args.check:
        if formatted.changed:
            print(f"would reformat {path}", file=sys.stderr)
        return EXIT_FINDINGS if formatted.changed else EXIT_SUCCESS
    if args.write and path != STDIN:
        if formatted.changed:
            replace_file(path, formatted.text)
            print(f"reformatted {path}", file=sys.stderr)
        return EXIT_SUCCESS
    if not args.diff:
        sys.stdout.write(formatted.text)
    return EXIT_SUCCESS


def replace_file(path: Path, text: str) -> None:
    """Write beside the file, then rename: an interrupted run never leaves half a file."""
    handle, temporary = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.")
    try:
        with os.fdopen(handle, "w", encoding="utf-8", newline="\n") as out:
            out.write(text)
        os.chmod(temporary, path.stat().st_mode & 0o7777)
        os.replace(temporary, path)
    except BaseException:
        Path(temporary).unlink(missing_ok=True)
        raise
