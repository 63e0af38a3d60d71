"""The canonical layout of PDDL files (`tampddl fmt`), comments kept.

The formatter works on the S-expression layer only: the file is read into forms, atoms and
comments, and printed again with new whitespace between the same tokens. No token is added,
removed, reordered or changed (not even its case), so the file means what it meant; only a
file that parses is formatted. The layout:

- a form that fits in `WIDTH` columns and holds no comment is printed on one line;
- `(define`, `(:action` and `(:init` always break: each section or `:keyword value` pair on a line of
  its own, indented by two;
- a section (`(:init`, `(:predicates`, ...) that breaks puts each child on its own line,
  indented by two; a single child (`(:goal (and`) stays on the section's line;
- a list of names (`:objects`, `:types`, `:parameters (...)`) that breaks puts each typed
  group (`a b - t`) on a line of its own, aligned, and fills long groups;
- any other form that breaks keeps its first argument on its line and aligns the others
  under it, as Lisp editors do (`(and (p)` / `     (q))`).

A comment stays where it was relative to the tokens around it: after a token on the same
line, or on a line of its own. Blank lines between the children of a broken form are kept
(at most one). Closing brackets gather at the end of the last line.
"""

from __future__ import annotations

from dataclasses import dataclass, field

WIDTH = 100
WHITESPACE = " \t\f\r\n"  # lark's WS; any other character belongs to a token
DELIMITERS = WHITESPACE + '();"'
ALIGN_LIMIT = 40  # beyond this column, children indent by two instead of aligning
ALWAYS_BREAK = {"define", ":action", ":durative-action", ":init"}
SECTION_WITH_HEAD = {":derived"}  # `(:derived (p ?x)` keeps its head on the first line


@dataclass
class Atom:
    text: str
    line: int
    blank_before: bool = False


@dataclass
class Comment:
    text: str
    line: int
    trailing: bool  # written after a token on the same line
    blank_before: bool = False


@dataclass
class Form:
    line: int
    children: list = field(default_factory=list)
    end_line: int = 0
    blank_before: bool = False

    @property
    def head(self) -> str:
        first = self.children[0] if self.children else None
        return first.text.lower() if isinstance(first, Atom) else ""


Item = Atom | Comment | Form


class FormatError(ValueError):
    """The text is not a sequence of balanced forms (the parser reports why)."""


# ------------------------------------------------------------------ reading


def read_items(text: str) -> list[Item]:
    """The top-level items of `text`: forms, stray atoms and comments, with line numbers."""
    root = Form(0)
    stack = [root]
    line, i, n = 1, 0, len(text)
    last_token_line = 0  # line of the last token, to tell a trailing comment
    newlines_since_token = 2
    while i < n:
        char = text[i]
        if char in WHITESPACE:
            if char == "\n":
                line += 1
                newlines_since_token += 1
            i += 1
            continue
        blank = newlines_since_token >= 2
        newlines_since_token = 0
        if char == ";":
            end = text.find("\n", i)
            end = n if end < 0 else end
            trailing = last_token_line == line
            stack[-1].children.append(Comment(text[i:end].rstrip(), line, trailing, blank))
            i = end
        elif char == "(":
            form = Form(line, blank_before=blank)
            stack[-1].children.append(form)
            stack.append(form)
            i += 1
        elif char == ")":
            if len(stack) == 1:
                raise FormatError(f"line {line}: unexpected `)`")
            stack.pop().end_line = line
            i += 1
        else:
            end = string_end(text, i, line) if char == '"' else atom_end(text, i)
            stack[-1].children.append(Atom(text[i:end], line, blank))
            i = end
        last_token_line = line
    if len(stack) > 1:
        raise FormatError(f"line {stack[-1].line}: unclosed `(`")
    return root.children


def atom_end(text: str, start: int) -> int:
    i = start
    while i < len(text) and text[i] not in DELIMITERS:
        i += 1
    return i


def string_end(text: str, start: int, line: int) -> int:
    end = text.find('"', start + 1)
    newline = text.find("\n", start + 1)
    if end < 0 or 0 <= newline < end:
        raise FormatError(f"line {line}: unterminated string")
    return end + 1


# ------------------------------------------------------------------ printing


def format_text(text: str) -> str:
    """`text` in the canonical layout; raises FormatError when the brackets do not balance."""
    items = read_items(text)
    out = Printer()
    out.block(items, 0)
    return out.result()


class Printer:
    """Collects output lines; `lines[-1]` is the line being written."""

    def __init__(self) -> None:
        self.lines: list[str] = [""]
        self.last_was_comment = False  # a comment ends its line: nothing may follow it

    def result(self) -> str:
        lines = [line.rstrip() for line in self.lines]
        while lines and not lines[-1]:
            lines.pop()
        return "\n".join(lines) + "\n" if lines else ""

    @property
    def column(self) -> int:
        return len(self.lines[-1])

    def write(self, text: str) -> None:
        self.lines[-1] += text
        self.last_was_comment = False

    def newline(self, indent: int, blank: bool = False) -> None:
        if self.lines[-1].strip():
            if blank:
                self.lines.append("")
            self.lines.append("")
        self.lines[-1] = " " * indent
        self.last_was_comment = False

    def comment(self, item: Comment, indent: int) -> None:
        if item.trailing and self.lines[-1].strip() and not self.last_was_comment:
            self.write(" " + item.text)
        else:
            self.newline(indent, item.blank_before)
            self.write(item.text)
        self.last_was_comment = True

    def fits(self, text: str) -> bool:
        return self.column + 1 + len(text) <= WIDTH

    # ------------------------------------------------------------- layouts

    def block(self, items: list[Item], indent: int) -> None:
        """Each item on a line of its own at `indent` (a trailing comment stays put)."""
        for item in items:
            if isinstance(item, Comment):
                self.comment(item, indent)
            else:
                self.newline(indent, item.blank_before)
                self.item(item)

    def item(self, item: Item) -> None:
        if isinstance(item, Atom):
            self.write(item.text)
        elif isinstance(item, Form):
            self.form(item)
        else:
            self.comment(item, self.column)

    def form(self, form: Form) -> None:
        start = self.column
        flat = flat_text(form)
        if flat is not None and form.head not in ALWAYS_BREAK and start + len(flat) <= WIDTH:
            self.write(flat)
            return
        children = form.children
        if all(isinstance(c, (Atom, Comment)) or is_either(c) for c in children):
            head = 1 if form.head.startswith(":") or form.head == "either" else 0
            self.write("(" + " ".join(a.text for a in children[:head]))
            self.names(children[head:], start, head)
        else:
            head = leading_atoms(children, form.head)
            self.write("(" + " ".join(a.text for a in children[:head]))
            self.broken(form, children[head:], start, head)
        if self.last_was_comment:
            self.newline(start + 1)
        self.write(")")

    def broken(self, form: Form, rest: list[Item], start: int, head: int) -> None:
        if form.head == "define" and rest and isinstance(rest[0], Form):
            self.write(" ")
            self.item(rest[0])
            rest = rest[1:]
        if form.head in ALWAYS_BREAK:
            self.children(rest, start + 2, glue=False)
        elif form.head.startswith(":") and form.head not in SECTION_WITH_HEAD:
            forms = [c for c in rest if isinstance(c, Form)]
            if len(forms) == 1 and len(rest) == 1:  # `(:goal (and ...` stays on one line
                self.write(" ")
                self.item(rest[0])
            else:
                self.children(rest, start + 2, glue=False)
        else:
            self.aligned(rest, start, head)

    def aligned(self, rest: list[Item], start: int, head: int) -> None:
        """The first argument on the head's line, the others aligned under it."""
        column = self.column + 1
        if column > start + ALIGN_LIMIT or head == 0 or not isinstance(rest[0], (Atom, Form)):
            self.children(rest, start + 2, glue=True)
            return
        self.write(" ")
        self.item(rest[0])
        self.children(rest[1:], column, glue=True, previous=rest[0])

    def children(self, items: list[Item], indent: int, glue: bool,
                 previous: Item | None = None) -> None:
        """One child per line at `indent`. These stay on the line before: a `- type`
        marker and its type, the value after a `:keyword`, and (when `glue`) an atom
        after an atom while the line has room."""
        for item in items:
            if isinstance(item, Comment):
                self.comment(item, indent)
                continue
            if previous is not None and not self.last_was_comment and \
                    stays_on_line(previous, item, glue) and \
                    (not isinstance(item, Atom) or self.fits(item.text)):
                self.write(" ")
            else:
                self.newline(indent, item.blank_before)
            self.item(item)
            previous = item

    def names(self, rest: list[Item], start: int, head: int) -> None:
        """Atoms: typed groups (`a b - t`) one per line, aligned; each group filled."""
        column = self.column + 1 if head else start + 1
        if column > start + ALIGN_LIMIT:
            column = start + 2
        for number, group in enumerate(typed_groups(rest)):
            if number:
                first = group[0]
                self.newline(column, first.blank_before and not isinstance(first, Comment))
            self.fill(group, column, first=not (head and number == 0))

    def fill(self, group: list[Item], column: int, first: bool) -> None:
        """As many items per line as fit; `name - type` is never split."""
        previous = ""
        for index, item in enumerate(group):
            if isinstance(item, Comment):
                self.comment(item, column)
                continue
            text = flat_text(item) if isinstance(item, Form) else item.text
            if self.last_was_comment:
                self.newline(column)
            elif first:
                pass
            elif "-" in (text, previous) or self.fits(text + typed_suffix(group, index)):
                self.write(" ")
            else:
                self.newline(column)
            self.item(item)
            previous, first = text, False


def typed_suffix(group: list[Item], index: int) -> str:
    """` - type` when the item at `index` is the last name before a type marker."""
    rest = group[index + 1: index + 3]
    if len(rest) == 2 and isinstance(rest[0], Atom) and rest[0].text == "-" and \
            not isinstance(rest[1], Comment):
        second = rest[1]
        return " - " + (flat_text(second) if isinstance(second, Form) else second.text)
    return ""


def stays_on_line(previous: Item, item: Item, glue: bool) -> bool:
    if isinstance(previous, Atom) and previous.text.startswith(":"):
        return True  # `:parameters (...)`, `:effect (and ...`
    if isinstance(item, Atom) and item.text == "-" or \
            isinstance(previous, Atom) and previous.text == "-":
        return True
    return glue and isinstance(item, Atom) and isinstance(previous, Atom)


def flat_text(form: Form) -> str | None:
    """The form on one line, or None when it holds a comment."""
    parts: list[str] = []
    for child in form.children:
        if isinstance(child, Comment):
            return None
        if isinstance(child, Form):
            inner = flat_text(child)
            if inner is None:
                return None
            parts.append(inner)
        else:
            parts.append(child.text)
    return "(" + " ".join(parts) + ")"


def leading_atoms(children: list[Item], head: str) -> int:
    """How many atoms open the form's first line: the operator and, for `(:action move`,
    `(domain x)` or `(define`, the name after it."""
    if not children or not isinstance(children[0], Atom):
        return 0
    if head in (":action", ":durative-action", "domain", "problem") and len(children) > 1 \
            and isinstance(children[1], Atom):
        return 2
    return 1


def is_either(item: Item) -> bool:
    return isinstance(item, Form) and item.head == "either"


def typed_groups(items: list[Item]) -> list[list[Item]]:
    """Split after each `- type`: `a b - t c - u d` is [a b - t], [c - u], [d]."""
    groups: list[list[Item]] = [[]]
    index = 0
    while index < len(items):
        groups[-1].append(items[index])
        if isinstance(items[index], Atom) and items[index].text == "-" and \
                index + 1 < len(items) and not isinstance(items[index + 1], Comment):
            groups[-1].append(items[index + 1])
            index += 1
            if index + 1 < len(items):
                groups.append([])
        index += 1
    for before, after in zip(groups, groups[1:]):
        while after and isinstance(after[0], Comment) and after[0].trailing:
            before.append(after.pop(0))
    return [g for g in groups if g]
