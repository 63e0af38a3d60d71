"""PDDL 2.2 / 3 constructs tampddl does not take, named once each and cut out before parsing.

Preferences and state-trajectory constraints are reported with their own code (U001, U002)
at the form that uses them. The form is then overwritten in place (same length, newlines
kept, so every other position is unchanged): a preference by `(and)`, anything else by
blanks. The rest of the file is parsed and checked as usual, and nothing is reported as a
consequence of the cut. (Durative actions and timed initial literals are read: see the
grammar.)
"""

from __future__ import annotations

from dataclasses import dataclass, field

from tampddl.diagnostics import DiagnosticSink, Span
from tampddl.syntax.scan import scan_code

# A cheap test first: most files use none of these, and need no form tree.
# (Words searched in the lower-cased text: one case-insensitive regex alternation took
# longer than parsing a small file.)
TRIGGER_WORDS = ("preference", "is-violated", ":constraints")


@dataclass
class Form:
    """A bracketed form of the source: offsets of its `(` and after its `)`, its words."""

    start: int
    end: int = -1
    words: list[str] = field(default_factory=list)  # the tokens directly inside, in order
    children: list["Form"] = field(default_factory=list)

    @property
    def head(self) -> str:
        return self.words[0].lower() if self.words and self.words[0] != "(" else ""

    def subforms(self):
        """Every form inside this one, outermost first."""
        stack = list(reversed(self.children))
        while stack:
            form = stack.pop()
            yield form
            stack.extend(reversed(form.children))


def read_forms(text: str) -> list[Form]:
    """The top-level forms; `words` holds each atom and a `(` per child form.

    Called only on text whose brackets balance (the parenthesis scan runs first)."""
    roots: list[Form] = []
    stack: list[Form] = []
    previous = 0
    for offset, _line, _column, char in scan_code(text):
        if stack:
            stack[-1].words.extend(tokens(text[previous:offset]))
        previous = offset + 1
        if char == "(":
            form = Form(offset)
            if stack:
                stack[-1].children.append(form)
                stack[-1].words.append("(")
            else:
                roots.append(form)
            stack.append(form)
        elif char == ")" and stack:
            stack.pop().end = offset + 1
    return roots


def tokens(chunk: str) -> list[str]:
    """The words of a stretch of text between brackets, without comments."""
    return [w for line in chunk.split("\n") for w in line.split(";", 1)[0].split()]


@dataclass
class Cutter:
    text: str
    file: str
    sink: DiagnosticSink
    cuts: list[tuple[Form, bool]] = field(default_factory=list)  # (form, keep as `(and)`)

    def report(self, form: Form, code: str, message: str) -> None:
        """At the form's `(` and its first word."""
        line, column = position(self.text, form.start)
        word = form.words[0] if form.words else ""
        on_line = self.text.startswith(word, form.start + 1)
        width = 1 + len(word) if word and on_line else 1
        self.sink.add(self.file, Span(line, column, line, column + width), code, message)

    def definition(self, define: Form) -> None:
        preferences = 0
        for section in define.children:
            preferences += self.section(section)
        metric = next((s for s in define.children if s.head == ":metric"), None)
        if metric is not None:
            self.metric(metric, report=preferences == 0)

    def section(self, section: Form) -> int:
        """Cut what the section does not allow; the number of preferences reported."""
        head = section.head
        if head == ":constraints":
            self.report(section, "U002", "PDDL 3 state-trajectory constraints "
                        "(`:constraints`) are not supported; this section is skipped")
        if head == ":metric":
            return 0
        count = self.preferences(section)
        if head == ":constraints":
            self.cuts.append((section, False))
        return count

    def preferences(self, section: Form) -> int:
        """Report every preference; cut each one, or the `forall` that quantifies it."""
        count, cut_end = 0, -1  # subforms come in text order: a cut covers what follows
        for form in section.subforms():
            outer = form.start >= cut_end
            if form.head == "forall" and outer and preference_body(form) is not None:
                self.cuts.append((form, True))
                cut_end = form.end
            elif form.head == "preference":
                count += 1
                self.report(form, "U001", "PDDL 3 preferences are not supported; "
                            "this preference is skipped")
                if outer:
                    self.cuts.append((form, True))
                    cut_end = form.end
        return count

    def metric(self, metric: Form, report: bool) -> None:
        uses = [f for f in metric.subforms() if f.head == "is-violated"]
        if not uses:
            return
        if report:  # otherwise a consequence of the preferences already reported
            self.report(uses[0], "U001", "PDDL 3 preferences are not supported; this "
                        "metric weighs violated preferences (`is-violated`) and is skipped")
        self.cuts.append((metric, False))

    def result(self) -> str:
        chars = list(self.text)
        for form, keep_and in self.cuts:
            blank(chars, form, keep_and)
        return "".join(chars)


def preference_body(form: Form) -> Form | None:
    """The preference a `forall` (possibly nested) quantifies over, or None."""
    body = form.children[-1] if len(form.children) == 2 else None
    while body is not None and body.head == "forall":
        body = body.children[-1] if len(body.children) == 2 else None
    return body if body is not None and body.head == "preference" else None


def blank(chars: list[str], form: Form, keep_and: bool) -> None:
    """Overwrite a form with spaces (newlines kept), or with `(and)` and spaces."""
    inner = [i for i in range(form.start, form.end) if chars[i] != "\n"]
    for i in inner:
        chars[i] = " "
    if keep_and:
        chars[form.start], chars[form.end - 1] = "(", ")"
        for i, letter in zip(inner[1:4], "and"):
            chars[i] = letter


def position(text: str, offset: int) -> tuple[int, int]:
    line = text.count("\n", 0, offset) + 1
    return line, offset - (text.rfind("\n", 0, offset) + 1) + 1


def may_need_cut(text: str) -> bool:
    """False when the text certainly holds none of the unsupported constructs."""
    lowered = text.lower()
    return any(word in lowered for word in TRIGGER_WORDS)


def cut_unsupported(text: str, file: str, sink: DiagnosticSink) -> str:
    """Report each unsupported construct once and return the text without them."""
    if not may_need_cut(text):
        return text
    cutter = Cutter(text, file, sink)
    for define in read_forms(text):
        cutter.definition(define)
    return cutter.result() if cutter.cuts else text
