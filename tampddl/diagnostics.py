"""One diagnostic type for every stage: syntax, checking, manifest, geometry, lowering."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import NamedTuple

from tampddl.codes import CODES, Severity


class Span(NamedTuple):
    """A region of a source file: 1-based lines and columns, end exclusive.

    A named tuple, not a dataclass: a parse makes one per name and form, and a tuple is
    the smallest and quickest object to make (ordered and hashed by its fields alike)."""

    line: int
    column: int
    end_line: int
    end_column: int

    @staticmethod
    def point(line: int, column: int) -> "Span":
        return Span(line, column, line, column + 1)

    @property
    def span(self) -> "Span":
        """Itself: a checked node keeps a span or the syntax node it came from, and reads
        `.span` of either (see `Located`)."""
        return self


# A span, or a syntax node whose span it stands for (made only when asked): the words of
# the AST hold no span object, and a checked node that keeps the word keeps its place.
Located = object


MAX_MESSAGE = 400  # characters; a message quoting a huge value is cut here


def clip(text: str, limit: int) -> str:
    """`text`, or its first `limit` characters and an ellipsis."""
    return text if len(text) <= limit else text[:limit - 1] + "…"


class Suggestion(NamedTuple):
    """Replace the text at `span` with `replacement`: a quick fix an editor can apply
    (made by `tampddl.suggestions.did_you_mean`)."""

    replacement: str
    span: Span


@dataclass(frozen=True)
class Note:
    message: str
    file: str | None = None
    span: Span | None = None


@dataclass(frozen=True)
class Diagnostic:
    file: str
    span: Span | None
    code: str
    severity: Severity
    message: str
    notes: tuple[Note, ...] = ()
    suggestions: tuple[Suggestion, ...] = ()  # the closest names first

    @property
    def is_error(self) -> bool:
        return self.severity is Severity.ERROR

    def sort_key(self) -> tuple:
        span = self.span or Span(0, 0, 0, 0)
        return (self.file, span.line, span.column, self.code)


@dataclass
class DiagnosticSink:
    """Collects diagnostics from one run; stages append, reporters read."""

    items: list[Diagnostic] = field(default_factory=list)

    def add(
        self,
        file: str | Path,
        span: Span | None,
        code: str,
        message: str,
        severity: Severity | None = None,
        notes: tuple[Note, ...] = (),
        suggestions: tuple[Suggestion, ...] = (),
    ) -> Diagnostic:
        diagnostic = Diagnostic(
            str(file), span, code, severity or default_severity(code),
            clip(message, MAX_MESSAGE), notes, suggestions,
        )
        self.items.append(diagnostic)
        return diagnostic

    def extend(self, diagnostics: list[Diagnostic]) -> None:
        self.items.extend(diagnostics)

    @property
    def has_errors(self) -> bool:
        return any(d.is_error for d in self.items)

    def sorted(self) -> list[Diagnostic]:
        return sorted(self.items, key=Diagnostic.sort_key)


def default_severity(code: str) -> Severity:
    """Codes are registered in tampddl.codes; unknown codes are errors."""
    info = CODES.get(code)
    return info.severity if info else Severity.ERROR
