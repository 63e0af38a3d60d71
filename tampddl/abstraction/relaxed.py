"""Relaxed reachability of a ground problem: which values each fluent can ever take.

Every fluent keeps the set of values it has had (values are added, never removed: the delete
relaxation, extended to object fluents as sets of values). An action applies once each of its
preconditions can be true under those sets, and then adds every value its effects can assign.
Each operator is evaluated on sets of possible values so that it over-approximates: whatever
a real state can make an expression, the sets allow it. So any state a plan reaches has each
fluent's value in its set, and a goal that cannot be true under the final sets is reached by
no plan. Numeric fluents are left unknown (anything), as are quantifiers and arithmetic: the
answer only ever errs towards "reachable".
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass, field
from typing import Iterable

import unified_planning.model as upm
from unified_planning.model.operators import OperatorKind as Op


class Unknown:
    """Any value at all (a numeric fluent, arithmetic, a value never set)."""

    def __repr__(self) -> str:
        return "ANY"


ANY = Unknown()
MAX_COMBINATIONS = 256  # argument combinations of a fluent read before it counts as ANY

Values = "frozenset | Unknown"


@dataclass
class Reachability:
    """The fixpoint: each ground fluent's possible values, and the actions that applied."""

    values: dict[upm.FNode, set | Unknown]
    applied: list[upm.InstantaneousAction]
    true: upm.FNode
    false: upm.FNode

    def possible(self, expression: upm.FNode) -> frozenset | Unknown:
        return Evaluator(self).values_of(expression)

    def can_hold(self, condition: upm.FNode) -> bool:
        found = self.possible(condition)
        return found is ANY or self.true in found

    def unreachable_goals(self, goals: Iterable[upm.FNode]) -> list[upm.FNode]:
        """The goal's conjuncts that no plan makes true (each conjunct of an `and` alone)."""
        return [g for g in conjuncts(goals) if not self.can_hold(g)]


def conjuncts(conditions: Iterable[upm.FNode]) -> list[upm.FNode]:
    found = []
    for condition in conditions:
        if condition.is_and():
            found += conjuncts(condition.args)
        else:
            found.append(condition)
    return found


class NotRelaxable(Exception):
    """An effect whose fluent the relaxation cannot name (quantified effects)."""


def relaxed_reachability(problem: upm.Problem,
                         excluded: set[str] = frozenset()) -> Reachability:
    """The fixpoint over `problem`'s ground actions, those named in `excluded` left out.
    Raises NotRelaxable for effects it cannot follow."""
    em = problem.environment.expression_manager
    state = Reachability(initial_values(problem), [], em.TRUE(), em.FALSE())
    actions = [a for a in problem.actions if a.name not in excluded]
    for action in actions:
        if not isinstance(action, upm.InstantaneousAction) or action.parameters:
            raise NotRelaxable(f"action {action.name} is not ground and instantaneous")
        if any(e.forall for e in action.effects):
            raise NotRelaxable(f"action {action.name} has a quantified effect")
    readers = index_readers(actions)
    pending = set(range(len(actions)))
    done: set[int] = set()
    evaluate = Evaluator(state)
    while pending:
        changed: set[upm.Fluent] = set()
        for position in sorted(pending):
            action = actions[position]
            if all(evaluate.can_hold(c) for c in action.preconditions):
                if position not in done:
                    done.add(position)
                    state.applied.append(action)
                changed |= apply(action, state, evaluate)
        pending = {p for fluent in changed for p in readers.get(fluent, ())}
        evaluate.forget()
    return state


def initial_values(problem: upm.Problem) -> dict[upm.FNode, set | Unknown]:
    values: dict[upm.FNode, set | Unknown] = {}
    for fluent_exp, value in problem.initial_values.items():
        numeric = fluent_exp.fluent().type.is_int_type() or fluent_exp.fluent().type.is_real_type()
        values[fluent_exp] = ANY if numeric else {value}
    return values


def index_readers(actions: list) -> dict[upm.Fluent, set[int]]:
    """Fluent → the actions whose preconditions or effects read it: only they can change
    when its values grow. An action that reads nothing is a reader of nothing and applies
    in the first round or never."""
    readers: dict[upm.Fluent, set[int]] = {}
    for position, action in enumerate(actions):
        read: set[upm.Fluent] = set()
        for condition in action.preconditions:
            read |= fluents_in(condition)
        for effect in action.effects:
            read |= fluents_in(effect.condition) | fluents_in(effect.value)
            read |= {f for a in effect.fluent.args for f in fluents_in(a)}
        for fluent in read:
            readers.setdefault(fluent, set()).add(position)
    return readers


def fluents_in(expression: upm.FNode) -> set[upm.Fluent]:
    found = {expression.fluent()} if expression.is_fluent_exp() else set()
    for argument in expression.args:
        found |= fluents_in(argument)
    return found


def apply(action, state: Reachability, evaluate: "Evaluator") -> set[upm.Fluent]:
    """Add the values the action's effects can assign; the fluents whose values grew."""
    grown: set[upm.Fluent] = set()
    for effect in action.effects:
        if not evaluate.can_hold(effect.condition):
            continue
        if effect.is_increase() or effect.is_decrease():
            assigned: frozenset | Unknown = ANY
        else:
            assigned = evaluate.values_of(effect.value)
        for target in evaluate.targets(effect.fluent):
            if add_values(state.values, target, assigned):
                grown.add(target.fluent())
    return grown


def add_values(values: dict, target: upm.FNode, added: frozenset | Unknown) -> bool:
    known = values.get(target)
    if known is ANY:
        return False
    if added is ANY:
        values[target] = ANY
        return True
    if known is None:
        values[target] = set(added)
        return True
    if added <= known:
        return False
    known |= added
    return True


@dataclass
class Evaluator:
    """Expressions evaluated to the sets of values they can take under the state's sets."""

    state: Reachability
    memo: dict[upm.FNode, frozenset | Unknown] = field(default_factory=dict)

    def forget(self) -> None:
        self.memo.clear()  # the sets grew

    def can_hold(self, condition: upm.FNode) -> bool:
        found = self.values_of(condition)
        return found is ANY or self.state.true in found

    def targets(self, fluent_exp: upm.FNode) -> list[upm.FNode]:
        """The ground fluents an effect on `fluent_exp` can assign (its arguments may be
        expressions themselves)."""
        choices = [self.values_of(a) for a in fluent_exp.args]
        if any(c is ANY for c in choices):
            raise NotRelaxable(f"the arguments of {fluent_exp} can be anything")
        if all(a.is_constant() for a in fluent_exp.args):
            return [fluent_exp]
        em = self.state.true.environment.expression_manager
        return [em.FluentExp(fluent_exp.fluent(), combination)
                for combination in itertools.product(*choices)]

    def values_of(self, node: upm.FNode) -> frozenset | Unknown:
        found = self.memo.get(node)
        if found is None:
            found = self.memo[node] = self._values_of(node)
        return found

    def _values_of(self, node: upm.FNode) -> frozenset | Unknown:
        if node.is_constant():
            return frozenset({node})
        if node.is_fluent_exp():
            return self.fluent_values(node)
        kind = node.node_type
        if kind in BOOLEAN_CONNECTIVES:
            return self.connective(node)
        if kind == Op.EQUALS:
            return self.equality(*node.args)
        return ANY  # arithmetic, comparisons, quantifiers, dot: anything

    def fluent_values(self, node: upm.FNode) -> frozenset | Unknown:
        values = self.state.values
        if all(a.is_constant() for a in node.args):
            found = values.get(node, ANY)
            return found if found is ANY else frozenset(found)
        choices = [self.values_of(a) for a in node.args]
        if any(c is ANY for c in choices) or \
                _product_size(choices) > MAX_COMBINATIONS:
            return ANY
        em = node.environment.expression_manager
        union: set = set()
        for combination in itertools.product(*choices):
            found = values.get(em.FluentExp(node.fluent(), combination), ANY)
            if found is ANY:
                return ANY
            union |= found
        return frozenset(union)

    def truth(self, node: upm.FNode) -> tuple[bool, bool]:
        """(can be true, can be false)."""
        found = self.values_of(node)
        if found is ANY:
            return True, True
        return self.state.true in found, self.state.false in found

    def connective(self, node: upm.FNode) -> frozenset:
        parts = [self.truth(a) for a in node.args]
        kind = node.node_type
        if kind == Op.AND:
            can_true, can_false = all(t for t, _ in parts), any(f for _, f in parts)
        elif kind == Op.OR:
            can_true, can_false = any(t for t, _ in parts), all(f for _, f in parts)
        elif kind == Op.NOT:
            can_false, can_true = parts[0]
        elif kind == Op.IMPLIES:
            (at, af), (bt, bf) = parts
            can_true, can_false = af or bt, at and bf
        else:  # IFF
            (at, af), (bt, bf) = parts
            can_true, can_false = (at and bt) or (af and bf), (at and bf) or (af and bt)
        return self.booleans(can_true, can_false)

    def equality(self, left: upm.FNode, right: upm.FNode) -> frozenset:
        a, b = self.values_of(left), self.values_of(right)
        if a is ANY or b is ANY:
            return self.booleans(True, True)
        can_true = bool(a & b)
        can_false = not (len(a) == 1 and a == b)
        return self.booleans(can_true, can_false)

    def booleans(self, can_true: bool, can_false: bool) -> frozenset:
        return frozenset(v for v, possible in ((self.state.true, can_true),
                                               (self.state.false, can_false)) if possible)


BOOLEAN_CONNECTIVES = {Op.AND, Op.OR, Op.NOT, Op.IMPLIES, Op.IFF}


def _product_size(choices: list[frozenset]) -> int:
    size = 1
    for choice in choices:
        size *= len(choice)
    return size
