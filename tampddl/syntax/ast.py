"""AST of the PDDL dialect. Every node knows the span of the text it came from.

Words (names, variables, constants) hold their line and column and make their span when
asked; a term is the word itself. A large problem is millions of words: a span object and
a node around each name were most of its AST.

Names are stored lower-cased (PDDL is case-insensitive); `text` keeps what the user wrote
for messages. The AST is purely syntactic: whether `(f x)` is a predicate, a function or an
object fluent is decided by the checker.

Nodes are slotted dataclasses (a large problem makes millions of them: no `__dict__` each)
and are not frozen, because a frozen dataclass's `__init__` costs four times as much;
nothing changes a node once it is built. They hash by value as frozen ones did.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Union

from tampddl.diagnostics import Span


class Word:
    """A word as written: its `text`, its lower-cased `key` and where it starts.

    A word never spans lines, so its line and column locate it; its span is made when asked.
    A large problem has millions of words, and a span object for each was a third of the
    AST. Words compare and hash by kind, text and position, as the dataclasses did."""

    __slots__ = ("text", "key", "line", "column")

    def __init__(self, text: str, span: Span):
        if span.end_line != span.line or span.end_column != span.column + len(text):
            raise ValueError(f"{text!r} is not a word at {span}")
        self.text = text
        self.key = text.lower()
        self.line = span.line
        self.column = span.column

    @property
    def span(self) -> Span:
        line = self.line
        return tuple.__new__(Span, (line, self.column, line, self.column + len(self.text)))

    def __eq__(self, other: object) -> bool:
        return (other.__class__ is self.__class__ and self.text == other.text
                and self.line == other.line and self.column == other.column)

    def __hash__(self) -> int:
        return hash((self.__class__.__name__, self.text, self.line, self.column))

    def __repr__(self) -> str:
        return f"{self.__class__.__name__}({self.text!r}, {self.span!r})"


class Name(Word):
    """A name: of a predicate, type, object, action, section keyword, ..."""

    __slots__ = ()


@dataclass(slots=True, unsafe_hash=True)
class TypeRef:
    """A type in a typed list: one name, or `(either a b ...)`."""

    names: tuple[Name, ...]
    span: Span
    either: bool = False


@dataclass(slots=True, unsafe_hash=True)
class Typed:
    """One entry of a typed list: `?x - t` or `a - t`; `type` is None when omitted."""

    name: Name
    type: TypeRef | None


# ------------------------------------------------------------------ terms and numbers


class Leaf(Word):
    """A variable or a constant term: the word itself, with no node around it (a term
    of `:init` is one object, not a node holding a name). `name` is the word, for the
    readers that take a term's name."""

    __slots__ = ()

    def __init__(self, name: Word):
        self.text, self.key, self.line, self.column = name.text, name.key, name.line, name.column

    @property
    def name(self) -> Word:
        return self


class Variable(Leaf):
    __slots__ = ()


class Constant(Leaf):
    __slots__ = ()


@dataclass(slots=True, unsafe_hash=True)
class FunctionTerm:
    """`(f t1 ... tn)` or a bare 0-ary `f` in a function head."""

    name: Name
    args: tuple["Term", ...]
    span: Span
    parenthesized: bool = True


Term = Union[Variable, Constant, FunctionTerm]


@dataclass(slots=True, unsafe_hash=True)
class Number:
    value: float
    text: str
    span: Span


@dataclass(slots=True, unsafe_hash=True)
class TimeTick:
    """`#t`, the time since the start of a durative action, in a continuous effect."""

    span: Span


@dataclass(slots=True, unsafe_hash=True)
class Arithmetic:
    op: str
    args: tuple["NumericExpr", ...]
    span: Span


NumericExpr = Union[Number, Arithmetic, Variable, Constant, FunctionTerm, TimeTick]


# ------------------------------------------------------------------ goal descriptions


class Atom:
    """`(NAME TERM*)`: `predicate`, `args` and `span`, in one of two layouts. Most of a
    large problem is atoms written `(on b12 b11)`, on one line with one space between
    words: a `TightAtom` keeps only its words' spellings and where it opens, and makes its
    names when asked; any other atom is a `SpacedAtom`. `atom` picks the layout."""

    __slots__ = ()
    predicate: Name
    args: tuple[Term, ...]
    span: Span


# What a word is: a name, or a variable (`?x`)
NAME_WORD, VARIABLE_WORD = 1, 2
# A word of a tight atom: its text when that is its key (lower-case, as most PDDL is),
# else (text, key). One string shared by every use in a file, and no object of its own.
Spelling = Union[str, tuple[str, str]]


def spelling(text: str, key: str) -> Spelling:
    return text if text == key else (text, key)


@dataclass(slots=True, unsafe_hash=True, init=False)
class SpacedAtom(Atom):
    """An atom in any layout: its names and terms, and its place in four fields."""

    predicate: Name
    args: tuple[Term, ...]
    line: int
    column: int
    end_line: int
    end_column: int

    def __init__(self, predicate: Name, args: tuple[Term, ...], span: Span):
        self.predicate = predicate
        self.args = args
        self.line, self.column, self.end_line, self.end_column = span

    @property
    def span(self) -> Span:
        return tuple.__new__(Span, (self.line, self.column, self.end_line, self.end_column))


@dataclass(slots=True, unsafe_hash=True)
class TightAtom(Atom):
    """`(p a ?x)` on one line, `(` and `)` against the first and last words, one column
    between words: the spellings of the words and the place of `(` give every position."""

    words: tuple[Spelling, ...]  # the predicate's, then each argument's
    line: int
    column: int

    @property
    def predicate(self) -> Name:
        return made_word(Name, self.words[0], self.line, self.column + 1)

    @property
    def args(self) -> tuple[Term, ...]:
        words, line = self.words, self.line
        column = self.column + len(text_of(words[0])) + 2
        args = []
        for word in words[1:]:
            text = text_of(word)
            args.append(made_word(Variable if text[0] == "?" else Constant, word, line,
                                  column))
            column += len(text) + 1
        return tuple(args)

    @property
    def span(self) -> Span:
        words, line = self.words, self.line
        end = self.column + sum(len(text_of(word)) for word in words) + len(words) + 1
        return tuple.__new__(Span, (line, self.column, line, end))


def text_of(word: Spelling) -> str:
    return word if word.__class__ is str else word[0]


def made_word(kind: type, word: Spelling, line: int, column: int) -> Word:
    made = object.__new__(kind)
    if word.__class__ is str:
        made.text = made.key = word
    else:
        made.text, made.key = word
    made.line, made.column = line, column
    return made


def atom(predicate: Name, args: tuple[Term, ...], span: Span) -> Atom:
    """The atom in the layout that fits how it is written (TightAtom when it can be)."""
    line, column, end_line, end_column = span
    place = column + 1
    for word in (predicate, *args):
        if not isinstance(word, (Name, Leaf)) or word.line != line or word.column != place:
            return SpacedAtom(predicate, args, span)
        place += len(word.text) + 1
    if end_line != line or end_column != place:
        return SpacedAtom(predicate, args, span)
    return TightAtom(tuple(spelling(w.text, w.key) for w in (predicate, *args)), line, column)


@dataclass(slots=True, unsafe_hash=True)
class ObstacleCondition:
    """The CONDITION of a `(when CONDITION OBSTACLE)` inside `:avoid`. `bound` counts the
    obstacle's variables declared outside the `when` (the first `bound` of them): only
    those are in scope in the condition."""

    formula: "Formula"
    bound: int
    span: Span


@dataclass(slots=True, unsafe_hash=True)
class Obstacle:
    """`(MOVABLE CONF)` inside `:avoid`, under any nesting of `(forall (VARS) ...)` and
    `(when CONDITION ...)`, kept flat: the variables of every enclosing `forall`, outermost
    first, and the conditions of every enclosing `when`; the span is the outermost form's."""

    movable: Term
    configuration: Term
    variables: tuple[Typed, ...]
    span: Span
    conditions: tuple[ObstacleCondition, ...] = ()


def obstacle_forall(variables: tuple[Typed, ...], inner: Obstacle, span: Span) -> Obstacle:
    """`(forall (VARIABLES) INNER)`: the inner conditions see these variables too."""
    shifted = tuple(ObstacleCondition(c.formula, c.bound + len(variables), c.span)
                    for c in inner.conditions)
    return Obstacle(inner.movable, inner.configuration, variables + inner.variables, span,
                    shifted)


def obstacle_when(condition: "Formula", inner: Obstacle, span: Span) -> Obstacle:
    """`(when CONDITION INNER)`: the condition sees none of the inner variables."""
    return Obstacle(inner.movable, inner.configuration, inner.variables, span,
                    (ObstacleCondition(condition, 0, span), *inner.conditions))


@dataclass(slots=True, unsafe_hash=True)
class PathAtom:
    """`(path MOVABLE START WAYPOINT+ [:carry (TERM*)] [:avoid OBSTACLE*])` as written.

    Also produced for any atom carrying `:carry` or `:avoid`; the checker rejects those
    that are not `path`, and reads `path` without either as an ordinary atom where the
    domain declares a `path` predicate of its own. `avoid_span` is None without `:avoid`,
    `carry_span` None without `:carry`.
    """

    head: Name
    args: tuple[Term, ...]
    obstacles: tuple[Obstacle, ...]
    avoid_span: Span | None
    span: Span
    carried: tuple[Term, ...] = ()
    carry_span: Span | None = None


@dataclass(slots=True, unsafe_hash=True)
class And:
    parts: tuple["Formula", ...]
    span: Span


@dataclass(slots=True, unsafe_hash=True)
class Or:
    parts: tuple["Formula", ...]
    span: Span


@dataclass(slots=True, unsafe_hash=True)
class Not:
    part: "Formula"
    span: Span


@dataclass(slots=True, unsafe_hash=True)
class Imply:
    left: "Formula"
    right: "Formula"
    span: Span


@dataclass(slots=True, unsafe_hash=True)
class Quantified:
    kind: str  # "forall" | "exists"
    variables: tuple[Typed, ...]
    body: "Formula"
    span: Span


@dataclass(slots=True, unsafe_hash=True)
class Comparison:
    op: str  # = < <= > >=
    left: NumericExpr
    right: NumericExpr
    span: Span


@dataclass(slots=True, unsafe_hash=True)
class Timed:
    """`(at start φ)`, `(at end φ)`, `(over all φ)`: `when` is start, end or all."""

    when: str
    part: "Formula"
    span: Span


Formula = Union[Atom, PathAtom, And, Or, Not, Imply, Quantified, Comparison, Timed]


# ------------------------------------------------------------------ effects


@dataclass(slots=True, unsafe_hash=True)
class AddEffect:
    atom: Atom


@dataclass(slots=True, unsafe_hash=True)
class DeleteEffect:
    atom: Atom
    span: Span


@dataclass(slots=True, unsafe_hash=True)
class NumericEffect:
    op: str  # assign increase decrease scale-up scale-down
    head: FunctionTerm
    value: NumericExpr
    span: Span


@dataclass(slots=True, unsafe_hash=True)
class AndEffect:
    parts: tuple["Effect", ...]
    span: Span


@dataclass(slots=True, unsafe_hash=True)
class ForallEffect:
    variables: tuple[Typed, ...]
    body: "Effect"
    span: Span


@dataclass(slots=True, unsafe_hash=True)
class WhenEffect:
    condition: Formula
    body: "Effect"
    span: Span


@dataclass(slots=True, unsafe_hash=True)
class TimedEffect:
    """`(at start e)` or `(at end e)` (`over all` parses too; the checker refuses it)."""

    when: str
    body: "Effect"
    span: Span


Effect = Union[AddEffect, DeleteEffect, NumericEffect, AndEffect, ForallEffect, WhenEffect,
               TimedEffect]


# ------------------------------------------------------------------ definitions


@dataclass(slots=True, unsafe_hash=True)
class Requirement:
    text: str
    span: Span

    @property
    def key(self) -> str:
        return self.text.lower()


@dataclass(slots=True, unsafe_hash=True)
class Signature:
    """A predicate or function declaration; `type` is the function's value type."""

    name: Name
    parameters: tuple[Typed, ...]
    span: Span
    type: TypeRef | None = None


@dataclass(slots=True, unsafe_hash=True)
class Action:
    name: Name
    parameters: tuple[Typed, ...]
    precondition: Formula | None
    effect: Effect | None
    span: Span
    # sections as written, to report duplicates and omissions at their keyword
    sections: tuple[Name, ...] = ()


@dataclass(slots=True, unsafe_hash=True)
class DurativeAction:
    """A PDDL 2.1 `(:durative-action ...)`; `duration` is the formula over `?duration`."""

    name: Name
    parameters: tuple[Typed, ...]
    duration: Formula | None
    condition: Formula | None
    effect: Effect | None
    span: Span
    sections: tuple[Name, ...] = ()


@dataclass(slots=True, unsafe_hash=True)
class Derived:
    head: Signature
    body: Formula
    span: Span


@dataclass(slots=True, unsafe_hash=True)
class Domain:
    name: Name
    file: str
    span: Span
    requirements: tuple[Requirement, ...] = ()
    types: tuple[Typed, ...] = ()
    constants: tuple[Typed, ...] = ()
    predicates: tuple[Signature, ...] = ()
    functions: tuple[Signature, ...] = ()
    actions: tuple[Action | DurativeAction, ...] = ()  # in the order written
    derived: tuple[Derived, ...] = ()
    # section keywords in order of appearance, for duplicate-section diagnostics
    sections: tuple[Name, ...] = field(default=())


@dataclass(slots=True, unsafe_hash=True)
class InitAssign:
    head: FunctionTerm
    value: NumericExpr
    span: Span


@dataclass(slots=True, unsafe_hash=True)
class InitNot:
    atom: Atom
    span: Span


@dataclass(slots=True, unsafe_hash=True)
class TimedInit:
    """A PDDL 2.2 timed initial literal `(at TIME LITERAL)`."""

    time: Number
    element: Union[Atom, InitAssign, InitNot]
    span: Span


InitElement = Union[Atom, InitAssign, InitNot, TimedInit]


@dataclass(slots=True, unsafe_hash=True)
class Metric:
    direction: str  # minimize | maximize
    expression: NumericExpr
    span: Span


@dataclass(slots=True, unsafe_hash=True)
class MapRef:
    path: str
    span: Span


@dataclass(slots=True, unsafe_hash=True)
class Problem:
    name: Name
    file: str
    span: Span
    domain_name: Name | None = None
    requirements: tuple[Requirement, ...] = ()
    objects: tuple[Typed, ...] = ()
    init: tuple[InitElement, ...] = ()
    goal: Formula | None = None
    metric: Metric | None = None
    map: MapRef | None = None
    sections: tuple[Name, ...] = field(default=())
