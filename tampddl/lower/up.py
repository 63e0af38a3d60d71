"""Lower a checked Task to a unified-planning Problem (UP 1.3, with its `model.tamp` classes).

This is the only module that builds UP models; the conventions follow UP's own PDDLReader
(lower-case names, parameters without `?`, `total-cost` turned into MinimizeActionCosts) so
that a classical file gives the same Problem either way. TAMP parts become MovableType /
ConfigurationType, MovableObject / ConfigurationObject, and InstantaneousMotionAction with
Waypoints whose obstacles are grounded over the problem's objects.
"""

from __future__ import annotations

import itertools
import sys
from collections import OrderedDict
from dataclasses import dataclass, field
from fractions import Fraction
from functools import lru_cache

import unified_planning.model as upm
from unified_planning.environment import Environment, get_environment
from unified_planning.model import tamp

from tampddl.abstraction.carried import carried_of, set_carried
from tampddl.abstraction.obstacle_conditions import conditions_of, set_conditions
from tampddl.check import task as t
from tampddl.check.checker import with_article
from tampddl.check.types import TypeHierarchy
from tampddl.diagnostics import DiagnosticSink
from tampddl.suggestions import hint
from tampddl.lower.up_temporal import DurativeMotionAction, add_timed_literals, lower_durative

MOTION_MODELS = {
    "reeds-shepp": tamp.MotionModels.REEDSSHEPP,
    "dubins": tamp.MotionModels.REEDSSHEPP,  # UP has no Dubins model; `parameters` tells
    "se2": tamp.MotionModels.SE2,
    "se3": tamp.MotionModels.SE3,
}
MAX_COPIES = 10_000  # copies of one action (per obstacle value, per `either` member)


class LoweringError(Exception):
    """The task uses something the target cannot express; carries the diagnostics."""

    def __init__(self, sink: DiagnosticSink):
        super().__init__("; ".join(d.message for d in sink.items))
        self.sink = sink


@dataclass
class UpLowering:
    """The Problem and the name maps from the Task to it (for plans mapped back)."""

    problem: upm.Problem
    types: dict[str, upm.Type] = field(default_factory=dict)  # by the task's names
    objects: dict[str, upm.Object] = field(default_factory=dict)
    fluents: dict[str, upm.Fluent] = field(default_factory=dict)
    actions: dict[str, upm.InstantaneousAction] = field(default_factory=dict)  # by UP name
    # UP actions that are not the task's action as written: renamed or specialised copies
    origins: dict[str, ActionOrigin] = field(default_factory=dict)

    def task_step(self, name: str, args: tuple[str, ...]) -> tuple[str, tuple[str, ...]]:
        """A plan step over UP's actions as the task's action with all its arguments."""
        origin = self.origins.get(name)
        if origin is None:
            return name, args
        full = list(args)
        for position, value in origin.fixed:
            full.insert(position, value)
        return origin.action, tuple(full)

    def up_step(self, name: str, args: tuple[str, ...]) -> tuple[str, tuple[str, ...]]:
        """The inverse of `task_step`; ValueError when no copy of the action takes `args`.
        Names that are already UP's (a plan for the exported PDDL) pass unchanged."""
        copies = [(up_name, o) for up_name, o in self.origins.items() if o.action == name]
        if not copies:
            return name, args
        for up_name, origin in copies:
            if origin.takes(args, self.objects):
                fixed = {position for position, _ in origin.fixed}
                return up_name, tuple(a for k, a in enumerate(args) if k not in fixed)
        arity = copies[0][1].arity
        if len(args) != arity:
            raise ValueError(f"`{name}` takes {arity} arguments, given {len(args)}")
        unknown = [a for a in args if a not in self.objects]
        if unknown:
            raise ValueError(f"no object `{unknown[0]}`{hint(unknown[0], self.objects)}")
        raise ValueError(f"`{name}` does not take ({' '.join(args)}): an argument has the "
                         "wrong type")


@dataclass(frozen=True)
class ActionOrigin:
    """Which task action a UP action stands for: the copy for some values of its
    parameters (an obstacle's movable, `fixed` by position), or of one member of each
    `(either ...)` parameter type (`types`: UP's types of the copy's parameters)."""

    action: str
    arity: int
    fixed: tuple[tuple[int, str], ...] = ()
    types: tuple[upm.Type, ...] = ()

    def takes(self, args: tuple[str, ...], objects: dict[str, upm.Object]) -> bool:
        if len(args) != self.arity or any(a not in objects for a in args):
            return False
        if any(args[position] != value for position, value in self.fixed):
            return False
        fixed = {position for position, _ in self.fixed}
        free = [a for k, a in enumerate(args) if k not in fixed]
        return all(type_.is_compatible(objects[a].type) for type_, a in zip(self.types, free))


def lower_to_up(task: t.Task, environment: Environment | None = None,
                define_costs: bool = False) -> UpLowering:
    """Raises LoweringError (with L001 diagnostics) for constructs UP cannot hold.

    `define_costs` (for solving): a static cost function set for some arguments only gets
    a guard, so that planners can take it (`UpLowerer.add_guard`); without it the problem is
    the one UP's reader builds, with those values undefined."""
    return UpLowerer(task, get_environment(environment), define_costs).run()


class CheckingEnvironment(Environment):
    """A UP environment for lowerings that are only checked, never solved (`lint`, the
    language server). UP's own environment builds its engine factory at once, and the
    factory imports every installed planner (0.3-0.4 s of `lint`); this one builds it the
    first time it is asked for. The fields are UP 1.3's `Environment.__init__`'s, the
    factory aside (a test compares them with UP's)."""

    def __init__(self) -> None:  # not super().__init__(): that builds the factory
        from unified_planning.model import walkers
        from unified_planning.model.type_manager import TypeManager

        self._type_manager = TypeManager()
        self._lazy_factory = None
        self._tc = walkers.TypeChecker(self)
        self._expression_manager = upm.ExpressionManager(self)
        self._free_vars_oracle = upm.FreeVarsOracle()
        self._simplifier = walkers.Simplifier(self)
        self._substituter = walkers.Substituter(self)
        self._free_vars_extractor = walkers.FreeVarsExtractor()
        self._names_extractor = walkers.NamesExtractor()
        self._credits_stream = sys.stdout
        self._error_used_name = True

    @property
    def factory(self):  # type: ignore[override]
        if self._lazy_factory is None:
            from unified_planning.engines import Factory

            self._lazy_factory = Factory(self)
        return self._lazy_factory


@lru_cache(maxsize=1)
def checking_environment() -> CheckingEnvironment:
    """One per process: names and types made in it are shared by every checked lowering."""
    return CheckingEnvironment()


class UpLowerer:
    def __init__(self, task: t.Task, env: Environment, define_costs: bool = False):
        self.task = task
        self.define_costs = define_costs
        self.env = env
        self.em = env.expression_manager
        self.tm = env.type_manager
        self.hierarchy = TypeHierarchy(task.types)
        self.sink = DiagnosticSink()
        self._action_costs: bool | None = None
        self._partial_costs: set[str] | None = None
        self.guards: dict[str, upm.Fluent] = {}  # partial cost function → "is it set" fluent
        self.names: dict[tuple[str, str], str] = {}  # (kind, task name) → UP name
        self.taken: set[str] = set()  # UP names given so far
        self.copies: dict[str, list[tuple[upm.Action, dict]]] = {}  # task action → UP copies
        name = task.problem_name or task.domain_name
        self.out = UpLowering(upm.Problem(name, env))

    def unsupported(self, span, message: str, in_problem: bool = False) -> None:
        file = self.task.problem_file if in_problem and self.task.problem_file else \
            self.task.domain_file
        self.sink.add(file, span, "L001", message)

    def run(self) -> UpLowering:
        if self.task.derived:
            first = next(iter(self.task.derived.values()))
            self.unsupported(first.span, "UP 1.3 has no derived predicates (axioms), so "
                             "`solve` and `convert` cannot take them; planners that read "
                             "PDDL axioms, such as Fast Downward, take this file as it is")
        self.choose_names()
        if self.sink.items:
            raise LoweringError(self.sink)
        self.declare_types()
        self.declare_fluents()
        self.declare_objects()
        for action in self.task.actions.values():
            self.declare_action(action)
        self.set_initial_values()
        if self.task.goal is not None:
            self.out.problem.add_goal(self.formula(self.task.goal, {}))
        self.set_metric()
        if self.sink.items:
            raise LoweringError(self.sink)
        return self.out

    def choose_names(self) -> None:
        """PDDL keeps types, predicates, functions, actions and objects apart; UP gives
        them one namespace. A name used twice stays with the object, else the action (both
        appear in plans), else the predicate, the function; the later kinds get a fresh
        name (`up-predicate`). Plans never name the renamed kinds, or map back (`origins`)."""
        task = self.task
        kinds = [("object", task.all_objects), ("action", task.actions),
                 ("predicate", task.predicates), ("function", task.functions),
                 ("type", [n for n in task.types if n not in t.BUILTIN_TYPES])]
        for kind, names in kinds:
            for name in names:
                self.names[(kind, name)] = (name if name not in self.taken
                                            else self.fresh(f"{name}-{kind}"))
                self.taken.add(self.names[(kind, name)])

    def fresh(self, base: str) -> str:
        """`base`, or `base-`, `base--`...: a name neither the task nor UP uses yet."""
        while base in self.taken or self.name_taken(base):
            base += "-"
        self.taken.add(base)
        return base

    # ------------------------------------------------------------ types

    def declare_types(self) -> None:
        if self.object_type_needed():
            self.object_type()
        for name in self.type_order():
            self.out.types[name] = self.make_type(name)
            # declared types belong to the problem even when nothing uses them; UP has no
            # public call for that, its own reader uses this one
            self.out.problem._add_user_type(self.out.types[name])

    def object_type_needed(self) -> bool:
        """As UP's reader decides: a domain signature or constant typed `object` (or
        untyped) makes `object` a real type, the father of every root type; so does an
        `(either ...)` whose members have no other common type."""
        return any(t.OBJECT in self.joined(expr) for expr in self.declared_types())

    def declared_types(self) -> list[t.TypeExpr]:
        task = self.task
        typed = [p.type for s in (*task.predicates.values(), *task.functions.values())
                 for p in s.parameters]
        typed += [f.type for f in task.functions.values()]
        typed += [c.type for c in task.constants.values()]
        typed += [v.type for a in task.actions.values() for v in a.parameters]
        typed += [v.type for a in task.actions.values() for m in a.motion
                  for o in m.obstacles for v in o.variables]
        return typed

    def movable_root(self) -> upm.Type | None:
        """`movable` named in a signature becomes a MovableType above every root movable
        type, so that `?m - movable` accepts them all (UP has no built-in one)."""
        if t.MOVABLE not in self.task.types:
            return None
        if "movable" not in self.out.types and any(
                t.MOVABLE in expr for expr in self.declared_types()):
            self.out.types["movable"] = self.tm.MovableType("movable")
        return self.out.types.get("movable")

    def type_order(self) -> list[str]:
        """Parents before children; `object` and the built-ins are implicit in UP."""
        implicit = set(t.BUILTIN_TYPES)
        order: list[str] = []

        def visit(name: str) -> None:
            if name in implicit or name in order:
                return
            for parent in self.hierarchy.parents(name):
                visit(parent)
            order.append(name)

        for name in self.task.types:
            visit(name)
        return order

    def make_type(self, name: str) -> upm.Type:
        decl = self.task.types[name]
        if decl.either_parents:
            self.unsupported(decl.span, f"type `{name}` has several parents; UP types have one")
        parent = decl.parent if decl.parent not in t.BUILTIN_TYPES else None
        father = self.out.types.get(parent) if parent else None
        if father is None and decl.parent == t.OBJECT:
            father = self.out.types.get(t.OBJECT)  # present only when needed, as UP does
        up_name = self.names[("type", name)]
        if self.is_tamp_type(name, t.MOVABLE):
            return self.tm.MovableType(up_name, father or self.movable_root())
        if self.is_tamp_type(name, t.CONFIGURATION):
            if father is not None:
                self.unsupported(decl.span, f"configuration type `{name}` derives from "
                                 f"`{parent}`; UP configuration types have no parent")
            return self.tm.ConfigurationType(up_name, self.occupancy_map(), self.dimension())
        return self.tm.UserType(up_name, father)

    def is_tamp_type(self, name: str, builtin: str) -> bool:
        return builtin in self.task.types and builtin in self.hierarchy.ancestors(name)

    def occupancy_map(self) -> tamp.OccupancyMap:
        """The ROS map YAML (or the 3D mesh); the manifest itself when the map is inline."""
        workspace = getattr(self.task.manifest, "workspace", None)
        source = getattr(workspace, "map_file", None) or getattr(workspace, "mesh", None)
        return tamp.OccupancyMap(str(source or self.task.map_file or ""), (0, 0))

    def dimension(self) -> int:
        sizes = {len(v) for v in getattr(self.task.manifest, "configurations", {}).values()}
        return sizes.pop() if len(sizes) == 1 else 3

    def type_of(self, expr: t.TypeExpr, span=None, in_problem: bool = False) -> upm.Type:
        if len(expr) > 1:
            self.unsupported(span, "UP has no union types: an object typed `(either ...)` "
                             "cannot be lowered", in_problem)
        name = expr[0]
        if name == t.NUMBER and t.NUMBER not in self.task.types:
            return self.tm.RealType()  # a declared type `number` is an object type
        if name == t.MOVABLE and self.movable_root() is not None:
            return self.movable_root()
        if name == t.CONFIGURATION and t.CONFIGURATION in self.task.types:
            self.unsupported(span, "UP configuration types have no common parent: name a "
                             "configuration type, not `configuration` itself")
            return self.object_type()
        if name in t.BUILTIN_TYPES:
            return self.object_type()
        return self.out.types[name]

    def object_type(self) -> upm.Type:
        """Untyped objects and `object` itself: UP's reader names this type `object`."""
        if "object" not in self.out.types:
            self.out.types["object"] = self.tm.UserType("object")
        return self.out.types["object"]

    def joined(self, expr: t.TypeExpr) -> t.TypeExpr:
        """`(either a b)` in a signature as the most specific type above a and b: the
        checker keeps every argument to a member, so the wider domain changes nothing."""
        if len(expr) == 1:
            return expr
        common = frozenset.intersection(*(self.hierarchy.ancestors(n) for n in expr))
        common = common or frozenset({t.OBJECT})
        return (max(sorted(common), key=lambda n: len(self.hierarchy.ancestors(n))),)

    def member_choices(self, variables: tuple[t.Var, ...]) -> list[tuple[t.Var, ...]]:
        """Each way to give every `(either ...)`-typed variable one member type: an
        action or quantifier over a union is one copy per member (UP has no unions)."""
        options = [[t.Var(v.name, (member,), v.span) for member in v.type] for v in variables]
        return list(itertools.product(*options))

    # ------------------------------------------------------------ fluents and objects

    def declare_fluents(self) -> None:
        for predicate in self.task.predicates.values():
            fluent = upm.Fluent(self.names[("predicate", predicate.name)], self.tm.BoolType(),
                                self.signature(predicate.parameters), self.env)
            self.out.fluents[predicate.name] = fluent
            self.out.problem.add_fluent(fluent, default_initial_value=False)
        for function in self.task.functions.values():
            if function.name == "total-cost" and self.metric_is_action_costs():
                continue
            value = (self.tm.RealType() if function.is_numeric
                     else self.type_of(function.type, function.span))
            fluent = upm.Fluent(self.names[("function", function.name)], value,
                                self.signature(function.parameters), self.env)
            self.out.fluents[function.name] = fluent
            if function.name in self.partial_costs():
                self.out.problem.add_fluent(fluent, default_initial_value=0)
                self.add_guard(function)
            else:  # no default: a numeric fluent without an initial value stays undefined
                self.out.problem.add_fluent(fluent)

    def signature(self, parameters: tuple[t.Parameter, ...]) -> OrderedDict:
        return OrderedDict((p.name.lstrip("?"), self.type_of(self.joined(p.type), p.span))
                           for p in parameters)

    def declare_objects(self) -> None:
        """Without `Problem.add_object`, whose name check scans every object before (hours
        for a million objects): `choose_names` made every name unique already."""
        problem = self.out.problem
        for decl in self.task.all_objects.values():
            obj = self.make_object(decl)
            self.out.objects[decl.name] = obj
            problem._objects.append(obj)  # what add_object does after its check
            if obj.type.is_user_type():
                problem._add_user_type(obj.type)

    def make_object(self, decl: t.ObjectDecl) -> upm.Object:
        type_ = self.type_of(decl.type, decl.span, in_problem=not decl.constant)
        if type_.is_movable_type():
            return self.movable_object(decl, type_)
        if type_.is_configuration_type():
            values = self.task.manifest.configurations.get(decl.name) if self.task.manifest else None
            if values is None:
                self.unsupported(decl.span, f"configuration `{decl.name}` has no coordinates",
                                 not decl.constant)
                values = (0.0,) * type_.size
            return tamp.ConfigurationObject(decl.name, type_, tuple(values), self.env)
        return upm.Object(decl.name, type_, self.env)

    def movable_object(self, decl: t.ObjectDecl, type_: upm.Type) -> upm.Object:
        geometry = self.geometry(decl)
        motion = getattr(geometry, "motion", None)
        model_name = getattr(motion, "model", None) or "se2"
        parameters = {"motion_model": model_name}
        for limit in ("turning_radius", "max_speed", "max_turn_rate"):
            if getattr(motion, limit, None) is not None:
                parameters[limit] = getattr(motion, limit)
        if getattr(geometry, "grasp", None) is not None:
            parameters["grasp"] = tuple(geometry.grasp)  # where a `:carry` holds it
        footprint = getattr(geometry, "footprint", None)
        mesh = getattr(geometry, "mesh", None)
        if footprint is None and mesh is None:
            self.unsupported(decl.span, f"movable `{decl.name}` has no footprint or mesh",
                             not decl.constant)
            footprint = ((0.0, 0.0),)
        return tamp.MovableObject(
            decl.name, type_, footprint=[tuple(p) for p in footprint] if footprint else None,
            model=str(mesh) if mesh else None, motion_model=MOTION_MODELS[model_name],
            parameters=parameters, env=self.env)

    def geometry(self, decl: t.ObjectDecl):
        manifest = self.task.manifest
        if manifest is None:
            return None
        return manifest.geometry_for(decl.name, self.hierarchy.most_specific_first(decl.type[0]))

    # ------------------------------------------------------------ expressions

    def term(self, term, env: dict):
        if isinstance(term, t.Var):
            return env[term.name]
        if isinstance(term, t.Obj):
            return self.em.ObjectExp(self.out.objects[term.name])
        if isinstance(term, t.FluentTerm):
            args = [self.term(a, env) for a in term.args]
            return self.em.FluentExp(self.out.fluents[term.function.name], args)
        if isinstance(term, t.Num):
            return self.number(term)
        if isinstance(term, t.Arith):
            return self.arith(term, env)
        raise TypeError(f"unexpected term {term!r}")

    def number(self, num: t.Num):
        """Integral values are Int (`1.0` too), others exact Reals, as UP's reader does."""
        value = Fraction(num.text)
        if value.denominator == 1:
            return self.em.Int(int(value))
        return self.em.Real(value)

    def arith(self, node: t.Arith, env: dict):
        args = [self.term(a, env) for a in node.args]
        if node.op == "-" and len(args) == 1:
            return self.em.Times(self.em.Int(-1), args[0])
        build = {"+": self.em.Plus, "-": self.em.Minus, "*": self.em.Times, "/": self.em.Div}
        result = args[0]
        for arg in args[1:]:
            result = build[node.op](result, arg)
        return result

    def formula(self, node: t.Formula, env: dict):
        em = self.em
        if isinstance(node, t.PredAtom):
            return em.FluentExp(self.out.fluents[node.predicate.name],
                                [self.term(a, env) for a in node.args])
        if isinstance(node, t.Equals):
            return em.Equals(self.term(node.left, env), self.term(node.right, env))
        if isinstance(node, t.Compare):
            left, right = self.term(node.left, env), self.term(node.right, env)
            build = {"=": em.Equals, "<": em.LT, "<=": em.LE, ">": em.GT, ">=": em.GE}
            return build[node.op](left, right)
        if isinstance(node, t.AndF):
            return em.And(*[self.formula(p, env) for p in node.parts])
        if isinstance(node, t.OrF):
            return em.Or(*[self.formula(p, env) for p in node.parts])
        if isinstance(node, t.NotF):
            return em.Not(self.formula(node.part, env))
        if isinstance(node, t.ImplyF):
            return em.Implies(self.formula(node.left, env), self.formula(node.right, env))
        if isinstance(node, t.QuantF):
            build = em.Forall if node.kind == "forall" else em.Exists
            parts = []
            for choice in self.member_choices(node.variables):
                variables = self.variables(choice)
                parts.append(build(self.formula(node.body, {**env, **variables}),
                                   *variables.values()))
            if len(parts) == 1:
                return parts[0]
            return em.And(*parts) if node.kind == "forall" else em.Or(*parts)
        raise TypeError(f"unexpected formula {node!r}")

    def variables(self, variables: tuple[t.Var, ...]) -> dict:
        return {v.name: upm.Variable(v.name.lstrip("?"), self.type_of(v.type, v.span), self.env)
                for v in variables}

    # ------------------------------------------------------------ actions

    def declare_action(self, action: t.Action) -> None:
        """One UP action, or one copy per value of each parameter that is an obstacle's
        movable (UP keys obstacles by object) and per member of each `(either ...)`
        parameter type; `origins` maps plans over the copies back."""
        fixed = obstacle_parameters(action)
        free = tuple(v for v in action.parameters if v not in fixed)
        copies = [(binding, choice) for binding in self.groundings(fixed)
                  for choice in self.member_choices(free)]
        if len(copies) > MAX_COPIES:
            self.unsupported(action.name_span, f"`{action.name}` would become {len(copies)} "
                             f"actions in UP (more than {MAX_COPIES}): one per value of an "
                             "obstacle's movable parameter and per `either` member")
            return
        base = self.names[("action", action.name)]
        for binding, choice in copies:
            suffix = [o.name for o in binding.values()]
            suffix += [w.type[0] for v, w in zip(free, choice) if len(v.type) > 1]
            name = self.fresh("-".join([base, *suffix])) if suffix else base
            up_action = self.declare_copy(action, name, binding, choice)
            if name != action.name:
                self.out.origins[name] = ActionOrigin(
                    action.name, len(action.parameters),
                    tuple((k, binding[v.name].name) for k, v in enumerate(action.parameters)
                          if v.name in binding),
                    tuple(p.type for p in up_action.parameters))

    def declare_copy(self, action: t.Action, name: str, fixed: dict[str, t.Obj],
                     parameters: tuple[t.Var, ...]) -> upm.Action:
        """The UP action for `action` with the parameters in `fixed` replaced by objects."""
        signature = OrderedDict((v.name.lstrip("?"), self.type_of(v.type, v.span))
                                for v in parameters)
        if isinstance(action, t.DurativeAction):
            kind = DurativeMotionAction if action.motion else upm.DurativeAction
        else:
            kind = tamp.InstantaneousMotionAction if action.motion else upm.InstantaneousAction
        up_action = kind(name, signature, self.env)
        env = {v.name: up_action.parameter(v.name.lstrip("?")) for v in parameters}
        env.update({n: self.em.ObjectExp(self.out.objects[o.name]) for n, o in fixed.items()})
        if isinstance(action, t.DurativeAction):
            lower_durative(self, action, up_action, env)
            for constraint in action.motion:
                up_action.add_motion_constraint(self.waypoints(constraint, env, fixed))
        else:
            self.instantaneous_parts(action, up_action, env, fixed)
        self.out.actions[name] = up_action
        self.copies.setdefault(action.name, []).append((up_action, env))
        self.out.problem.add_action(up_action)
        return up_action

    def instantaneous_parts(self, action: t.Action, up_action: upm.InstantaneousAction,
                            env: dict, fixed: dict[str, t.Obj]) -> None:
        if action.precondition is not None:  # one expression, as written
            up_action.add_precondition(self.formula(action.precondition, env))
        for term in self.guarded_cost_terms(action):
            guard = self.guards[term.function.name]
            up_action.add_precondition(self.em.FluentExp(guard, [self.term(a, env)
                                                                 for a in term.args]))
        if action.effect is not None:
            self.effect(up_action, action.effect, env, self.em.TRUE(), ())
        for constraint in action.motion:
            up_action.add_motion_constraint(self.waypoints(constraint, env, fixed))

    def effect(self, action, node: t.Effect, env: dict, condition, forall: tuple) -> None:
        if isinstance(node, t.AndEff):
            for part in node.parts:
                self.effect(action, part, env, condition, forall)
        elif isinstance(node, t.ForallEff):
            for choice in self.member_choices(node.variables):
                variables = self.variables(choice)
                self.effect(action, node.body, {**env, **variables}, condition,
                            forall + tuple(variables.values()))
        elif isinstance(node, t.WhenEff):
            inner = self.formula(node.condition, env)
            combined = (inner if condition.is_true() else self.em.And(condition, inner))
            combined = combined.simplify()
            if not combined.is_false():  # an effect that can never happen is dropped
                self.effect(action, node.body, env, combined, forall)
        elif isinstance(node, (t.AddEff, t.DelEff)):
            fluent = self.formula(node.atom, env)
            action.add_effect(fluent, isinstance(node, t.AddEff), condition, forall)
        else:
            self.assignment(action, node, env, condition, forall)

    def assignment(self, action, node: t.AssignEff, env: dict, condition, forall) -> None:
        if node.fluent.function.name == "total-cost" and self.metric_is_action_costs():
            return  # becomes the action's cost in the metric
        fluent, value = self.term(node.fluent, env), self.term(node.value, env)
        if node.op == "assign":
            action.add_effect(fluent, value, condition, forall)
        elif node.op == "increase":
            action.add_increase_effect(fluent, value, condition, forall)
        elif node.op == "decrease":
            action.add_decrease_effect(fluent, value, condition, forall)
        else:
            scaled = (self.em.Times if node.op == "scale-up" else self.em.Div)(fluent, value)
            action.add_effect(fluent, scaled, condition, forall)

    def waypoints(self, constraint: t.MotionConstraint, env: dict,
                  fixed: dict[str, t.Obj]) -> tamp.Waypoints:
        movable = self.term(constraint.movable, env)
        start = self.term(constraint.start, env)
        targets = [self.term(w, env) for w in constraint.waypoints]
        conditions: dict = {}
        obstacles = self.obstacles(constraint, env, fixed, conditions)
        waypoints = tamp.Waypoints(movable, start, targets, obstacles, self.env)
        if conditions:
            set_conditions(waypoints, conditions)
        if constraint.carried:  # promoted as the obstacles' values are, for the same reason
            set_carried(waypoints, self.em.auto_promote(
                [self.term(substitute(c, fixed), env) for c in constraint.carried]))
        return waypoints

    def obstacles(self, constraint: t.MotionConstraint, env: dict,
                  fixed: dict[str, t.Obj], conditions: dict) -> dict:
        """Ground every obstacle entry: UP keys obstacles by MovableObject (parameters
        that name one are `fixed` in this copy of the action). The condition of a
        conditional obstacle goes into `conditions` (see abstraction/obstacle_conditions.py);
        a movable listed by two entries is an obstacle when either's condition holds."""
        result: dict = {}
        always: set = set()
        moving = substitute(constraint.movable, fixed)
        for spec in constraint.obstacles:
            for binding in self.groundings(spec.variables):
                movable = substitute(spec.movable, {**fixed, **binding})
                if not isinstance(movable, t.Obj):
                    self.unsupported(spec.span, "an obstacle's movable must be an object, "
                                     "a parameter or a `forall` variable to be expressed "
                                     "in UP (Waypoints keys obstacles by object)")
                    return result
                if moving == movable or movable.name == getattr(moving, "name", None):
                    continue  # a movable is never an obstacle to itself
                conf = self.term(substitute(spec.configuration, binding), env)
                # UP promotes the movable, start and waypoints to expressions, not the
                # obstacles' values: an action parameter must be promoted here
                obstacle = self.out.objects[movable.name]
                (result[obstacle],) = self.em.auto_promote(conf)
                self.obstacle_condition(spec, binding, env, obstacle, conditions, always)
        return result

    def obstacle_condition(self, spec: t.ObstacleSpec, binding: dict, env: dict, obstacle,
                           conditions: dict, always: set) -> None:
        """Record when `obstacle` is present: always, or under the spec's condition."""
        if spec.condition is None or obstacle in always:
            always.add(obstacle)
            conditions.pop(obstacle, None)
            return
        inner = {**env, **{name: self.em.ObjectExp(self.out.objects[o.name])
                           for name, o in binding.items()}}
        condition = self.formula(spec.condition, inner)
        earlier = conditions.get(obstacle)
        conditions[obstacle] = condition if earlier is None else self.em.Or(earlier, condition)

    def groundings(self, variables: tuple[t.Var, ...]):
        if not variables:
            yield {}
            return
        first, rest = variables[0], variables[1:]
        for decl in self.task.all_objects.values():
            if self.hierarchy.fits(decl.type, first.type):
                for binding in self.groundings(rest):
                    yield {first.name: t.Obj(decl.name, decl.type), **binding}

    # ------------------------------------------------------------ initial state and metric

    def set_initial_values(self) -> None:
        add_timed_literals(self)
        for value in self.task.init:
            if isinstance(value.target, t.PredAtom):
                target = self.formula(value.target, {})
                self.out.problem.set_initial_value(target, self.em.Bool(value.value))
            elif not (value.target.function.name == "total-cost"
                      and self.metric_is_action_costs()):
                target = self.term(value.target, {})
                self.out.problem.set_initial_value(target, self.term(value.value, {}))
                guard = self.guards.get(value.target.function.name)
                if guard is not None:
                    args = [self.term(a, {}) for a in value.target.args]
                    self.out.problem.set_initial_value(self.em.FluentExp(guard, args),
                                                       self.em.TRUE())

    def metric_is_action_costs(self) -> bool:
        """`(:metric minimize (total-cost))` where total-cost starts at 0 and is only ever
        increased unconditionally: then it becomes the actions' costs (UP's reader rule)."""
        if self._action_costs is None:
            self._action_costs = self.compute_action_costs()
        return self._action_costs

    def compute_action_costs(self) -> bool:
        metric = self.task.metric
        if metric is None or metric.direction != "minimize":
            return False
        expression = metric.expression
        if not (isinstance(expression, t.FluentTerm)
                and expression.function.name == "total-cost"):
            return False
        starts_at_zero = any(
            isinstance(v.target, t.FluentTerm) and v.target.function.name == "total-cost"
            and isinstance(v.value, t.Num) and float(v.value.value) == 0
            for v in self.task.init)
        return starts_at_zero and not self.total_cost_used_otherwise()

    def total_cost_used_otherwise(self) -> bool:
        """Read in a condition or goal, or changed other than by a top-level increase."""
        if self.task.goal is not None and mentions_total_cost(self.task.goal):
            return True
        for action in self.task.actions.values():
            if action.precondition is not None and mentions_total_cost(action.precondition):
                return True
            for effect, top_level in all_effects(action.effect):
                if mentions_total_cost(effect) and not (
                        top_level and isinstance(effect, t.AssignEff) and effect.op == "increase"
                        and effect.fluent.function.name == "total-cost"
                        and not mentions_total_cost(effect.value)):
                    return True
        return False

    def partial_costs(self) -> set[str]:
        """Static functions in action costs whose value is set for some arguments only, as
        in most competition cost domains (`(dist a b)` given, `(dist b a)` never set)."""
        if self._partial_costs is None:
            self._partial_costs = set()
            if self.define_costs and self.metric_is_action_costs():
                used = {term.function.name for action in self.task.actions.values()
                        for term in self.cost_terms(action)}
                self._partial_costs = {name for name in used if self.is_partial(name)}
        return self._partial_costs

    def is_partial(self, name: str) -> bool:
        function = self.task.functions[name]
        if any(isinstance(e, t.AssignEff) and e.fluent.function.name == name
               for a in self.task.actions.values() for e, _ in all_effects(a.effect)):
            return False  # not static: its value in a state is not the initial one
        combinations = 1
        for parameter in function.parameters:
            combinations *= sum(self.hierarchy.fits(o.type, parameter.type)
                                for o in self.task.all_objects.values())
        given = {v.target.args for v in self.task.init
                 if isinstance(v.target, t.FluentTerm) and v.target.function.name == name}
        return len(given) < combinations

    def add_guard(self, function: t.Function) -> None:
        """An action whose cost is undefined cannot be applied (PDDL; Fast Downward's
        translator stops on one it reaches): each such action requires `F-defined`, true
        where F is set; F itself gets the default 0, as UP wants every number defined."""
        name = self.fresh(f"{function.name}-defined")
        guard = upm.Fluent(name, self.tm.BoolType(), self.signature(function.parameters),
                           self.env)
        self.guards[function.name] = guard
        self.out.problem.add_fluent(guard, default_initial_value=False)

    def name_taken(self, name: str) -> bool:
        task = self.task
        return any(name in names for names in (task.types, task.predicates, task.functions,
                                               task.actions, task.all_objects))

    def cost_terms(self, action: t.Action) -> list[t.FluentTerm]:
        """The function applications in the amounts the action adds to total-cost."""
        found: list[t.FluentTerm] = []
        for effect in flat_effects(action.effect):
            if (isinstance(effect, t.AssignEff) and effect.op == "increase"
                    and effect.fluent.function.name == "total-cost"):
                found += fluent_terms(effect.value)
        return found

    def guarded_cost_terms(self, action: t.Action) -> list[t.FluentTerm]:
        if not self.partial_costs():
            return []
        return [term for term in self.cost_terms(action)
                if term.function.name in self.guards]

    def set_metric(self) -> None:
        metric = self.task.metric
        if metric is None:
            return
        if self.metric_is_action_costs():
            costs = {up_action: cost for name, action in self.task.actions.items()
                     for up_action, env in self.copies.get(name, ())
                     if (cost := self.action_cost(action, env)) is not None}
            self.out.problem.add_quality_metric(
                upm.metrics.MinimizeActionCosts(costs, default=self.em.Int(0),
                                                environment=self.env))
            return
        expression = metric.expression
        if isinstance(expression, t.FluentTerm) and expression.function.name == "total-time" \
                and not expression.args and metric.direction == "minimize":
            self.out.problem.add_quality_metric(upm.metrics.MinimizeMakespan(self.env))
            return
        build = (upm.metrics.MinimizeExpressionOnFinalState if metric.direction == "minimize"
                 else upm.metrics.MaximizeExpressionOnFinalState)
        self.out.problem.add_quality_metric(build(self.term(expression, {}), self.env))

    def action_cost(self, action: t.Action, env: dict):
        """The first amount by which the action increases total-cost; None when it does not."""
        for effect in flat_effects(action.effect):
            if (isinstance(effect, t.AssignEff) and effect.op == "increase"
                    and effect.fluent.function.name == "total-cost"):
                return self.term(effect.value, env)
        return None


def describe_motion(problem: upm.Problem) -> str:
    """The motion constraints with their obstacles, which UP's own printout leaves out."""
    lines = []
    for action in problem.actions:
        for constraint in getattr(action, "motion_constraints", ()):
            conditions = conditions_of(constraint)
            avoid = ", ".join(f"{movable.name} at {pose}" + (
                f" when {conditions[movable]}" if movable in conditions else "")
                for movable, pose in (constraint.obstacles or {}).items())
            waypoints = ", ".join(str(w) for w in constraint.waypoints)
            carrying = ", ".join(str(c) for c in carried_of(constraint))
            carrying = f" carrying [{carrying}]" if carrying else ""
            lines.append(f"  {action.name}: path of {constraint.movable}{carrying} from "
                         f"{constraint.starting} to [{waypoints}] avoiding [{avoid}]")
    return "motion constraints = [\n" + "\n".join(lines) + "\n]" if lines else ""


def mentions_total_cost(node) -> bool:
    """Whether `total-cost` occurs anywhere inside a formula, term or effect."""
    if isinstance(node, t.FluentTerm) and node.function.name == "total-cost":
        return True
    if isinstance(node, (tuple, list)):
        return any(mentions_total_cost(n) for n in node)
    if hasattr(node, "__dataclass_fields__") and not isinstance(node, (t.Function, t.Predicate)):
        return any(mentions_total_cost(getattr(node, f)) for f in node.__dataclass_fields__
                   if f != "at")  # `at` is where the node came from
    return False


def fluent_terms(term) -> list[t.FluentTerm]:
    """Every function application in a numeric term, outermost first."""
    if isinstance(term, t.FluentTerm):
        return [term] + [inner for arg in term.args for inner in fluent_terms(arg)]
    if isinstance(term, t.Arith):
        return [inner for arg in term.args for inner in fluent_terms(arg)]
    return []


def all_effects(effect: t.Effect | None, top_level: bool = True):
    """Every leaf effect with whether it is unconditional and outside any forall."""
    if effect is None:
        return
    if isinstance(effect, t.AndEff):
        for part in effect.parts:
            yield from all_effects(part, top_level)
    elif isinstance(effect, (t.ForallEff, t.WhenEff)):
        yield from all_effects(effect.body, False)
        if isinstance(effect, t.WhenEff):
            yield effect.condition, False
    else:
        yield effect, top_level


def flat_effects(effect: t.Effect | None):
    if effect is None:
        return
    if isinstance(effect, t.AndEff):
        for part in effect.parts:
            yield from flat_effects(part)
    else:
        yield effect


def obstacle_parameters(action: t.Action) -> tuple[t.Var, ...]:
    """The action's parameters that some `:avoid` entry names as its movable."""
    named = {spec.movable.name for constraint in action.motion
             for spec in constraint.obstacles
             if isinstance(spec.movable, t.Var)
             and spec.movable.name not in {v.name for v in spec.variables}}
    return tuple(v for v in action.parameters if v.name in named)


def substitute(term: t.Term, binding: dict[str, t.Obj]) -> t.Term:
    if isinstance(term, t.Var) and term.name in binding:
        return binding[term.name]
    if isinstance(term, t.FluentTerm):
        return t.FluentTerm(term.function, tuple(substitute(a, binding) for a in term.args),
                            term.span)
    return term
