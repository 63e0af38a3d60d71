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
from dataclasses import dataclass
from pathlib import Path

from tampddl.diagnostics import Diagnostic, DiagnosticSink
from tampddl.format.layout import format_text
from tampddl.syntax.parser import parse_text, read_source

EXIT_CLEAN, EXIT_CHANGES, EXIT_INPUT_ERROR = 0, 1, 2
STDIN = Path("-")


@dataclass
class Formatted:
    original: str
    text: str

    @property
    def changed(self) -> bool:
        return self.original != self.text


def format_source(text: str, file: str) -> tuple[Formatted | None, list[Diagnostic]]:
    """The formatted text, or None and the syntax errors that prevent formatting."""
    sink = DiagnosticSink()
    parse_text(text, file, sink)
    errors = [d for d in sink.items if d.is_error and d.code.startswith("S")]
    if errors:
        return None, errors
    # the parser accepted the brackets, so a FormatError here is a bug (cli reports it)
    return Formatted(text, format_text(text)), []


def run_fmt(args: argparse.Namespace) -> int:
    from tampddl.cli import report_to_stderr

    status = EXIT_CLEAN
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
        return EXIT_CHANGES if formatted.changed else EXIT_CLEAN
    if args.write and path != STDIN:
        if formatted.changed:
            replace_file(path, formatted.text)
            print(f"reformatted {path}", file=sys.stderr)
        return EXIT_CLEAN
    if not args.diff:
        sys.stdout.write(formatted.text)
    return EXIT_CLEAN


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
