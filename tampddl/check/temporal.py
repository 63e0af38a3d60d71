"""Check a PDDL 2.1 durative action: its duration, its timed conditions and timed effects.

Names, arities and types inside are checked by the same `Resolver` as an instantaneous
action's; what is new is where a time may stand. A condition is `(at start φ)`, `(at end φ)`
or `(over all φ)`, an effect `(at start e)` or `(at end e)`, each possibly under `and` and
`forall` (and an effect under `when`, with its condition at the same time). The parts are
read in the order UP's PDDLReader reads them (breadth first), so the lowering adds them in
the same order. A continuous effect, `(increase f (* #t RATE))` directly under `:effect`,
changes f over the whole duration (UP's reader takes these forms: `#t`, `(* #t RATE)`,
`(* RATE #t)`). A motion constraint stands in an `over all` condition, at the top of it or
under its `and`: the motion happens over the action's whole interval (at one instant a
motion cannot happen, so `at start` and `at end` paths are U004). `(motion-time)` in the
duration, `(= ?duration (motion-time))` or `(>= ?duration (motion-time))`, is the time the
motion takes at the movable's speed limits.
"""

from __future__ import annotations

from collections import deque

from tampddl.check import task as t
from tampddl.check.resolve import Resolver, Scope
from tampddl.syntax import ast

DURATION_OPS = ("=", "<=", ">=", "<", ">")
DURATION_FORMS = ("`(= ?duration VALUE)`, or bounds `(>= ?duration LOW)` and "
                  "`(<= ?duration HIGH)` in an `and`; VALUE or LOW may be `(motion-time)`")
CONDITION_TIMES = "`(at start ...)`, `(at end ...)` or `(over all ...)`"
EFFECT_TIMES = "`(at start ...)` or `(at end ...)`"


class DurativeChecker:
    """Checks durative actions with the domain checker's resolver, features and sink."""

    def __init__(self, resolver: Resolver, is_path):
        self.resolver = resolver
        self.features = resolver.features
        self.is_path = is_path  # the domain checker's test for a motion constraint

    def error(self, span, code: str, message: str) -> None:
        self.resolver.error(span, code, message)

    def check(self, node: ast.DurativeAction) -> t.DurativeAction:
        self.continuous: list[t.ContinuousEffect] = []
        self.motion: list[t.MotionConstraint] = []
        self.features.use("durative-actions", node.span)
        parameters = self.resolver.variables(node.parameters, "parameter")
        scope: Scope = {v.name: v for v in parameters}
        duration = self.duration(node, scope)
        timed_scope = {**scope, t.DURATION: t.Var(t.DURATION, (t.NUMBER,))}
        conditions = self.conditions(node.condition, timed_scope)
        effects = self.effects(node.effect, timed_scope)
        self.check_motion_time(node, duration)
        return t.DurativeAction(node.name.key, parameters, duration, conditions, effects,
                                node.span, node.name.span, motion=tuple(self.motion),
                                continuous=tuple(self.continuous))

    def check_motion_time(self, node: ast.DurativeAction,
                          duration: tuple[t.DurationBound, ...]) -> None:
        timed = next((b for b in duration if isinstance(b.value, t.MotionTime)), None)
        if timed is not None and not self.motion:
            self.error(timed.value.span, "D004", "`(motion-time)` is the time of the "
                       f"action's motion, and `{node.name.text}` has none: add an "
                       "`(over all (path ...))` condition")

    # ------------------------------------------------------------ duration

    def duration(self, node: ast.DurativeAction, scope: Scope) -> tuple[t.DurationBound, ...]:
        if node.duration is None:
            self.error(node.name.span, "D004", f"durative action `{node.name.text}` needs "
                       f"`:duration`: {DURATION_FORMS}")
            return ()
        parts = node.duration.parts if isinstance(node.duration, ast.And) else (node.duration,)
        bounds = [b for b in (self.bound(p, scope) for p in parts) if b is not None]
        self.check_bounds(bounds)
        return tuple(bounds)

    def bound(self, part, scope: Scope) -> t.DurationBound | None:
        if not (isinstance(part, ast.Comparison) and part.op in DURATION_OPS
                and isinstance(part.left, ast.Variable) and part.left.name.key == t.DURATION):
            self.error(part.span, "D004", f"a duration is {DURATION_FORMS}")
            return None
        if part.op != "=":
            self.features.use("duration-inequalities", part.span)
        if is_motion_time(part.right):
            return self.motion_time_bound(part)
        value = self.resolver.numeric(part.right, scope)
        return None if value is None else t.DurationBound(part.op, value, part.span)

    def motion_time_bound(self, part: ast.Comparison) -> t.DurationBound | None:
        if part.right.args or part.op not in ("=", ">="):
            self.error(part.span, "D004", "the motion's time bounds a duration as "
                       "`(= ?duration (motion-time))` or `(>= ?duration (motion-time))`")
            return None
        self.features.use("motion-constraints", part.span)
        return t.DurationBound(part.op, t.MotionTime(part.right.span), part.span)

    def check_bounds(self, bounds: list[t.DurationBound]) -> None:
        """One `=`, or at most one lower and one upper bound."""
        seen: dict[str, t.DurationBound] = {}
        for bound in bounds:
            side = "=" if bound.op == "=" else bound.op[0]
            clash = seen.get("=") or (seen.get(side) if side != "=" else
                                      next(iter(seen.values()), None))
            if clash is not None:
                self.error(bound.span, "D004", "the duration is already constrained here by "
                           f"line {clash.span.line}: {DURATION_FORMS}")
            seen.setdefault(side, bound)

    # ------------------------------------------------------------ conditions

    def conditions(self, node, scope: Scope) -> tuple[t.TimedCondition, ...]:
        found: list[t.TimedCondition] = []
        queue = deque([(node, scope, ())]) if node is not None else deque()
        while queue:
            node, scope, variables = queue.popleft()
            if isinstance(node, ast.And):
                queue.extend((part, scope, variables) for part in node.parts)
            elif isinstance(node, ast.Quantified) and node.kind == "forall":
                self.features.use("universal-preconditions", node.span)
                bound = self.resolver.variables(node.variables, "variable")
                queue.append((node.body, self.resolver.extend(scope, bound),
                              variables + bound))
            elif isinstance(node, ast.Timed):
                part = self.without_paths(node, scope, variables)
                formula = self.resolver.formula(part, scope) if part is not None else None
                if formula is not None:
                    found.append(t.TimedCondition(node.when, forall(variables, formula),
                                                  node.span))
            else:
                self.error(node.span, "D002", "a condition of a durative action needs a "
                           f"time: {CONDITION_TIMES}")
                self.resolver.formula(node, scope)  # still report what is wrong inside
        return tuple(found)

    def without_paths(self, timed: ast.Timed, scope: Scope, variables: tuple):
        """The condition without its `path` conjuncts (None when nothing else is left): an
        `over all` path outside any `forall` is one of the action's motions, any other is
        reported (U004)."""
        node = timed.part
        parts = node.parts if isinstance(node, ast.And) else (node,)
        kept = []
        for part in parts:
            if not self.is_path(part):
                kept.append(part)
            elif timed.when != t.OVER_ALL:
                self.error(part.span, "U004", "a motion takes time, so in a durative action "
                           "it happens over the whole interval: write `(over all (path ...))`"
                           f", not at {timed.when}")
            elif variables:
                self.error(part.span, "U004", "a `path` under `forall` is not supported; "
                           "give the motion its own `(over all (path ...))` condition")
            elif (constraint := self.resolver.motion(part, scope)) is not None:
                self.motion.append(constraint)
        if len(kept) == len(parts):
            return node
        if not kept:
            return None
        return kept[0] if len(kept) == 1 and not isinstance(node, ast.And) else \
            ast.And(tuple(kept), node.span)

    # ------------------------------------------------------------ effects

    def effects(self, node, scope: Scope) -> tuple[t.TimedEffect, ...]:
        found: list[t.TimedEffect] = []
        queue = deque([(node, scope, ())]) if node is not None else deque()
        while queue:
            node, scope, variables = queue.popleft()
            if isinstance(node, ast.AndEffect):
                queue.extend((part, scope, variables) for part in node.parts)
            elif isinstance(node, ast.ForallEffect):
                self.features.use("conditional-effects", node.span)
                bound = self.resolver.variables(node.variables, "variable")
                queue.append((node.body, self.resolver.extend(scope, bound),
                              variables + bound))
            elif isinstance(node, ast.TimedEffect):
                timed = self.timed_effect(node, scope, variables)
                if timed is not None:
                    found.append(timed)
            elif isinstance(node, ast.WhenEffect):
                timed = self.conditional_effect(node, scope, variables)
                if timed is not None:
                    found.append(timed)
            elif isinstance(node, ast.NumericEffect) and changes_over_time(node):
                self.continuous_effect(node, scope, variables)
            else:
                self.untimed_effect(node, scope)
        return tuple(found)

    def continuous_effect(self, node: ast.NumericEffect, scope: Scope,
                          variables: tuple[t.Var, ...]) -> None:
        self.features.use("continuous-effects", node.span)
        rate = rate_of(node.value)
        if node.op not in ("increase", "decrease") or rate is None:
            self.error(node.value.span if rate is None else node.span, "D005",
                       "a continuous effect reads `(increase f (* #t RATE))` or "
                       "`(decrease f (* #t RATE))`")
            return
        if variables:
            self.error(node.span, "U004", "continuous effects under `forall` are not "
                       "supported yet (nor by UP's reader)")
            return
        change = self.resolver.assignment(ast.NumericEffect(node.op, node.head, rate,
                                                            node.span), scope)
        if change is not None:
            self.continuous.append(t.ContinuousEffect(change.op, change.fluent, change.value,
                                                      node.span))

    def timed_effect(self, node: ast.TimedEffect, scope: Scope,
                     variables: tuple[t.Var, ...]) -> t.TimedEffect | None:
        if node.when == t.OVER_ALL:
            self.error(node.span, "D003", "`over all` is a time of conditions; an effect "
                       f"happens {EFFECT_TIMES}")
            return None
        effect = self.resolver.effect(node.body, scope)
        if effect is None:
            return None
        return t.TimedEffect(node.when, forall_effect(variables, effect), node.span)

    def conditional_effect(self, node: ast.WhenEffect, scope: Scope,
                           variables: tuple[t.Var, ...]) -> t.TimedEffect | None:
        """`(when (at T φ) (at T e))`: UP evaluates an effect's condition at its own time."""
        self.features.use("conditional-effects", node.span)
        condition, body = node.condition, node.body
        if not (isinstance(condition, ast.Timed) and isinstance(body, ast.TimedEffect)):
            self.error(node.span, "D002", "a conditional effect of a durative action reads "
                       "`(when (at start|end CONDITION) (at start|end EFFECT))`")
            return None
        if body.when == t.OVER_ALL:
            return self.timed_effect(body, scope, variables)  # reported there (D003)
        if condition.when != body.when:
            self.error(condition.span, "U004", "a conditional effect whose condition is at "
                       "another time than its effect is not supported yet; give both the "
                       f"same time ({body.when})")
            return None
        formula = self.resolver.formula(condition.part, scope)
        effect = self.resolver.effect(body.body, scope)
        if formula is None or effect is None:
            return None
        when = t.WhenEff(formula, effect)
        return t.TimedEffect(body.when, forall_effect(variables, when), node.span)

    def untimed_effect(self, node, scope: Scope) -> None:
        span = node.atom.span if isinstance(node, ast.AddEffect) else node.span
        self.error(span, "D002", f"an effect of a durative action needs a time: {EFFECT_TIMES}")
        self.resolver.effect(node, scope)  # still report what is wrong inside


def is_motion_time(node) -> bool:
    return isinstance(node, ast.FunctionTerm) and node.name.key == t.MOTION_TIME


def changes_over_time(node: ast.NumericEffect) -> bool:
    value = node.value
    return isinstance(value, ast.TimeTick) or isinstance(value, ast.Arithmetic) and any(
        isinstance(a, ast.TimeTick) for a in value.args)


def rate_of(value) -> ast.NumericExpr | None:
    """The RATE of `#t` (1), `(* #t RATE)` or `(* RATE #t)`; None for other uses of `#t`."""
    if isinstance(value, ast.TimeTick):
        return ast.Number(1.0, "1", value.span)
    if isinstance(value, ast.Arithmetic) and value.op == "*" and len(value.args) == 2:
        first, second = value.args
        if isinstance(first, ast.TimeTick) and not isinstance(second, ast.TimeTick):
            return second
        if isinstance(second, ast.TimeTick) and not isinstance(first, ast.TimeTick):
            return first
    return None


def forall(variables: tuple[t.Var, ...], formula: t.Formula) -> t.Formula:
    return t.QuantF("forall", variables, formula) if variables else formula


def forall_effect(variables: tuple[t.Var, ...], effect: t.Effect) -> t.Effect:
    return t.ForallEff(variables, effect) if variables else effect
