"""The checked model ("Task"): names resolved, types known, motion constraints explicit.

Every later stage (lowering, solving, validation) reads this, never the AST. Expressions
are small trees, never changed once built; each node keeps the span of its source for
later diagnostics. Nodes are slotted and not frozen, as the AST's are (a frozen dataclass's
`__init__` costs four times as much, and a large `:init` makes millions of them); they
hash by value as frozen ones did.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Union

from tampddl.diagnostics import Located, Span

OBJECT = "object"
MOVABLE = "movable"
CONFIGURATION = "configuration"
NUMBER = "number"
BUILTIN_TYPES = (OBJECT, MOVABLE, CONFIGURATION)
# The type of a name typed with an undeclared type (reported once, N004): it fits wherever
# a type is expected, so its uses are not reported again. Never a PDDL name (`?`).
UNKNOWN = "?unknown"

# A type expression: one type, or the members of an `either`.
TypeExpr = tuple[str, ...]


@dataclass(slots=True, unsafe_hash=True)
class TypeDecl:
    name: str
    parent: str | None  # None only for `object`
    span: Span | None
    either_parents: TypeExpr = ()  # `a - (either b c)`: a is a subtype of each member


@dataclass(slots=True, unsafe_hash=True)
class Parameter:
    name: str  # with its `?`
    type: TypeExpr
    span: Span | None = field(default=None, compare=False)


@dataclass(slots=True, unsafe_hash=True)
class Predicate:
    name: str
    parameters: tuple[Parameter, ...]
    span: Span | None = field(default=None, compare=False)


@dataclass(slots=True, unsafe_hash=True)
class Function:
    name: str
    parameters: tuple[Parameter, ...]
    type: TypeExpr  # ("number",) for numeric fluents, an object type for object fluents
    span: Span | None = field(default=None, compare=False)

    @property
    def is_numeric(self) -> bool:
        return self.type == (NUMBER,)


# ------------------------------------------------------------------ expressions


@dataclass(slots=True, unsafe_hash=True)
class Var:
    name: str
    type: TypeExpr
    span: Span | None = field(default=None, compare=False)


@dataclass(slots=True, unsafe_hash=True)
class Obj:
    """An object as a term. Every use of a declared object is one shared Obj, located at
    the declaration (a large `:init` names objects millions of times; where each use is
    written is the span of the atom holding it, and the AST's)."""

    name: str
    type: TypeExpr
    at: Located | None = field(default=None, compare=False)

    @property
    def span(self) -> Span | None:
        return None if self.at is None else self.at.span


@dataclass(slots=True, unsafe_hash=True, init=False)
class ObjectDecl:
    """A declared object: its one term (name, type, where it is declared) and whether it
    is a domain constant. A large problem declares many objects: nothing is kept twice."""

    term: Obj  # the term standing for this object wherever it is named
    constant: bool  # declared in the domain's :constants

    def __init__(self, name: str, type: TypeExpr, at: Located | None, constant: bool):
        self.term = Obj(name, type, at)
        self.constant = constant

    @property
    def name(self) -> str:
        return self.term.name

    @property
    def type(self) -> TypeExpr:
        return self.term.type

    @property
    def span(self) -> Span | None:
        return self.term.span


@dataclass(slots=True, unsafe_hash=True)
class FluentTerm:
    function: Function
    args: tuple["Term", ...]
    span: Span | None = field(default=None, compare=False)


Term = Union[Var, Obj, FluentTerm]


@dataclass(slots=True, unsafe_hash=True)
class Num:
    value: float
    text: str
    span: Span | None = field(default=None, compare=False)


@dataclass(slots=True, unsafe_hash=True)
class Arith:
    op: str  # + - * /  (unary minus has one argument)
    args: tuple["NumExpr", ...]
    span: Span | None = field(default=None, compare=False)


NumExpr = Union[Num, Arith, FluentTerm]


@dataclass(slots=True, unsafe_hash=True)
class PredAtom:
    predicate: Predicate
    args: tuple[Term, ...]
    at: Located | None = field(default=None, compare=False)  # the AST atom, or a span

    @property
    def span(self) -> Span | None:
        return None if self.at is None else self.at.span


@dataclass(slots=True, unsafe_hash=True)
class Equals:
    """Equality of objects: variables, constants or object fluents."""

    left: Term
    right: Term
    span: Span | None = field(default=None, compare=False)


@dataclass(slots=True, unsafe_hash=True)
class Compare:
    """A numeric comparison; `=` between numbers lands here too."""

    op: str
    left: NumExpr
    right: NumExpr
    span: Span | None = field(default=None, compare=False)


@dataclass(slots=True, unsafe_hash=True)
class AndF:
    parts: tuple["Formula", ...]
    span: Span | None = field(default=None, compare=False)


@dataclass(slots=True, unsafe_hash=True)
class OrF:
    parts: tuple["Formula", ...]
    span: Span | None = field(default=None, compare=False)


@dataclass(slots=True, unsafe_hash=True)
class NotF:
    part: "Formula"
    span: Span | None = field(default=None, compare=False)


@dataclass(slots=True, unsafe_hash=True)
class ImplyF:
    left: "Formula"
    right: "Formula"
    span: Span | None = field(default=None, compare=False)


@dataclass(slots=True, unsafe_hash=True)
class QuantF:
    kind: str  # forall | exists
    variables: tuple[Var, ...]
    body: "Formula"
    span: Span | None = field(default=None, compare=False)


Formula = Union[PredAtom, Equals, Compare, AndF, OrF, NotF, ImplyF, QuantF]


# ------------------------------------------------------------------ effects


@dataclass(slots=True, unsafe_hash=True)
class AddEff:
    atom: PredAtom


@dataclass(slots=True, unsafe_hash=True)
class DelEff:
    atom: PredAtom


@dataclass(slots=True, unsafe_hash=True)
class AssignEff:
    op: str  # assign increase decrease scale-up scale-down
    fluent: FluentTerm
    value: Union[NumExpr, Term]
    span: Span | None = field(default=None, compare=False)


@dataclass(slots=True, unsafe_hash=True)
class AndEff:
    parts: tuple["Effect", ...]


@dataclass(slots=True, unsafe_hash=True)
class ForallEff:
    variables: tuple[Var, ...]
    body: "Effect"


@dataclass(slots=True, unsafe_hash=True)
class WhenEff:
    condition: Formula
    body: "Effect"


Effect = Union[AddEff, DelEff, AssignEff, AndEff, ForallEff, WhenEff]


# ------------------------------------------------------------------ motion


@dataclass(slots=True, unsafe_hash=True)
class ObstacleSpec:
    """`(MOVABLE CONF)`, or a `forall` over `variables` of such pairs; with a `condition`
    (the conjunction of the `when`s around it) the obstacle is present only in the states
    where the condition holds when the action starts. The condition may name the action's
    parameters and `variables`."""

    movable: Term
    configuration: Term
    variables: tuple[Var, ...] = ()
    span: Span | None = field(default=None, compare=False)
    condition: Formula | None = None


@dataclass(slots=True, unsafe_hash=True)
class MotionConstraint:
    """`(path MOVABLE START WAYPOINT+ :carry (CARRIED*) :avoid OBSTACLES*)`: `carried` are
    movables that ride with `movable`, each at its manifest grasp; the moving body is their
    union, and none of them is an obstacle of this motion."""

    movable: Term
    start: Term
    waypoints: tuple[Term, ...]
    obstacles: tuple[ObstacleSpec, ...]
    span: Span | None = field(default=None, compare=False)
    carried: tuple[Term, ...] = ()


@dataclass(slots=True, unsafe_hash=True)
class Action:
    name: str
    parameters: tuple[Var, ...]
    precondition: Formula | None  # without the motion constraints
    motion: tuple[MotionConstraint, ...]
    effect: Effect | None
    span: Span | None = field(default=None, compare=False)
    name_span: Span | None = None


# ------------------------------------------------------------------ durative actions

# Times within a durative action: its start, its end, and (conditions only) the open
# interval between them, `over all`.
START, END, OVER_ALL = "start", "end", "all"
DURATION = "?duration"


@dataclass(slots=True, unsafe_hash=True)
class TimedCondition:
    when: str  # START, END or OVER_ALL
    formula: Formula
    span: Span | None = field(default=None, compare=False)


@dataclass(slots=True, unsafe_hash=True)
class TimedEffect:
    when: str  # START or END
    effect: Effect
    span: Span | None = field(default=None, compare=False)


@dataclass(slots=True, unsafe_hash=True)
class ContinuousEffect:
    """`(increase f (* #t rate))` (or decrease): f changes at `rate` per time unit from the
    action's start to its end."""

    op: str  # increase | decrease
    fluent: FluentTerm
    rate: NumExpr
    span: Span | None = field(default=None, compare=False)


MOTION_TIME = "motion-time"


@dataclass(slots=True, unsafe_hash=True)
class MotionTime:
    """`(motion-time)` in a duration: the time the action's motion takes along its path at
    the movable's speed limits (the manifest's `max_speed`, `max_turn_rate`), the longest
    when the action has several."""

    span: Span | None = field(default=None, compare=False)


@dataclass(slots=True, unsafe_hash=True)
class DurationBound:
    """One comparison of `:duration`: `?duration OP value`."""

    op: str  # = <= >= < >
    value: NumExpr | MotionTime
    span: Span | None = field(default=None, compare=False)


@dataclass(slots=True, unsafe_hash=True)
class DurativeAction:
    """A PDDL 2.1 durative action. `?duration` in its conditions and effects is a numeric
    `Var` named DURATION. `motion` are its `(over all (path ...))` conditions: each motion
    happens over the whole interval; `continuous` are its effects over the whole duration."""

    name: str
    parameters: tuple[Var, ...]
    duration: tuple[DurationBound, ...]
    conditions: tuple[TimedCondition, ...]
    effects: tuple[TimedEffect, ...]
    span: Span | None = field(default=None, compare=False)
    name_span: Span | None = None
    motion: tuple[MotionConstraint, ...] = ()
    continuous: tuple[ContinuousEffect, ...] = ()

    @property
    def precondition(self) -> Formula | None:
        """Every condition at once, for analyses that do not depend on time."""
        return AndF(tuple(c.formula for c in self.conditions)) if self.conditions else None

    @property
    def effect(self) -> Effect | None:
        """Every effect at once, for analyses that do not depend on time."""
        return AndEff(tuple(e.effect for e in self.effects)) if self.effects else None

    @property
    def motion_time_bound(self) -> str | None:
        """`=` or `>=` when the duration is bound by `(motion-time)`, else None."""
        return next((b.op for b in self.duration if isinstance(b.value, MotionTime)), None)


@dataclass(slots=True, unsafe_hash=True)
class DerivedPredicate:
    predicate: Predicate
    variables: tuple[Var, ...]
    body: Formula
    span: Span | None = field(default=None, compare=False)


# ------------------------------------------------------------------ task


@dataclass(slots=True, unsafe_hash=True)
class InitValue:
    """A true atom, or a fluent's initial value (number or object)."""

    target: Union[PredAtom, FluentTerm]
    value: Union[bool, Num, Obj]
    at: Located | None = field(default=None, compare=False)  # the AST element, or a span

    @property
    def span(self) -> Span | None:
        return None if self.at is None else self.at.span


@dataclass(slots=True, unsafe_hash=True)
class TimedInitValue:
    """A PDDL 2.2 timed initial literal: `value` becomes true (or false) at `time`."""

    time: Num
    value: InitValue
    span: Span | None = field(default=None, compare=False)


@dataclass(slots=True, unsafe_hash=True)
class MetricSpec:
    direction: str  # minimize | maximize
    expression: NumExpr
    span: Span | None = field(default=None, compare=False)


@dataclass
class Task:
    """A checked domain, and when a problem was given, the problem bound to it."""

    domain_name: str
    domain_file: str
    requirements: frozenset[str]
    types: dict[str, TypeDecl]
    predicates: dict[str, Predicate]
    functions: dict[str, Function]
    constants: dict[str, ObjectDecl]
    actions: dict[str, Action | DurativeAction]
    derived: dict[str, DerivedPredicate] = field(default_factory=dict)
    problem_name: str | None = None
    problem_file: str | None = None
    objects: dict[str, ObjectDecl] = field(default_factory=dict)
    init: list[InitValue] = field(default_factory=list)
    timed_init: list[TimedInitValue] = field(default_factory=list)
    goal: Formula | None = None
    metric: MetricSpec | None = None
    map_file: str | None = None  # absolute path of the manifest, when the problem has one
    manifest: object | None = None  # tampddl.manifest.Manifest once bound

    @property
    def all_objects(self) -> dict[str, ObjectDecl]:
        """Constants first, then problem objects, in declaration order."""
        return {**self.constants, **self.objects}

    @property
    def is_temporal(self) -> bool:
        """Durative actions or timed initial literals: a plan needs start times."""
        return bool(self.timed_init) or any(isinstance(a, DurativeAction)
                                            for a in self.actions.values())

    @property
    def has_motion(self) -> bool:
        return any(action.motion for action in self.actions.values())
