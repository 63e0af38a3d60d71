"""Parse PDDL text into AST nodes with spans, reporting syntax errors as diagnostics.

A valid file is read by the fast path (`descent.py`: one regex scan, recursive descent
straight to the AST). Anything else takes the reference path: a parenthesis scan that
pinpoints unbalanced brackets (the most common hand error, and one an LR parser reports far
from its cause), then the lark LALR parser (`lark_tree.py`, imported only then), whose parse
tree is transformed into the same AST, so every node knows its position and every error its
message.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

from tampddl.diagnostics import DiagnosticSink, Span
from tampddl.sources import InputRefused, buffered_text, read_input_text
from tampddl.syntax import ast, descent
from tampddl.syntax.scan import form_head, scan_code
from tampddl.syntax.unsupported import cut_unsupported, may_need_cut

Definition = ast.Domain | ast.Problem

# Time specifiers and timed initial literals, which only the lark path reads: the fast path
# would take `(at start (p))` for an atom and declines durative actions anyway.
TEMPORAL = re.compile(r"\(\s*(?:(?:at\s+(?:start|end)|over\s+all)\s*\(|at\s+[0-9])",
                      re.IGNORECASE)


def parse_text(text: str, file: str, sink: DiagnosticSink) -> list[Definition]:
    """All `define` forms of one file; an empty list when the text has syntax errors.

    The fast path (`descent`) reads what it is sure of; whatever it declines goes through
    the bracket check and lark, which report the errors. Both build the same AST."""
    plain = not may_need_cut(text)
    fast = TEMPORAL.search(text) is None
    if plain and fast:
        definitions = descent.parse(text, file)
        if definitions is not None:
            return definitions
    if not check_parentheses(text, file, sink):
        return []
    text = cut_unsupported(text, file, sink)
    if not plain and fast:
        definitions = descent.parse(text, file)
        if definitions is not None:
            return definitions
    return parse_with_lark(text, file, sink)


def parse_with_lark(text: str, file: str, sink: DiagnosticSink) -> list[Definition]:
    """The reference path: the grammar's LALR parser and the tree-to-AST builder (imported
    here: the fast path reads most files, and importing lark takes 0.05-0.1 s)."""
    from tampddl.syntax import lark_tree

    return lark_tree.parse_with_lark(text, file, sink)


def parse_file(path: Path, sink: DiagnosticSink) -> list[Definition]:
    text = read_source(path, sink)
    return [] if text is None else parse_text(text, str(path), sink)


def read_source(path: Path, sink: DiagnosticSink) -> str | None:
    buffered = buffered_text(path)  # an editor's unsaved text (tampddl lsp)
    if buffered is not None:
        return buffered
    try:
        return read_input_text(path)  # utf-8-sig: editors on Windows write a BOM
    except (FileNotFoundError, NotADirectoryError):
        sink.add(path, None, "X001", f"no such file: {path}")
    except InputRefused as refused:
        sink.add(path, None, refused.code, str(refused))
    except (OSError, UnicodeDecodeError) as error:
        sink.add(path, None, "X001", f"cannot read {path}: {error}")
    return None


# ------------------------------------------------------------------ parentheses


# Deeper nesting than any real domain needs; the stages after parsing recurse per level.
MAX_DEPTH = 128


@dataclass(frozen=True)
class OpenParen:
    offset: int
    line: int
    column: int


def check_parentheses(text: str, file: str, sink: DiagnosticSink) -> bool:
    """Report the first unmatched `)` or every unclosed `(`; False when unbalanced."""
    stack: list[OpenParen] = []
    closed_top: tuple[OpenParen, int, int] | None = None  # last top-level form and its `)`
    for offset, line, column, char in scan_code(text):
        if char == "(":
            if not stack and closed_top and is_section_start(text, offset):
                opened, close_line, close_column = closed_top
                sink.add(file, Span.point(close_line, close_column), "S003",
                         f"this `)` closes `{form_head(text, opened.offset)}` (line "
                         f"{opened.line}), but `{form_head(text, offset)}` at line {line} "
                         "still belongs to it: one `)` too many before here")
                return False
            if is_section_start(text, offset):
                unclosed = open_section(text, stack)
                if unclosed is not None:
                    report_unclosed(text, file, sink, unclosed,
                                    f" before `{form_head(text, offset)}` at line {line}")
                    return False
            stack.append(OpenParen(offset, line, column))
            if len(stack) > MAX_DEPTH:
                sink.add(file, Span.point(line, column), "S008", f"forms nested more than "
                         f"{MAX_DEPTH} deep; split the expression")
                return False
        elif char == ")":
            if not stack:
                sink.add(file, Span.point(line, column), "S003",
                         "unexpected `)`: nothing is open here")
                return False
            opened = stack.pop()
            if not stack:
                closed_top = (opened, line, column)
        elif char == '"':
            sink.add(file, Span.point(line, column), "S007",
                     "unterminated string: expected a closing `\"` on the same line")
            return False
    for paren in stack[-1:]:  # the innermost is where the closing bracket is missing
        report_unclosed(text, file, sink, paren, "")
    return not stack


def is_section_start(text: str, offset: int) -> bool:
    """`(:action`, `(:init`, ...: forms that never nest inside one another."""
    return text[offset + 1: offset + 2] == ":"


def open_section(text: str, stack: list[OpenParen]) -> OpenParen | None:
    for paren in stack:
        if is_section_start(text, paren.offset):
            return paren
    return None


def report_unclosed(text: str, file: str, sink: DiagnosticSink, paren: OpenParen,
                    where: str) -> None:
    head = form_head(text, paren.offset)
    sink.add(file, Span(paren.line, paren.column, paren.line, paren.column + len(head)),
             "S002", f"missing `)` to close `{head}`{where}")
