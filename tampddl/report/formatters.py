"""How diagnostics are printed: text with the source line and a caret, JSON, SARIF, GitHub.

Kept apart from the checks: a check only produces `Diagnostic`s, a formatter only reads them.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Callable, Iterable

from tampddl import __version__
from tampddl.codes import CODES, Severity
from tampddl.diagnostics import Diagnostic, Span, Suggestion
from tampddl.sources import read_input_text


class SourceCache:
    """Lines of the files that diagnostics point into, read once."""

    def __init__(self) -> None:
        self._lines: dict[str, list[str] | None] = {}

    def line(self, file: str, number: int) -> str | None:
        if file not in self._lines:
            try:
                self._lines[file] = read_input_text(file, "utf-8").splitlines()
            except (OSError, UnicodeDecodeError):
                self._lines[file] = None
        lines = self._lines[file]
        if lines is None or not 1 <= number <= len(lines):
            return None
        return lines[number - 1]


def location(d: Diagnostic) -> str:
    if d.span is None:
        return d.file
    return f"{d.file}:{d.span.line}:{d.span.column}"


def format_text(diagnostics: Iterable[Diagnostic], sources: SourceCache | None = None) -> str:
    sources = sources or SourceCache()
    blocks = [text_block(d, sources) for d in diagnostics]
    return "".join(blocks)


def text_block(d: Diagnostic, sources: SourceCache) -> str:
    lines = [f"{location(d)}: {d.code} {d.severity.value}: {d.message}"]
    if d.span is not None:
        source = sources.line(d.file, d.span.line)
        if source is not None:
            end = d.span.end_column if d.span.end_line == d.span.line else len(source) + 1
            lines.extend(excerpt(source.replace("\t", " "), d.span.column, end))
    for note in d.notes:
        lines.append(f"  note: {note.message}")
    return "\n".join(lines) + "\n"


EXCERPT_WIDTH = 100  # characters of a source line shown around a position


def excerpt(source: str, column: int, end_column: int, width: int = EXCERPT_WIDTH
            ) -> list[str]:
    """The source line and a caret line under columns [column, end_column), cut to a
    window of `width` characters around the start when the line is longer."""
    start = 0
    if len(source) > width:
        start = max(0, min(column - 1 - width // 4, len(source) - width))
    shown = source[start:start + width]
    left = "..." if start > 0 else ""
    right = "..." if start + width < len(source) else ""
    first = column - 1 - start
    carets = max(1, min(end_column - column, len(shown) - first))
    return ["  " + left + shown + right, "  " + " " * (len(left) + first) + "^" * carets]


def as_dict(d: Diagnostic) -> dict:
    span = d.span
    return {
        "file": d.file, "code": d.code, "severity": d.severity.value, "message": d.message,
        "line": span.line if span else None, "column": span.column if span else None,
        "end_line": span.end_line if span else None,
        "end_column": span.end_column if span else None,
        "notes": [note.message for note in d.notes],
        "suggestions": [{"replacement": s.replacement, "span": span_dict(s.span)}
                        for s in d.suggestions],
    }


def span_dict(span: Span) -> dict:
    return {"line": span.line, "column": span.column, "end_line": span.end_line,
            "end_column": span.end_column}


def format_json(diagnostics: Iterable[Diagnostic], sources: SourceCache | None = None) -> str:
    return json.dumps([as_dict(d) for d in diagnostics], indent=2) + "\n"


SARIF_LEVEL = {Severity.ERROR: "error", Severity.WARNING: "warning", Severity.NOTE: "note"}


def format_sarif(diagnostics: Iterable[Diagnostic], sources: SourceCache | None = None) -> str:
    diagnostics = list(diagnostics)
    used = sorted({d.code for d in diagnostics})
    rules = [{"id": code, "shortDescription": {"text": CODES[code].title},
              "helpUri": f"docs/diagnostics.md#{code.lower()}"}
             for code in used if code in CODES]
    results = [sarif_result(d) for d in diagnostics]
    log = {
        "$schema": "https://json.schemastore.org/sarif-2.1.0.json",
        "version": "2.1.0",
        "runs": [{"tool": {"driver": {"name": "tampddl", "version": __version__,
                                      "rules": rules}},
                  "results": results}],
    }
    return json.dumps(log, indent=2) + "\n"


def sarif_result(d: Diagnostic) -> dict:
    artifact = {"uri": Path(d.file).as_posix()}
    physical: dict = {"artifactLocation": artifact}
    if d.span is not None:
        physical["region"] = sarif_region(d.span)
    result = {"ruleId": d.code, "level": SARIF_LEVEL[d.severity],
              "message": {"text": d.message}, "locations": [{"physicalLocation": physical}]}
    if d.suggestions:
        result["fixes"] = [sarif_fix(s, artifact) for s in d.suggestions]
    return result


def sarif_region(span: Span) -> dict:
    return {"startLine": span.line, "startColumn": span.column,
            "endLine": span.end_line, "endColumn": span.end_column}


def sarif_fix(suggestion: Suggestion, artifact: dict) -> dict:
    """SARIF's `fix`: the misspelled name's region replaced by the suggested name."""
    return {"description": {"text": f"replace with `{suggestion.replacement}`"},
            "artifactChanges": [{"artifactLocation": artifact, "replacements": [{
                "deletedRegion": sarif_region(suggestion.span),
                "insertedContent": {"text": suggestion.replacement}}]}]}


def format_github(diagnostics: Iterable[Diagnostic], sources: SourceCache | None = None) -> str:
    """GitHub Actions workflow commands: annotations on the pull request's files."""
    lines = []
    for d in diagnostics:
        kind = {Severity.ERROR: "error", Severity.WARNING: "warning"}.get(d.severity, "notice")
        where = f"file={d.file}"
        if d.span is not None:
            where += (f",line={d.span.line},col={d.span.column},"
                      f"endLine={d.span.end_line},endColumn={d.span.end_column}")
        message = d.message.replace("%", "%25").replace("\r", "%0D").replace("\n", "%0A")
        lines.append(f"::{kind} {where},title={d.code}::{message}")
    return "".join(line + "\n" for line in lines)


FORMATTERS: dict[str, Callable[..., str]] = {
    "text": format_text, "json": format_json, "sarif": format_sarif, "github": format_github,
}


# Findings shown per file by the text and GitHub formats: after an error the next hundred
# are rarely news, and a generated file can have tens of thousands. JSON and SARIF are
# complete, for tools.
MAX_PER_FILE = 100


def cap_per_file(diagnostics: Iterable[Diagnostic], limit: int = MAX_PER_FILE
                 ) -> tuple[list[Diagnostic], dict[str, int]]:
    """The first `limit` diagnostics of each file (all when `limit` is 0), and how many
    were left out per file."""
    shown: list[Diagnostic] = []
    seen: dict[str, int] = {}
    for d in diagnostics:
        seen[d.file] = seen.get(d.file, 0) + 1
        if not limit or seen[d.file] <= limit:
            shown.append(d)
    hidden = {file: count - limit for file, count in seen.items() if limit and count > limit}
    return shown, hidden


def more_line(file: str, count: int) -> str:
    return f"{file}: ... and {count} more finding{'s' * (count != 1)} in this file\n"


def format_capped(diagnostics: list[Diagnostic], format: str = "text",
                  limit: int = MAX_PER_FILE, sources: SourceCache | None = None) -> str:
    """`format`, with at most `limit` findings per file and a closing line for the rest
    (text and GitHub; JSON and SARIF always hold every finding)."""
    if format not in ("text", "github"):
        return FORMATTERS[format](diagnostics, sources)
    shown, hidden = cap_per_file(diagnostics, limit)
    lines = [more_line(file, count) for file, count in hidden.items()]
    if format == "github":
        lines = [f"::notice file={line.split(': ', 1)[0]},title=tampddl::{line}" for line in lines]
    return FORMATTERS[format](shown, sources) + "".join(lines)


def summary(diagnostics: list[Diagnostic]) -> str:
    errors = sum(d.severity is Severity.ERROR for d in diagnostics)
    warnings = sum(d.severity is Severity.WARNING for d in diagnostics)
    return f"{errors} error{'s' * (errors != 1)}, {warnings} warning{'s' * (warnings != 1)}"
