"""Name resolution and typing of formulas, terms and effects: AST in, Task expressions out.

One `Resolver` serves a domain (scope: constants) or a problem (constants and objects).
Every problem is reported and resolution carries on, so one run shows every finding;
an unresolvable node becomes None and its parents skip their own checks.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Iterable

from tampddl.check import task as t
from tampddl.check.requirements import FeatureLog
from tampddl.check.types import TypeHierarchy, describe
from tampddl.diagnostics import DiagnosticSink, Note, Span
from tampddl.suggestions import did_you_mean
from tampddl.syntax import ast

Scope = dict[str, t.Var]

# Declared names compared with unknown ones, per file, for "did you mean" (a few seconds at
# most): a broken large problem can have thousands of unknown names and 100k objects.
SUGGESTION_BUDGET = 100_000


@dataclass
class Resolver:
    file: str
    sink: DiagnosticSink
    hierarchy: TypeHierarchy
    predicates: dict[str, t.Predicate]
    functions: dict[str, t.Function]
    objects: dict[str, t.ObjectDecl]
    features: FeatureLog
    path_is_motion: bool = False
    # variables of a `forall` inside the obstacle condition being resolved (P009)
    bound_inside: frozenset[str] = frozenset()
    context: str = "domain"  # shown in "undefined object" messages
    unknown_uses: dict = field(default_factory=dict)  # (code, name) -> (index, spans)
    compared: int = 0  # declared names compared for suggestions (SUGGESTION_BUDGET)

    def error(self, span: Span | None, code: str, message: str) -> None:
        self.sink.add(self.file, span, code, message)

    def unknown(self, name: ast.Name, code: str, message: str,
                candidates: Iterable[str] = ()) -> None:
        """An unknown name is reported at its first use only, as compilers do; `finish`
        counts the other places in a note (`a b - robt` is one place). The message ends
        with the closest `candidates` (the names of its kind in scope), if any is close."""
        key = (code, name.key)
        if key in self.unknown_uses:
            self.unknown_uses[key][1].add(name.span)
            return
        candidates = self.within_budget(candidates)
        self.unknown_uses[key] = (len(self.sink.items), {name.span})
        tail, suggestions = did_you_mean(name.text, name.span, candidates)
        self.sink.add(self.file, name.span, code, message + tail, suggestions=suggestions)

    def within_budget(self, candidates: Iterable[str]) -> Iterable[str]:
        """`candidates`, or none once the file's comparisons would pass the budget."""
        count = len(candidates) if hasattr(candidates, "__len__") else 0
        if self.compared + count > SUGGESTION_BUDGET:
            return ()
        self.compared += count
        return candidates

    def finish(self) -> None:
        for index, spans in self.unknown_uses.values():
            if len(spans) > 1:
                d, more = self.sink.items[index], len(spans) - 1
                note = Note(f"used {more} more time{'s' * (more != 1)} in this file; "
                            "reported at the first use only")
                self.sink.items[index] = replace(d, notes=d.notes + (note,))

    # ------------------------------------------------------------ types and variables

    def type_expr(self, ref: ast.TypeRef | None) -> t.TypeExpr:
        """Resolve a declared type; undeclared names are reported and kept as `object`."""
        if ref is None:
            return (t.OBJECT,)
        if ref.either:
            self.features.use("either", ref.span)
        if ref.names:
            self.features.use("typing", ref.span)
        names: list[str] = []
        for name in ref.names:
            if name.key in self.hierarchy:
                names.append(name.key)
            else:
                self.unknown(name, "N004", f"undeclared type `{name.text}`",
                             self.hierarchy.types)
                names.append(t.UNKNOWN)
        return tuple(dict.fromkeys(names))

    def variables(self, typed: tuple[ast.Typed, ...], what: str) -> tuple[t.Var, ...]:
        result: list[t.Var] = []
        seen: dict[str, Span] = {}
        for item in typed:
            key = item.name.key
            if key in seen:
                self.error(item.name.span, "N005",
                           f"{what} `{item.name.text}` is declared twice in this list")
            seen[key] = item.name.span
            result.append(t.Var(key, self.type_expr(item.type), item.name.span))
        return tuple(result)

    def extend(self, scope: Scope, variables: tuple[t.Var, ...]) -> Scope:
        return {**scope, **{v.name: v for v in variables}}

    # ------------------------------------------------------------ terms

    def unbound(self, node: ast.Variable, scope: Scope) -> None:
        if node.name.key in self.bound_inside:
            self.error(node.span, "P009", f"`{node.name.text}` is bound by a `forall` inside "
                       "this `when`; an obstacle's condition sees only the action's "
                       "parameters and the variables of the `forall`s around it")
        else:
            tail, suggestions = did_you_mean(node.name.text, node.span, scope)
            self.sink.add(self.file, node.span, "N006", f"variable `{node.name.text}` is "
                          f"not bound here{duration_hint(node.name.key)}{tail}",
                          suggestions=suggestions)

    def term(self, node, scope: Scope) -> t.Term | None:
        """A term denoting an object: variable, constant, or object fluent application."""
        if isinstance(node, ast.Variable):
            var = scope.get(node.name.key)
            if var is None:
                self.unbound(node, scope)
                return None
            return t.Var(var.name, var.type, node.span)  # located where it is used
        if isinstance(node, ast.Constant):
            return self.constant(node.name)
        if isinstance(node, ast.FunctionTerm):
            fluent = self.fluent(node, scope)
            if fluent is not None and fluent.function.is_numeric:
                self.error(node.span, "T001",
                           f"`{node.name.text}` is a numeric function; an object was expected")
                return None
            return fluent
        self.error(node.span, "T001", "an object was expected, not a number")
        return None

    def constant(self, name: ast.Name) -> t.Obj | None:
        decl = self.objects.get(name.key)
        if decl is None:
            hint = (" (problem objects cannot be used in a domain; declare it in "
                    "`:constants`)" if self.context == "domain" else "")
            self.unknown(name, "N003", f"undefined object `{name.text}`{hint}", self.objects)
            return None
        return decl.term

    def fluent(self, node: ast.FunctionTerm, scope: Scope) -> t.FluentTerm | None:
        function = self.functions.get(node.name.key)
        if function is None:
            hint = " (it is a predicate)" if node.name.key in self.predicates else ""
            self.unknown(node.name, "N002", f"unknown function `{node.name.text}`{hint}",
                         self.functions)
            return None
        self.features.use("object-fluents" if not function.is_numeric else "numeric-fluents",
                          node.span, function.name)
        args = self.arguments(node.name, function.parameters, node.args, node, scope)
        return None if args is None else t.FluentTerm(function, args, node.span)

    def arguments(self, head: ast.Name, parameters: tuple[t.Parameter, ...], nodes: tuple,
                  form, scope: Scope) -> tuple[t.Term, ...] | None:
        """The checked arguments of `form` (an atom or a function term), or None."""
        if len(nodes) != len(parameters):
            self.error(form.span, "A001", f"`{head.text}` takes {len(parameters)} argument"
                       f"{'' if len(parameters) == 1 else 's'}, given {len(nodes)}")
            for node in nodes:  # still report what is wrong inside
                self.term(node, scope)
            return None
        args: list[t.Term] = []
        ok = True
        objects = self.objects
        for parameter, node in zip(parameters, nodes):
            # a declared constant is `term`'s most common case (all of `:init`): inlined
            decl = objects.get(node.key) if node.__class__ is ast.Constant else None
            if decl is not None:
                arg = decl.term
            else:
                arg = self.term(node, scope)
                if arg is None:
                    ok = False
                    continue
            actual = arg.function.type if arg.__class__ is t.FluentTerm else arg.type
            if actual != parameter.type and not self.hierarchy.fits(actual, parameter.type):
                self.error(node.span, "T001",
                           f"argument {parameter.name} of `{head.text}` must be "
                           f"{describe(parameter.type)}; `{source_text(node)}` is "
                           f"{describe(term_type(arg))}")
                ok = False
            args.append(arg)
        return tuple(args) if ok else None

    # ------------------------------------------------------------ numeric expressions

    def value(self, node, scope: Scope):
        """A term or a numeric expression, whichever `node` is."""
        if isinstance(node, (ast.Number, ast.Arithmetic, ast.TimeTick)):
            return self.numeric(node, scope)
        if isinstance(node, ast.FunctionTerm):
            return self.fluent(node, scope)
        return self.term(node, scope)

    def numeric(self, node, scope: Scope) -> t.NumExpr | None:
        if isinstance(node, ast.Number):
            return t.Num(node.value, node.text, node.span)
        if isinstance(node, ast.Arithmetic):
            self.features.use("numeric-fluents", node.span)
            args = [self.numeric(a, scope) for a in node.args]
            if node.op != "-" and len(args) < 2 or len(args) == 0:
                self.error(node.span, "A001", f"`{node.op}` needs at least two operands")
                return None
            return None if None in args else t.Arith(node.op, tuple(args), node.span)
        if isinstance(node, ast.FunctionTerm):
            fluent = self.fluent(node, scope)
            if fluent is not None and not fluent.function.is_numeric:
                self.error(node.span, "T002", f"`{node.name.text}` has object values; a "
                           "numeric expression was expected")
                return None
            return fluent
        if isinstance(node, ast.Constant) and self.is_bare_function(node.name):
            # `(- 20 recharges)`: a 0-ary function without brackets, as planners accept
            return self.numeric(ast.FunctionTerm(node.name, (), node.span, False), scope)
        if isinstance(node, ast.Variable) and node.name.key == t.DURATION:
            return self.term(node, scope)  # bound (as a number) only in a durative action
        if isinstance(node, ast.TimeTick):
            self.error(node.span, "D005", "`#t` stands only in a continuous effect of a "
                       "durative action, `(increase f (* #t RATE))` or `(decrease ...)` "
                       "directly under its `:effect` (not inside `at start` or `at end`)")
            return None
        self.error(node.span, "T002",
                   f"`{source_text(node)}` is an object; a numeric expression was expected")
        return None

    def is_bare_function(self, name: ast.Name) -> bool:
        function = self.functions.get(name.key)
        return (function is not None and not function.parameters
                and name.key not in self.objects)

    # ------------------------------------------------------------ formulas

    def formula(self, node, scope: Scope) -> t.Formula | None:
        if isinstance(node, ast.Atom):
            return self.atom(node, scope)
        if isinstance(node, ast.PathAtom):
            return self.misplaced_path(node, scope)
        if isinstance(node, ast.And):
            parts = [self.formula(p, scope) for p in node.parts]
            return None if None in parts else t.AndF(tuple(parts), node.span)
        if isinstance(node, ast.Or):
            self.features.use("disjunctive-preconditions", node.span)
            parts = [self.formula(p, scope) for p in node.parts]
            return None if None in parts else t.OrF(tuple(parts), node.span)
        if isinstance(node, ast.Not):
            self.features.use("negative-preconditions", node.span)
            part = self.formula(node.part, scope)
            return None if part is None else t.NotF(part, node.span)
        if isinstance(node, ast.Imply):
            self.features.use("disjunctive-preconditions", node.span)
            left, right = self.formula(node.left, scope), self.formula(node.right, scope)
            return None if left is None or right is None else t.ImplyF(left, right, node.span)
        if isinstance(node, ast.Quantified):
            feature = ("universal-preconditions" if node.kind == "forall"
                       else "existential-preconditions")
            self.features.use(feature, node.span)
            variables = self.variables(node.variables, "variable")
            body = self.formula(node.body, self.extend(scope, variables))
            return None if body is None else t.QuantF(node.kind, variables, body, node.span)
        if isinstance(node, ast.Comparison):
            return self.comparison(node, scope)
        if isinstance(node, ast.Timed):
            return self.misplaced_time(node)
        raise TypeError(f"unexpected node {node!r}")

    def atom(self, node: ast.Atom, scope: Scope) -> t.Formula | None:
        if node.__class__ is ast.TightAtom:
            ground = self.ground_atom(node)
            if ground is not None:
                return ground
        head = node.predicate  # made once: a tight atom makes its names when asked
        if self.path_is_motion and head.key == "path":
            return self.misplaced_path(node, scope)
        predicate = self.predicates.get(head.key)
        if predicate is None:
            if head.key in self.functions:
                hint = f" (`{head.text}` is a function: compare it with `=`)"
            else:
                hint = ""
            self.unknown(head, "N001", f"unknown predicate `{head.text}`{hint}",
                         self.predicates)
            for arg in node.args:
                self.term(arg, scope)
            return None
        args = self.arguments(head, predicate.parameters, node.args, node, scope)
        return None if args is None else t.PredAtom(predicate, args, node)

    def ground_atom(self, node: ast.TightAtom) -> t.PredAtom | None:
        """A tight atom of declared objects that fit its predicate (all of a large `:init`
        and goal), checked from its spellings without making its names; None when any of
        that fails, and `atom` reads it (and reports what is wrong)."""
        words = node.words
        head = words[0]
        key = head if head.__class__ is str else head[1]
        predicate = self.predicates.get(key)
        if (predicate is None or len(predicate.parameters) != len(words) - 1
                or key == "path" and self.path_is_motion):
            return None
        objects, fits = self.objects, self.hierarchy.fits
        args = []
        for index, parameter in enumerate(predicate.parameters, 1):
            word = words[index]
            decl = objects.get(word if word.__class__ is str else word[1])
            if decl is None:  # a variable, or an undeclared name
                return None
            term = decl.term
            if term.type != parameter.type and not fits(term.type, parameter.type):
                return None
            args.append(term)
        return t.PredAtom(predicate, tuple(args), node)

    def comparison(self, node: ast.Comparison, scope: Scope) -> t.Formula | None:
        left, right = self.value(node.left, scope), self.value(node.right, scope)
        if left is None or right is None:
            return None
        numeric = is_numeric(left), is_numeric(right)
        if node.op == "=" and not any(numeric):
            self.features.use("equality" if not has_fluent(left, right) else "object-fluents",
                              node.span)
            if not self.hierarchy.overlaps(term_type(left), term_type(right)):
                self.error(node.span, "T001",
                           f"`=` compares {describe(term_type(left))} with "
                           f"{describe(term_type(right))}: it can never hold")
            return t.Equals(left, right, node.span)
        if not all(numeric):
            which = node.left if not numeric[0] else node.right
            self.error(which.span, "T002", f"`{node.op}` compares numbers; "
                       f"`{source_text(which)}` is an object")
            return None
        self.features.use("numeric-fluents", node.span)
        return t.Compare(node.op, left, right, node.span)

    def misplaced_path(self, node, scope: Scope, where: str | None = None) -> None:
        head = node.head if isinstance(node, ast.PathAtom) else node.predicate
        if head.key != "path":
            keyword, span = ((":avoid", node.avoid_span) if node.avoid_span is not None
                             else (":carry", node.carry_span))
            self.error(span, "P008", f"`{keyword}` belongs to a `path` constraint only")
        elif where is not None:
            self.error(node.span, "P001", f"a `path` constraint cannot be {where}; it may "
                       "appear only as a top-level conjunct of an action's precondition")
        else:
            self.error(node.span, "P001", "a `path` constraint may appear only as a "
                       "top-level conjunct of an action's precondition")
        return None

    # ------------------------------------------------------------ motion constraints

    def motion(self, node, scope: Scope) -> t.MotionConstraint | None:
        self.features.use("motion-constraints", node.span)
        args = node.args
        obstacles = node.obstacles if isinstance(node, ast.PathAtom) else ()
        if len(args) < 3:
            self.error(node.span, "P007", "`path` needs a movable, a start and at least one "
                       "waypoint: `(path MOVABLE START WAYPOINT+ [:carry (...)] [:avoid ...])`")
            return None
        movable = self.term(args[0], scope)
        if movable is not None and not self.is_a(movable, self.hierarchy.is_movable):
            self.error(args[0].span, "P002", f"the first argument of `path` must be a movable; "
                       f"`{source_text(args[0])}` is {describe(term_type(movable))}")
            movable = None
        confs = [self.configuration(arg, scope) for arg in args[1:]]
        specs = [self.obstacle(o, scope) for o in obstacles]
        carried = self.carried(node.carried if isinstance(node, ast.PathAtom) else (),
                               args[0], scope)
        if movable is None or None in confs or None in specs or carried is None:
            return None
        if not self.same_configuration_type(confs, args[1:]):
            return None
        return t.MotionConstraint(movable, confs[0], tuple(confs[1:]), tuple(specs), node.span,
                                  carried)

    def carried(self, nodes: tuple, mover, scope: Scope) -> tuple[t.Term, ...] | None:
        """The terms of `:carry`: movables other than the mover, each once (P010)."""
        terms, seen, ok = [], {source_text(mover).lower()}, True
        for node in nodes:
            term = self.term(node, scope)
            if term is None:
                ok = False
            elif not self.is_a(term, self.hierarchy.is_movable):
                self.error(node.span, "P010", f"a carried term must be a movable; "
                           f"`{source_text(node)}` is {describe(term_type(term))}")
                ok = False
            elif source_text(node).lower() in seen:
                which = ("the movable that moves" if source_text(node).lower()
                         == source_text(mover).lower() else "carried twice")
                self.error(node.span, "P010", f"`{source_text(node)}` cannot be carried: "
                           f"it is {which} in this path")
                ok = False
            else:
                seen.add(source_text(node).lower())
                terms.append(term)
        return tuple(terms) if ok else None

    def is_a(self, term: t.Term, kind) -> bool:
        """`kind(type)`, or the type is undeclared and was reported already."""
        return self.hierarchy.is_unknown(term_type(term)) or kind(term_type(term))

    def same_configuration_type(self, confs: list[t.Term], nodes: tuple) -> bool:
        """UP's Waypoints needs the start and every waypoint in one configuration type."""
        first = term_type(confs[0])
        for conf, node in zip(confs[1:], nodes[1:]):
            if term_type(conf) != first and not self.hierarchy.is_unknown(
                    term_type(conf) + first):
                self.error(node.span, "P004", f"`{source_text(node)}` is "
                           f"{describe(term_type(conf))} but the path starts at "
                           f"{describe(first)}; a path's configurations share one type")
                return False
        return True

    def configuration(self, node, scope: Scope) -> t.Term | None:
        term = self.term(node, scope)
        if term is not None and not self.is_a(term, self.hierarchy.is_configuration):
            self.error(node.span, "P003", f"`{source_text(node)}` is "
                       f"{describe(term_type(term))}, not a configuration")
            return None
        return term

    def obstacle(self, node: ast.Obstacle, scope: Scope) -> t.ObstacleSpec | None:
        variables = self.variables(node.variables, "variable")
        inner = self.extend(scope, variables)
        movable, conf = self.term(node.movable, inner), self.term(node.configuration, inner)
        if movable is None or conf is None:
            return None
        if not self.is_a(movable, self.hierarchy.is_movable):
            self.error(node.movable.span, "P005", f"an obstacle must be a movable; "
                       f"`{source_text(node.movable)}` is {describe(term_type(movable))}")
            return None
        if not self.is_a(conf, self.hierarchy.is_configuration):
            self.error(node.configuration.span, "P005", "an obstacle's pose must be a "
                       f"configuration; `{source_text(node.configuration)}` is "
                       f"{describe(term_type(conf))}")
            return None
        conditions = [self.obstacle_condition(c, scope, variables) for c in node.conditions]
        if None in conditions:
            return None
        condition = (None if not conditions else conditions[0] if len(conditions) == 1
                     else t.AndF(tuple(conditions), node.span))
        return t.ObstacleSpec(movable, conf, variables, node.span, condition)

    def obstacle_condition(self, node: ast.ObstacleCondition, scope: Scope,
                           variables: tuple[t.Var, ...]) -> t.Formula | None:
        """A `when` condition, with the variables of the `forall`s around it in scope."""
        if isinstance(node.formula, ast.PathAtom) or (
                isinstance(node.formula, ast.Atom) and self.path_is_motion
                and node.formula.predicate.key == "path"):
            return self.misplaced_path(node.formula, scope, where="an obstacle's condition")
        self.bound_inside = frozenset(v.name for v in variables[node.bound:])
        try:
            return self.formula(node.formula, self.extend(scope, variables[:node.bound]))
        finally:
            self.bound_inside = frozenset()

    # ------------------------------------------------------------ effects

    def effect(self, node, scope: Scope) -> t.Effect | None:
        if isinstance(node, ast.PathAtom):
            return self.misplaced_path(node, scope, where="an effect")
        if isinstance(node, ast.AddEffect):
            atom = self.effect_atom(node.atom, scope)
            return None if atom is None else t.AddEff(atom)
        if isinstance(node, ast.DeleteEffect):
            atom = self.effect_atom(node.atom, scope)
            return None if atom is None else t.DelEff(atom)
        if isinstance(node, ast.AndEffect):
            parts = [self.effect(p, scope) for p in node.parts]
            return None if None in parts else t.AndEff(tuple(parts))
        if isinstance(node, ast.ForallEffect):
            self.features.use("conditional-effects", node.span)
            variables = self.variables(node.variables, "variable")
            body = self.effect(node.body, self.extend(scope, variables))
            return None if body is None else t.ForallEff(variables, body)
        if isinstance(node, ast.WhenEffect):
            self.features.use("conditional-effects", node.span)
            condition = self.formula(node.condition, scope)
            body = self.effect(node.body, scope)
            return None if condition is None or body is None else t.WhenEff(condition, body)
        if isinstance(node, ast.NumericEffect):
            return self.assignment(node, scope)
        if isinstance(node, ast.TimedEffect):
            return self.misplaced_time(node)
        raise TypeError(f"unexpected effect {node!r}")

    def misplaced_time(self, node) -> None:
        """A time specifier anywhere but at the top of a durative action's parts."""
        words = {t.START: "at start", t.END: "at end", t.OVER_ALL: "over all"}[node.when]
        self.error(node.span, "D001", f"`({words} ...)` may stand only in a durative "
                   "action's `:condition` or `:effect`, under `and`, `forall` or `when`, "
                   "not here")
        return None

    def effect_atom(self, node: ast.Atom, scope: Scope) -> t.PredAtom | None:
        if self.path_is_motion and node.predicate.key == "path":
            return self.misplaced_path(node, scope, where="an effect")
        return self.atom(node, scope)

    def assignment(self, node: ast.NumericEffect, scope: Scope) -> t.AssignEff | None:
        fluent = self.fluent(node.head, scope)
        if fluent is None:
            self.value(node.value, scope)
            return None
        if fluent.function.is_numeric:
            if fluent.function.name == "total-cost" and node.op == "increase":
                self.features.use("action-costs", node.span)
            value = self.numeric(node.value, scope)
        elif node.op != "assign":
            self.error(node.span, "T004", f"`{node.op}` needs a numeric fluent; "
                       f"`{fluent.function.name}` has object values (use `assign`)")
            return None
        else:
            value = self.term(node.value, scope)
            if value is not None and not self.hierarchy.fits(term_type(value),
                                                             fluent.function.type):
                self.error(node.value.span, "T001", f"`{fluent.function.name}` holds "
                           f"{describe(fluent.function.type)}; `{source_text(node.value)}` "
                           f"is {describe(term_type(value))}")
                return None
        return None if value is None else t.AssignEff(node.op, fluent, value, node.span)


# ------------------------------------------------------------------ helpers


def duration_hint(name: str) -> str:
    return (" (`?duration` is bound only in a durative action's conditions and effects)"
            if name == t.DURATION else "")


def term_type(term) -> t.TypeExpr:
    if isinstance(term, t.FluentTerm):
        return term.function.type
    if isinstance(term, (t.Num, t.Arith)):
        return (t.NUMBER,)
    return term.type


def is_numeric(value) -> bool:
    return term_type(value) == (t.NUMBER,)


def has_fluent(*terms) -> bool:
    return any(isinstance(term, t.FluentTerm) for term in terms)


def source_text(node) -> str:
    """A short rendering of a term for messages."""
    if isinstance(node, (ast.Variable, ast.Constant)):
        return node.name.text
    if isinstance(node, ast.TimeTick):
        return "#t"
    if isinstance(node, ast.Number):
        return node.text
    if isinstance(node, ast.FunctionTerm):
        inner = " ".join([node.name.text, *(source_text(a) for a in node.args)])
        return f"({inner})" if node.parenthesized else inner
    if isinstance(node, ast.Arithmetic):
        return "(" + " ".join([node.op, *(source_text(a) for a in node.args)]) + ")"
    return "..."
