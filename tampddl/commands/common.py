"""What every command shares: how findings reach standard error, and where output may go
(exit codes: `tampddl.exit_codes`)."""

from __future__ import annotations

import sys
from pathlib import Path

from tampddl.diagnostics import Diagnostic
from tampddl.report.formatters import format_capped

def report_to_stderr(diagnostics: list[Diagnostic]) -> None:
    if diagnostics:
        sys.stderr.write(format_capped(diagnostics))


def output_problem(folder: Path, target: Path, force: bool) -> str | None:
    """Why the output cannot be written, or None; nothing is replaced without --force."""
    if folder.exists() and not folder.is_dir():
        return f"{folder} exists and is not a folder"
    if target.exists() and not force:
        return f"{target} exists; pass --force to replace it"
    return None


def folder_problem(folder: Path) -> str | None:
    """Why `folder` cannot receive output files, or None."""
    if folder.exists() and not folder.is_dir():
        return f"{folder} exists and is not a folder"
    return None
