"""AST of the PDDL dialect. Every node carries the span of the text it came from.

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


@dataclass(slots=True, unsafe_hash=True)
class Name:
    text: str
    span: Span
    # the lower-cased text, computed once: the checker looks names up by it all the time
    key: str = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        self.key = self.text.lower()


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


@dataclass(slots=True, unsafe_hash=True)
class Variable:
    name: Name

    @property
    def span(self) -> Span:
        return self.name.span


@dataclass(slots=True, unsafe_hash=True)
class Constant:
    name: Name

    @property
    def span(self) -> Span:
        return self.name.span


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


@dataclass(slots=True, unsafe_hash=True)
class Atom:
    predicate: Name
    args: tuple[Term, ...]
    span: Span


@dataclass(slots=True, unsafe_hash=True)
class Obstacle:
    """`(MOVABLE CONF)` or `(forall (VARS) (MOVABLE CONF))` inside `:avoid`."""

    movable: Term
    configuration: Term
    variables: tuple[Typed, ...]
    span: Span


@dataclass(slots=True, unsafe_hash=True)
class PathAtom:
    """`(path MOVABLE START WAYPOINT+ :avoid OBSTACLE*)` as written.

    Also produced for any atom carrying `:avoid`; the checker rejects those that are not
    `path`, and reads `path` without `:avoid` as an ordinary atom where the domain
    declares a `path` predicate of its own.
    """

    head: Name
    args: tuple[Term, ...]
    obstacles: tuple[Obstacle, ...]
    avoid_span: Span | None
    span: Span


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
