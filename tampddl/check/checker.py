"""Check a domain (and a problem against it) and build the Task.

Declarations first (requirements, types, constants, predicates, functions), then bodies
(actions, derived predicates), then the problem (objects, init, goal, metric, map).
"""

from __future__ import annotations

from pathlib import Path

from tampddl.check import task as t
from tampddl.check.requirements import KNOWN, FeatureLog, closure
from tampddl.check.resolve import Resolver, Scope, term_type
from tampddl.check.temporal import DurativeChecker
from tampddl.check.types import TypeHierarchy, describe
from tampddl.diagnostics import DiagnosticSink, Span
from tampddl.sources import resolved
from tampddl.suggestions import did_you_mean
from tampddl.syntax import ast

MOTION = ":motion-constraints"


def check_domain(domain: ast.Domain, sink: DiagnosticSink) -> t.Task:
    return DomainChecker(domain, sink).run()


def check_problem(task: t.Task, problem: ast.Problem, sink: DiagnosticSink) -> t.Task:
    return ProblemChecker(task, problem, sink).run()


class DomainChecker:
    def __init__(self, domain: ast.Domain, sink: DiagnosticSink):
        self.domain = domain
        self.sink = sink
        self.file = domain.file
        self.features = FeatureLog()

    def error(self, span: Span | None, code: str, message: str) -> None:
        self.sink.add(self.file, span, code, message)

    def run(self) -> t.Task:
        self.report_repeated_sections(self.domain.sections, (":requirements",))
        declared = requirements(self.domain.requirements, self.file, self.sink)
        self.requirements = closure(declared)
        motion = MOTION in self.requirements
        types = self.types(motion)
        self.hierarchy = TypeHierarchy(types)
        resolver = Resolver(self.file, self.sink, self.hierarchy, {}, {}, {}, self.features)
        constants = declare_objects(self.domain.constants, resolver, {}, constant=True)
        resolver.objects = constants
        resolver.predicates = self.signatures(self.domain.predicates, resolver, "predicate")
        resolver.functions = self.functions(resolver)
        resolver.path_is_motion = motion or "path" not in resolver.predicates
        self.resolver = resolver
        actions = self.actions()
        derived = self.derived()
        self.features.report(self.requirements, self.file, self.sink)
        resolver.finish()
        return t.Task(
            domain_name=self.domain.name.key, domain_file=self.file,
            requirements=self.requirements, types=types,
            predicates=resolver.predicates, functions=resolver.functions,
            constants=constants, actions=actions, derived=derived,
        )

    def report_repeated_sections(self, sections: tuple[ast.Name, ...], keys: tuple[str, ...]):
        seen: set[str] = set()
        for keyword in sections:
            if keyword.key in seen and keyword.key in keys:
                self.error(keyword.span, "N009", f"section `{keyword.text}` appears twice")
            seen.add(keyword.key)

    # ------------------------------------------------------------ types

    def types(self, motion: bool) -> dict[str, t.TypeDecl]:
        types = {t.OBJECT: t.TypeDecl(t.OBJECT, None, None)}
        if motion:
            types[t.MOVABLE] = t.TypeDecl(t.MOVABLE, t.OBJECT, None)
            types[t.CONFIGURATION] = t.TypeDecl(t.CONFIGURATION, t.OBJECT, None)
        builtin = set(types)
        declared_here: dict[str, Span] = {}
        for item in self.domain.types:
            key = item.name.key
            if key in declared_here:
                self.redeclared_type(types, item)
                continue
            if key in builtin:
                self.error(item.name.span, "N008", f"`{item.name.text}` is a built-in type")
                continue
            declared_here[key] = item.name.span
            types[key] = self.type_decl(item)
        self.declare_parents(types)
        self.cut_cycles(types)
        return types

    def redeclared_type(self, types: dict[str, t.TypeDecl], item: ast.Typed) -> None:
        """A type declared again is fine where one declaration refines the other (`area -
        object` on one line, `area - surface` on another, as IPC 2006 storage does, and Fast
        Downward reads): the parent other than `object` wins. Two other parents clash."""
        earlier, again = types[item.name.key], self.type_decl(item)
        if again.either_parents or earlier.either_parents or (
                earlier.parent not in (t.OBJECT, again.parent) and again.parent != t.OBJECT):
            self.error(item.name.span, "N005", f"type `{item.name.text}` is declared twice, "
                       f"below `{earlier.parent}` and below `{again.parent}`")
        elif earlier.parent == t.OBJECT:
            types[item.name.key] = t.TypeDecl(earlier.name, again.parent, earlier.span)

    def type_decl(self, item: ast.Typed) -> t.TypeDecl:
        if item.type is None:
            return t.TypeDecl(item.name.key, t.OBJECT, item.name.span)
        self.features.use("typing", item.type.span)
        parents = tuple(n.key for n in item.type.names)
        if item.type.either:
            return t.TypeDecl(item.name.key, parents[0], item.name.span, parents)
        return t.TypeDecl(item.name.key, parents[0], item.name.span)

    def declare_parents(self, types: dict[str, t.TypeDecl]) -> None:
        """A parent named only on the right of `-` is a type too, directly under `object`
        (as Fast Downward and UP read it)."""
        for decl in list(types.values()):
            for parent in decl.either_parents or ((decl.parent,) if decl.parent else ()):
                if parent not in types:
                    types[parent] = t.TypeDecl(parent, t.OBJECT, None)

    def cut_cycles(self, types: dict[str, t.TypeDecl]) -> None:
        for name in list(types):
            seen, current = [name], types[name].parent
            while current is not None and current in types:
                if current == name:
                    self.error(types[name].span, "T003",
                               "cycle in the type hierarchy: " + " - ".join(seen + [name]))
                    types[name] = t.TypeDecl(name, t.OBJECT, types[name].span)
                    break
                if current in seen:
                    break
                seen.append(current)
                current = types[current].parent

    # ------------------------------------------------------------ signatures

    def signatures(self, items, resolver: Resolver, what: str) -> dict[str, t.Predicate]:
        result: dict[str, t.Predicate] = {}
        for item in items:
            key = item.name.key
            if key in result:
                self.error(item.name.span, "N005", f"{what} `{item.name.text}` is declared twice")
                continue
            parameters = parameters_of(resolver.variables(item.parameters, "parameter"))
            result[key] = t.Predicate(key, parameters, item.name.span)
        return result

    def functions(self, resolver: Resolver) -> dict[str, t.Function]:
        result: dict[str, t.Function] = {}
        for item in self.domain.functions:
            key = item.name.key
            if key in result or key in resolver.predicates:
                self.error(item.name.span, "N005", f"`{item.name.text}` is already declared "
                           f"as a {'function' if key in result else 'predicate'}")
                continue
            if item.type is None or [n.key for n in item.type.names] == [t.NUMBER]:
                value_type: t.TypeExpr = (t.NUMBER,)
            else:
                value_type = resolver.type_expr(item.type)
            parameters = parameters_of(resolver.variables(item.parameters, "parameter"))
            result[key] = t.Function(key, parameters, value_type, item.name.span)
        return result

    # ------------------------------------------------------------ actions

    def actions(self) -> dict[str, t.Action]:
        result: dict[str, t.Action] = {}
        for node in self.domain.actions:
            key = node.name.key
            if key in result:
                self.error(node.name.span, "N005", f"action `{node.name.text}` is defined twice")
                continue
            if isinstance(node, ast.DurativeAction):
                self.action_sections(node)
                action = DurativeChecker(self.resolver, self.is_path).check(node)
            else:
                action = self.action(node)
            if action is not None:
                result[key] = action
        return result

    def action(self, node: ast.Action) -> t.Action | None:
        self.action_sections(node)
        parameters = self.resolver.variables(node.parameters, "parameter")
        scope: Scope = {v.name: v for v in parameters}
        precondition, motion = self.precondition(node.precondition, scope)
        effect = self.resolver.effect(node.effect, scope) if node.effect is not None else None
        return t.Action(node.name.key, parameters, precondition, motion, effect, node.span,
                        node.name.span)

    def action_sections(self, node: ast.Action | ast.DurativeAction) -> None:
        seen: set[str] = set()
        for keyword in node.sections:
            if keyword.key in seen:
                self.error(keyword.span, "N009", f"`{keyword.text}` appears twice in action "
                           f"`{node.name.text}`")
            seen.add(keyword.key)

    def precondition(self, node, scope: Scope):
        """Split the top-level conjuncts into the ordinary precondition and the paths."""
        if node is None:
            return None, ()
        conjuncts = node.parts if isinstance(node, ast.And) else (node,)
        ordinary, motion = [], []
        for part in conjuncts:
            if self.is_path(part):
                constraint = self.resolver.motion(part, scope)
                if constraint is not None:
                    motion.append(constraint)
            else:
                ordinary.append(self.resolver.formula(part, scope))
        if None in ordinary:
            return None, tuple(motion)
        if not isinstance(node, ast.And) and ordinary:
            return ordinary[0], tuple(motion)
        span = node.span if isinstance(node, ast.And) else None
        return (t.AndF(tuple(ordinary), span) if ordinary or isinstance(node, ast.And)
                else None), tuple(motion)

    def is_path(self, node) -> bool:
        if isinstance(node, ast.PathAtom):
            return node.head.key == "path"
        return (isinstance(node, ast.Atom) and node.predicate.key == "path"
                and self.resolver.path_is_motion)

    def derived(self) -> dict[str, t.DerivedPredicate]:
        result: dict[str, t.DerivedPredicate] = {}
        for node in self.domain.derived:
            self.features.use("derived-predicates", node.span)
            predicate = self.resolver.predicates.get(node.head.name.key)
            variables = self.resolver.variables(node.head.parameters, "parameter")
            if predicate is None:
                predicate = t.Predicate(node.head.name.key, parameters_of(variables),
                                        node.head.span)
                self.resolver.predicates[predicate.name] = predicate
            body = self.resolver.formula(node.body, {v.name: v for v in variables})
            if body is not None:
                result[predicate.name] = t.DerivedPredicate(predicate, variables, body,
                                                            node.span)
        return result


def with_article(noun: str) -> str:
    return ("an " if noun[0] in "aeiou" else "a ") + noun


def init_value_text(value) -> str:
    return value.text if isinstance(value, t.Num) else str(getattr(value, "name", value))


def requirements(items: tuple[ast.Requirement, ...], file: str,
                 sink: DiagnosticSink) -> set[str]:
    declared: set[str] = set()
    for item in items:
        if item.key not in KNOWN:
            tail, suggestions = did_you_mean(item.text, item.span, sorted(KNOWN))
            sink.add(file, item.span, "R002", f"unknown requirement `{item.text}`{tail}",
                     suggestions=suggestions)
        declared.add(item.key)
    return declared


def parameters_of(variables: tuple[t.Var, ...]) -> tuple[t.Parameter, ...]:
    return tuple(t.Parameter(v.name, v.type, v.span) for v in variables)


def declare_objects(items: tuple[ast.Typed, ...], resolver: Resolver,
                    existing: dict[str, t.ObjectDecl], constant: bool) -> dict[str, t.ObjectDecl]:
    result: dict[str, t.ObjectDecl] = {}
    ref, type_ = None, None
    for item in items:
        key = item.name.key
        if key in result or key in existing:
            what = "constant" if key in existing and existing[key].constant else "object"
            resolver.error(item.name.span, "N005", f"`{item.name.text}` is already declared "
                           f"as {with_article(what)}")
            continue
        if item.type is not ref or type_ is None:  # `a b c - t`: one type for the group
            ref, type_ = item.type, resolver.type_expr(item.type)
        result[key] = t.ObjectDecl(key, type_, item.name, constant)
    return result


class ProblemChecker:
    def __init__(self, task: t.Task, problem: ast.Problem, sink: DiagnosticSink):
        self.task = task
        self.problem = problem
        self.sink = sink
        self.file = problem.file
        self.features = FeatureLog()
        self.timed_init: list[t.TimedInitValue] = []

    def error(self, span: Span | None, code: str, message: str) -> None:
        self.sink.add(self.file, span, code, message)

    def run(self) -> t.Task:
        task, problem = self.task, self.problem
        self.check_sections()
        self.check_domain_name()
        declared = closure(requirements(problem.requirements, self.file, self.sink))
        allowed = task.requirements | declared
        hierarchy = TypeHierarchy(task.types)
        resolver = Resolver(self.file, self.sink, hierarchy, task.predicates, task.functions,
                            {}, self.features, context="problem")
        resolver.path_is_motion = MOTION in task.requirements
        objects = declare_objects(problem.objects, resolver, task.constants, constant=False)
        resolver.objects = {**task.constants, **objects}
        init = self.init(resolver)
        goal = resolver.formula(problem.goal, {}) if problem.goal is not None else None
        if problem.goal is None:
            self.error(problem.name.span, "N009", "the problem has no `:goal`")
        metric = self.metric(resolver)
        self.features.report(allowed, self.file, self.sink)
        resolver.finish()
        map_file = self.map_file(task)
        return t.Task(
            **{**task.__dict__, "problem_name": problem.name.key, "problem_file": self.file,
               "objects": objects, "init": init, "timed_init": self.timed_init,
               "goal": goal, "metric": metric,
               "map_file": map_file, "requirements": allowed},
        )

    def check_sections(self) -> None:
        """`:domain` is required; sections that hold one value may not repeat (the first
        would win silently); `:objects` and `:init` may repeat and are joined."""
        single = (":domain", ":goal", ":map", ":metric", ":requirements")
        seen: set[str] = set()
        for keyword in self.problem.sections:
            if keyword.key in seen and keyword.key in single:
                self.error(keyword.span, "N009", f"section `{keyword.text}` appears twice")
            seen.add(keyword.key)
        if ":domain" not in seen:
            self.error(self.problem.name.span, "N009",
                       "the problem has no `(:domain NAME)` section")

    def check_domain_name(self) -> None:
        name = self.problem.domain_name
        if name is not None and name.key != self.task.domain_name:
            self.error(name.span, "N007", f"the problem is for domain `{name.text}`, "
                       f"but the domain given is `{self.task.domain_name}`")

    def init(self, resolver: Resolver) -> list[t.InitValue]:
        values: list[t.InitValue] = []
        assigned: dict[tuple, t.InitValue] = {}
        for element in self.problem.init:
            if isinstance(element, ast.TimedInit):
                self.timed_literal(element, resolver)
                continue
            value = self.init_element(element, resolver)
            if value is None:
                continue
            if isinstance(value.target, t.FluentTerm):
                key = (value.target.function.name, tuple(a.name for a in value.target.args))
                if key in assigned:
                    self.repeated_value(assigned[key], value)
                    continue
                assigned[key] = value
            values.append(value)
        return values

    def timed_literal(self, element: ast.TimedInit, resolver: Resolver) -> None:
        """PDDL 2.2 `(at TIME LITERAL)`; values of functions at a time are not taken."""
        self.features.use("timed-initial-literals", element.span)
        if isinstance(element.element, (ast.InitAssign, ast.TimedInit)):
            self.error(element.element.span, "U003", "only literals can be timed (PDDL 2.2 "
                       "`(at TIME (p ...))` or `(at TIME (not (p ...)))`); timed values of "
                       "functions are not supported")
            return
        value = self.init_element(element.element, resolver)
        if value is not None:
            time = element.time
            self.timed_init.append(t.TimedInitValue(t.Num(time.value, time.text, time.span),
                                                    value, element.span))

    def repeated_value(self, first: t.InitValue, again: t.InitValue) -> None:
        same = init_value_text(first.value) == init_value_text(again.value)
        if same:
            self.sink.add(self.file, again.span, "N010", "this initial value is given twice")
        else:
            self.error(again.span, "N005", "this fluent already has the initial value "
                       f"{init_value_text(first.value)} (line {first.span.line})")

    def init_element(self, element, resolver: Resolver) -> t.InitValue | None:
        if isinstance(element, ast.Atom):
            atom = resolver.atom(element, {})
            return None if atom is None else t.InitValue(atom, True, element)
        if isinstance(element, ast.InitNot):
            atom = resolver.atom(element.atom, {})
            return None if atom is None else t.InitValue(atom, False, element)
        fluent = resolver.fluent(element.head, {})
        if fluent is None:
            return None
        if fluent.function.is_numeric:
            if not isinstance(element.value, ast.Number):
                self.error(element.value.span, "T002", "an initial numeric value must be a "
                           "number")
                return None
            value = t.Num(element.value.value, element.value.text, element.value.span)
            return t.InitValue(fluent, value, element)
        return self.init_object_value(fluent, element, resolver)

    def init_object_value(self, fluent: t.FluentTerm, element: ast.InitAssign,
                          resolver: Resolver) -> t.InitValue | None:
        if not isinstance(element.value, ast.Constant):
            self.error(element.value.span, "T001", f"`{fluent.function.name}` holds "
                       f"{describe(fluent.function.type)}; give an object as its value")
            return None
        obj = resolver.constant(element.value.name)
        if obj is None:
            return None
        if not resolver.hierarchy.fits(term_type(obj), fluent.function.type):
            self.error(element.value.span, "T001", f"`{fluent.function.name}` holds "
                       f"{describe(fluent.function.type)}; `{obj.name}` is "
                       f"{describe(obj.type)}")
            return None
        return t.InitValue(fluent, obj, element)

    def metric(self, resolver: Resolver) -> t.MetricSpec | None:
        node = self.problem.metric
        if node is None:
            return None
        expression = total_time(node.expression, resolver) or resolver.numeric(
            node.expression, {})
        return None if expression is None else t.MetricSpec(node.direction, expression,
                                                           node.span)

    def map_file(self, task: t.Task) -> str | None:
        ref = self.problem.map
        if ref is None:
            if task.has_motion:
                self.error(self.problem.name.span, "P006", "the domain has motion constraints, "
                           "so the problem needs `(:map \"FILE.yaml\")`")
            return None
        return str(resolved(Path(self.file).parent / ref.path))


def total_time(node, resolver: Resolver) -> t.FluentTerm | None:
    """PDDL 2.1's built-in `(total-time)` in a metric, unless the domain declares its own."""
    bare = isinstance(node, ast.Constant)  # `(:metric minimize total-time)`
    if ((bare or isinstance(node, ast.FunctionTerm) and not node.args)
            and node.name.key == "total-time" and "total-time" not in resolver.functions):
        return t.FluentTerm(t.Function("total-time", (), (t.NUMBER,)), (), node.span)
    return None
