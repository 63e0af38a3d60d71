"""A PDDL source in the canonical layout, or the syntax errors that prevent it."""

from __future__ import annotations

from dataclasses import dataclass

from tampddl.diagnostics import Diagnostic, DiagnosticSink
from tampddl.format.layout import format_text
from tampddl.syntax.parser import parse_text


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
