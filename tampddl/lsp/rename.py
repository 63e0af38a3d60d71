"""References and rename over an Index: what may be renamed, to what, and the edits.

A rename changes every occurrence of one symbol, in the domain, its problems and their
manifests, and nothing else. It is refused, with a message the editor shows, when the
cursor is on a keyword or a built-in, when the new text is not a PDDL name, or when the new
name is already declared where the old one lives (a predicate or function of the domain,
an object of the problem or a constant, a variable in scope or bound inside the
quantifier), since the result would then mean something else.
"""

from __future__ import annotations

import re
from pathlib import Path

from tampddl.diagnostics import Span
from tampddl.lsp.occurrences import BUILTIN_TYPES, OBJECT_SECTIONS, Index, Occurrence, Symbol

NAME = re.compile(r"[a-zA-Z_][a-zA-Z0-9_\-]*")  # as the grammar's NAME
TOKEN = re.compile(r"[^\s();\"]+")
# Words the grammar reads as keywords: a predicate, function, type or object called so
# would be read as something else.
KEYWORDS = frozenset({
    "and", "or", "not", "imply", "forall", "exists", "when", "either", "define", "domain",
    "problem", "assign", "increase", "decrease", "scale-up", "scale-down", "minimize",
    "maximize", "path"})
# Functions whose name means something to planners (the plan's cost, its duration).
MEANINGFUL_FUNCTIONS = frozenset({"total-cost", "total-time"})
OPERATORS = frozenset({"=", "<", "<=", ">", ">=", "+", "-", "*", "/"})
KIND_NAMES = {"predicate": "predicate", "function": "function", "action": "action",
              "type": "type", "object": "object", "variable": "variable"}

Edits = dict[Path, list[tuple[Span, str]]]


class RenameRefused(Exception):
    """Why a rename cannot be done, in words for the user."""


def references(index: Index, file: Path, line: int, character: int,
               include_declaration: bool) -> list[Occurrence]:
    symbols = {o.symbol for o in index.at(file, line, character)}
    return [o for o in index.of(symbols) if include_declaration or not o.declaration]


def declarations(index: Index, file: Path, line: int, character: int) -> list[Occurrence]:
    return [o for o in references(index, file, line, character, True) if o.declaration]


def renamable(index: Index, file: Path, line: int, character: int, line_text: str
              ) -> Occurrence:
    """The occurrence under the cursor, when its symbol may be renamed."""
    for path, code in index.unparsed.items():  # names there cannot be seen, nor renamed
        why = f"holds forms tampddl does not read ({code})" if code.startswith("U") else \
            f"has errors ({code})"
        raise RenameRefused(f"cannot rename while {path.name} {why}: its names cannot all "
                            "be seen")
    found = index.at(file, line, character)
    if not found:
        raise RenameRefused(not_a_name(line_text, character))
    occurrence = found[0]
    symbol = occurrence.symbol
    if symbol.kind == "type" and symbol.name in BUILTIN_TYPES:
        raise RenameRefused(f"`{occurrence.text}` is a built-in type; it cannot be renamed")
    if symbol.kind == "function" and symbol.name in MEANINGFUL_FUNCTIONS:
        raise RenameRefused(f"`{occurrence.text}` means the plan's "
                            f"{'cost' if symbol.name == 'total-cost' else 'duration'} to "
                            "planners; it cannot be renamed")
    if not any(o.declaration for o in index.of({o.symbol for o in found})):
        what = "bound here" if symbol.kind == "variable" else "declared"
        raise RenameRefused(f"`{occurrence.text}` is not {what}; there is nothing to rename")
    return occurrence


def not_a_name(line_text: str, character: int) -> str:
    """Why the token under the cursor is not something to rename."""
    token = next((m.group() for m in TOKEN.finditer(line_text)
                  if m.start() <= character <= m.end()), "")
    if token.startswith(":"):
        return f"`{token}` is a keyword of PDDL; it cannot be renamed"
    if token.lower() == "path":
        return "`path` is tampddl's motion constraint, a built-in; it cannot be renamed"
    if token in OPERATORS or token.lower() in KEYWORDS:
        return f"`{token}` is a built-in of PDDL; it cannot be renamed"
    return ("nothing to rename here: put the cursor on a predicate, function, type, object, "
            "action or variable")


def rename(index: Index, file: Path, line: int, character: int, line_text: str,
           new_text: str) -> Edits:
    """The edits renaming the symbol under the cursor to `new_text`."""
    occurrence = renamable(index, file, line, character, line_text)
    symbols = {o.symbol for o in index.at(file, line, character)}
    symbol = occurrence.symbol
    new_text = valid_name(symbol, new_text.strip())
    if new_text.lower() != symbol.name:
        for each in symbols:
            refuse_clash(index, each, new_text)
    edits: Edits = {}
    for place in index.of(symbols):
        edits.setdefault(place.file, []).append((place.span, new_text))
    return edits


def valid_name(symbol: Symbol, text: str) -> str:
    """`text` as the new name of `symbol`; a variable's `?` may be left out."""
    if symbol.kind == "variable":
        text = text if text.startswith("?") else "?" + text
        if NAME.fullmatch(text[1:]) is None:
            raise RenameRefused(f"`{text}` is not a PDDL variable: `?` then a letter or `_`, "
                                "then letters, digits, `-` or `_`")
        return text
    if text.startswith("?"):
        raise RenameRefused(f"`{text}`: only variables start with `?`; a "
                            f"{KIND_NAMES[symbol.kind]} is a plain name")
    if NAME.fullmatch(text) is None:
        raise RenameRefused(f"`{text}` is not a PDDL name: a letter or `_`, then letters, "
                            "digits, `-` or `_`")
    if text.lower() in KEYWORDS:
        raise RenameRefused(f"`{text}` is a keyword of PDDL; choose another name")
    if text.lower() in MEANINGFUL_FUNCTIONS:
        raise RenameRefused(f"`{text}` has a meaning of its own to planners; choose another "
                            "name")
    return text


def refuse_clash(index: Index, symbol: Symbol, new_text: str) -> None:
    """Refuse `new_text` when it is already declared where `symbol` is."""
    new = new_text.lower()
    if symbol.kind == "variable":
        refuse_variable_clash(index, symbol, new_text)
        return
    if symbol.kind in ("predicate", "function"):
        for kind in ("predicate", "function"):
            if new in index.declared(kind):
                raise RenameRefused(f"a {kind} `{new_text}` is already declared in the domain")
    elif symbol.kind == "type" and new in BUILTIN_TYPES:
        raise RenameRefused(f"`{new_text}` is a built-in type; choose another name")
    elif symbol.kind == "type" and new in index.declared("type"):
        raise RenameRefused(f"a type `{new_text}` is already declared in the domain")
    elif symbol.kind == "action" and new in index.declared("action"):
        raise RenameRefused(f"an action `{new_text}` is already declared in the domain")
    elif symbol.kind == "object":
        scopes = None if symbol.scope == () else [(), symbol.scope]
        if new in index.declared("object", scopes):
            where = "a constant of the domain or an object of the problem" if scopes else \
                "a constant or an object of a problem of this domain"
            raise RenameRefused(f"`{new_text}` is already declared as {where}")
    refuse_manifest_clash(index, symbol, new_text)


def refuse_manifest_clash(index: Index, symbol: Symbol, new_text: str) -> None:
    """Two keys of one manifest section would collide."""
    sections = ("types",) if symbol.kind == "type" else OBJECT_SECTIONS
    for occurrence in index.of({symbol}):
        keys = index.manifest_keys.get(occurrence.file, {})
        for section in sections:
            if new_text in keys.get(section, ()):
                raise RenameRefused(f"`{new_text}` is already a key of `{section}` in "
                                    f"{occurrence.file.name}")


def refuse_variable_clash(index: Index, symbol: Symbol, new_text: str) -> None:
    """A variable keeps its meaning: the new name may be neither in scope where it is
    bound nor used inside its scope (an inner binder, or a variable from outside)."""
    binder = index.binders[symbol]
    new = new_text.lower()
    if new in binder.visible:
        raise RenameRefused(f"`{new_text}` is already declared in this scope")
    for other in index.occurrences:
        if other.symbol.kind == "variable" and other.symbol.name == new \
                and other.file == binder.file and inside(other.span, binder.region):
            raise RenameRefused(f"`{new_text}` is already used inside the scope of "
                                f"`{symbol.name}` (line {other.span.line})")


def inside(span: Span, region: Span) -> bool:
    return (region.line, region.column) <= (span.line, span.column) and \
        (span.end_line, span.end_column) <= (region.end_line, region.end_column)
