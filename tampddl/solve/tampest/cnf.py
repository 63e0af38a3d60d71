"""TAMPEST's steps as CNF for a CDCL SAT solver (Glucose 4.2 through PySAT).

The same planning encoding as `encoding` (its structure analysis is reused: mutable
fluents, writers and readers, counters), written as clauses instead of z3 terms, for
problems whose changing fluents are all finite: Booleans, objects and counters. z3's
finite-domain solver bit-blasts such problems to SAT too, but its SAT core was the limit:
on a ten-door Doors instance at horizon 36, after two refuted plans, z3 found no plan in
120 s, while Glucose found one in 2.2 s on z3's own CNF of the same formula
(docs/solving.md).

State t holds, per mutable fluent, one variable for a Boolean and one per value for an
object fluent or a counter (exactly one true: the fluent's value). An object fluent's
values are those it can take (its initial value and what effects assign); a counter's are
its initial value widened by what `horizon` steps can add or take away, cut where a
precondition keeps it (`(< (carried ?r) (capacity ?r))`).

Every step is the same clauses over its own variables: step 1 is built once over *slots*
(state 0, state 1, step 1's actions, their auxiliaries) and each step t maps the slots to
its variables with one array lookup. Lemmas are built once over the same slots and mapped
the same way.
"""

from __future__ import annotations

import itertools
import threading
from fractions import Fraction
from typing import Callable

import numpy as np
import unified_planning.model as upm
from pysat.solvers import Solver
from unified_planning.model.effect import EffectKind
from unified_planning.model.operators import OperatorKind as Op

from tampddl.solve.tampest.encoding import Encoding, EncodingUnsupported

SAT_SOLVER = "glucose42"
PAIRWISE_AT_MOST_ONE = 6  # up to this many literals, pairwise clauses; past it, a ladder

Value = object  # an object fluent's upm.Object, a counter's int
Literal = int | bool  # a slot or variable literal, or a constant truth


class Template:
    """Clauses over slots, flattened for mapping: signed slot `literals` and each clause's
    (start, end) in them."""

    def __init__(self, clauses: list[list[int]], slots: int):
        self.slots = slots  # the highest slot used (local auxiliaries included)
        ends = np.cumsum([len(c) for c in clauses], dtype=np.int64).tolist()
        self.bounds = list(zip([0, *ends[:-1]], ends))
        self.literals = np.array([lit for clause in clauses for lit in clause], dtype=np.int64)
        self.signs = np.sign(self.literals)
        self.magnitudes = np.abs(self.literals)
        self.count = len(clauses)

    def mapped(self, slot_to_var: np.ndarray) -> list[list[int]]:
        """The clauses over the variables `slot_to_var` gives (one vectorised lookup, then
        list slices: numpy's split into a million small arrays took seconds)."""
        flat = (self.signs * slot_to_var[self.magnitudes]).tolist()
        return [flat[start:end] for start, end in self.bounds]


class Clauses:
    """Tseitin translation of UP conditions into clauses, over a literal space given by
    `state` (a fluent's value → literal) and `fresh` (a new auxiliary)."""

    def __init__(self, steps: CnfSteps, state: Callable[[upm.FNode, Value], int],
                 fresh: Callable[[], int]):
        self.steps, self.state, self.fresh = steps, state, fresh
        self.clauses: list[list[int]] = []
        self.cache: dict[upm.FNode, Literal] = {}

    def require(self, node: upm.FNode, guard: int | None = None) -> None:
        """`guard → node` (just `node` without a guard)."""
        if node.node_type == Op.AND:
            for arg in node.args:
                self.require(arg, guard)
            return
        lit = self.lit(node)
        if lit is True:
            return
        prefix = [] if guard is None else [-guard]
        self.clauses.append(prefix if lit is False else prefix + [lit])

    def lit(self, node: upm.FNode) -> Literal:
        if node not in self.cache:
            self.cache[node] = self._lit(node)
        return self.cache[node]

    def _lit(self, node: upm.FNode) -> Literal:
        kind = node.node_type
        if kind == Op.BOOL_CONSTANT:
            return node.bool_constant_value()
        if kind == Op.FLUENT_EXP:
            if node in self.steps.domains:
                return self.state(node, True)
            return self.steps.static(node).bool_constant_value()
        if kind == Op.NOT:
            inner = self.lit(node.arg(0))
            return (not inner) if isinstance(inner, bool) else -inner
        if kind == Op.AND:
            return self.conjunction([self.lit(a) for a in node.args])
        if kind == Op.OR:
            return self.disjunction([self.lit(a) for a in node.args])
        if kind == Op.IMPLIES:
            return self.disjunction([negate(self.lit(node.arg(0))), self.lit(node.arg(1))])
        if kind in (Op.IFF, Op.EQUALS) and node.arg(0).type.is_bool_type():
            a, b = self.lit(node.arg(0)), self.lit(node.arg(1))
            return self.disjunction([self.conjunction([a, b]),
                                     self.conjunction([negate(a), negate(b)])])
        if kind in COMPARISONS:
            return self.comparison(node)
        raise EncodingUnsupported(f"{node}: {kind.name} is not supported by the SAT encoding")

    def conjunction(self, lits: list[Literal]) -> Literal:
        if any(lit is False for lit in lits):
            return False
        lits = list(dict.fromkeys(lit for lit in lits if lit is not True))
        if not lits:
            return True
        if len(lits) == 1:
            return lits[0]
        aux = self.fresh()  # aux ↔ ∧ lits
        self.clauses += [[-aux, lit] for lit in lits]
        self.clauses.append([aux] + [-lit for lit in lits])
        return aux

    def disjunction(self, lits: list[Literal]) -> Literal:
        return negate(self.conjunction([negate(lit) for lit in lits]))

    def comparison(self, node: upm.FNode) -> Literal:
        """An (in)equality between finite terms: the disjunction, over the pairs of values
        the sides can take, of the pairs where it holds."""
        left, right = (self.values(arg) for arg in node.args)
        test = COMPARISONS[node.node_type]
        cases = [self.conjunction([a, b]) for u, a in left.items() for v, b in right.items()
                 if test(u, v)]
        return self.disjunction(cases)

    def values(self, node: upm.FNode) -> dict[Value, Literal]:
        """A finite term's possible values, each with the literal saying it has it."""
        steps = self.steps
        if node.is_fluent_exp() and node in steps.domains:
            return {value: self.state(node, value) for value in steps.domains[node]}
        if node.is_fluent_exp():
            node = steps.static(node)
        if node.is_object_exp():
            return {node.object(): True}
        if node.is_int_constant() or node.is_real_constant():
            return {Fraction(node.constant_value()): True}
        if node.node_type in (Op.PLUS, Op.MINUS):
            return self.arithmetic(node)
        raise EncodingUnsupported(f"{node}: not a finite term the SAT encoding supports")

    def arithmetic(self, node: upm.FNode) -> dict[Value, Literal]:
        result: dict[Value, list[Literal]] = {}
        sides = [self.values(arg) for arg in node.args]
        if len(sides) != 2:
            raise EncodingUnsupported(f"{node}: only binary sums and differences")
        sign = 1 if node.node_type == Op.PLUS else -1
        for u, a in sides[0].items():
            for v, b in sides[1].items():
                result.setdefault(u + sign * v, []).append(self.conjunction([a, b]))
        return {value: self.disjunction(lits) for value, lits in result.items()}


COMPARISONS = {
    Op.EQUALS: lambda a, b: a == b, Op.LE: lambda a, b: a <= b, Op.LT: lambda a, b: a < b,
}


def negate(lit: Literal) -> Literal:
    return (not lit) if isinstance(lit, bool) else -lit


class CnfSteps:
    """Steps, lemmas, goals and checks over one incremental SAT solver (`tampest.Steps`)."""

    def __init__(self, structure: Encoding, horizon: int):
        self.structure = structure
        self.problem = structure.problem
        self.actions = structure.actions
        self.action_index = {action.name: i for i, action in enumerate(self.actions)}
        self._settable: dict[tuple[str, upm.FNode], frozenset | None] = {}
        self.domains = self.fluent_domains(horizon)
        self.state_slots: dict[tuple[upm.FNode, Value], int] = {}
        for fluent, domain in self.domains.items():
            for value in domain:
                self.state_slots[fluent, value] = len(self.state_slots) + 1
        self.width = len(self.state_slots)  # variables per state
        self.solver = Solver(name=SAT_SOLVER)
        self.variables = 0
        self.states: list[np.ndarray] = []  # per state t: its variables, slot order
        self.step_vars: list[np.ndarray] = [np.zeros(0, np.int64)]  # per step: actions, aux
        self.goals: dict[int, int] = {}
        self.model: list[int] | None = None
        self.template, self.step_aux = self.transition_template()
        self.add_clauses(self.initial_clauses())
        # the goal translated once now, so that what the CNF cannot say is found here, where
        # the caller can still take z3, not at the first check
        Clauses(self, self.state_slot(0), lambda: 0).require(all_goals(self.problem))

    # ------------------------------------------------------------------ domains
    def fluent_domains(self, horizon: int) -> dict[upm.FNode, list[Value]]:
        domains: dict[upm.FNode, list[Value]] = {}
        for fluent in self.structure.mutable:
            kind = fluent.type
            if kind.is_bool_type():
                domains[fluent] = [True]
            elif kind.is_user_type():
                domains[fluent] = self.object_domain(fluent)
            elif fluent in self.structure.counters:
                domains[fluent] = self.counter_domain(fluent, horizon)
            else:
                raise EncodingUnsupported(f"{fluent}: a numeric fluent that is not a counter")
        return domains

    def object_domain(self, fluent: upm.FNode) -> list[Value]:
        """The initial value and every value an effect may assign, in the problem's order."""
        values = {self.static(fluent).object()}
        for action in self.structure.writers[fluent]:
            settable = self.settable(action, fluent)
            if settable is None:
                return list(self.problem.objects(fluent.type))
            values |= settable
        return [o for o in self.problem.objects(fluent.type) if o in values]

    def counter_domain(self, fluent: upm.FNode, horizon: int) -> list[Value]:
        """What `horizon` steps can reach, within the fluent type's bounds."""
        low, high = self.structure.counters[fluent].bounds(horizon)
        kind = fluent.type
        if kind.lower_bound is not None:
            low = max(low, int(Fraction(kind.lower_bound)))
        if kind.upper_bound is not None:
            high = min(high, int(Fraction(kind.upper_bound)))
        return [Fraction(v) for v in range(low, high + 1)]

    def static(self, fluent: upm.FNode) -> upm.FNode:
        return self.structure.initial_value(fluent)

    def settable(self, action, fluent: upm.FNode) -> frozenset | None:
        """The values the action's effects may give `fluent`, None for any (a value
        computed in the state, or a counter's step); a static fluent's value is its initial
        one (Doors' `open-pose`). Memoised: asked per value and writer."""
        key = (action.name, fluent)
        if key not in self._settable:
            values: set | None = set()
            for effect in action.action.effects:
                if effect.fluent != fluent:
                    continue
                target = effect.value
                if target.is_fluent_exp() and target not in self.structure.writers:
                    target = self.static(target)
                if effect.kind in (EffectKind.INCREASE, EffectKind.DECREASE):
                    values = None
                elif target.is_bool_constant() and values is not None:
                    values.add(target.bool_constant_value())
                elif target.is_object_exp() and values is not None:
                    values.add(target.object())
                else:
                    values = None
            self._settable[key] = None if values is None else frozenset(values)
        return self._settable[key]

    # ------------------------------------------------------------------ slots and variables
    def fresh_vars(self, count: int) -> np.ndarray:
        first = self.variables + 1
        self.variables += count
        return np.arange(first, first + count, dtype=np.int64)

    def slot_space(self, t: int, local: int = 0) -> np.ndarray:
        """Slot → variable for step t: state t-1, state t, step t's actions and auxiliaries,
        then `local` new variables (a lemma's own auxiliaries)."""
        parts = [np.zeros(1, np.int64), self.states[t - 1], self.states[t], self.step_vars[t]]
        if local:
            parts.append(self.fresh_vars(local))
        return np.concatenate(parts)

    def action_slot(self, index: int) -> int:
        return 2 * self.width + 1 + index

    def state_slot(self, which: int) -> Callable[[upm.FNode, Value], int]:
        """Slots of state 0 (`which` 0: before step 1) or state 1."""
        return lambda fluent, value: self.state_slots[fluent, value] + which * self.width

    def transition_template(self) -> tuple[Template, int]:
        base = 2 * self.width + len(self.actions)
        slots = itertools.count(base + 1)
        fresh = slots.__next__  # auxiliaries after the states' and actions' slots
        before = Clauses(self, self.state_slot(0), fresh)  # conditions read state 0
        self._some: dict[frozenset[int], int] = {}  # `some_of`, within this template
        for index, action in enumerate(self.actions):
            do = self.action_slot(index)
            for condition in action.action.preconditions:
                before.require(condition, do)
            for effect in action.action.effects:
                self.effect_clauses(before, effect, do)
        for fluent in self.structure.mutable:
            self.frame_and_mutex(before, fluent, fresh)
            self.exactly_one(before, [self.state_slot(1)(fluent, v)
                                      for v in self.domains[fluent]], fresh)
        highest = next(slots) - 1
        return Template(before.clauses, highest), highest - base

    def effect_clauses(self, before: Clauses, effect, do: int) -> None:
        """`do → state 1 has the effect`, its value read in state 0."""
        fluent, now = effect.fluent, self.state_slot(1)
        if effect.is_conditional() or effect.is_forall():
            raise EncodingUnsupported("conditional or universal effects")
        if fluent.type.is_bool_type():
            value = before.lit(effect.value)
            after = now(fluent, True)
            if value is True or value is False:
                before.clauses.append([-do, after if value else -after])
            else:
                before.clauses += [[-do, -value, after], [-do, value, -after]]
            return
        if effect.kind in (EffectKind.INCREASE, EffectKind.DECREASE):
            return  # per counter and amount, in `counter_steps`
        for value, lit in before.values(effect.value).items():
            if lit is False:
                continue
            premise = [-do] + ([] if lit is True else [-lit])
            reachable = (fluent, value) in self.state_slots  # else: not taken then
            before.clauses.append(premise + [now(fluent, value)] if reachable else premise)

    def counter_steps(self, clauses: Clauses, fluent: upm.FNode) -> None:
        """A counter's increases and decreases, grouped by amount: one literal per amount
        says that an action adding it is taken (at most one writer is), and each value
        moves by it (clauses per value and amount, not per value and action: Delivery has
        hundreds of loading actions and a hundred values)."""
        then, now = self.state_slot(0), self.state_slot(1)
        by_amount: dict[Fraction, list[int]] = {}
        for index, action in enumerate(self.actions):
            for effect in action.action.effects:
                if effect.fluent != fluent or effect.kind not in (EffectKind.INCREASE,
                                                                  EffectKind.DECREASE):
                    continue
                sign = 1 if effect.kind == EffectKind.INCREASE else -1
                amount = sign * Fraction(self.structure.static_value(effect.value))
                by_amount.setdefault(amount, []).append(self.action_slot(index))
        for amount, takers in by_amount.items():
            taken = clauses.disjunction(takers)
            for value in self.domains[fluent]:
                target = value + amount
                if (fluent, target) in self.state_slots:
                    clauses.clauses.append([-taken, -then(fluent, value), now(fluent, target)])
                else:  # past what `horizon` steps reach: not taken from this value
                    clauses.clauses.append([-taken, -then(fluent, value)])

    def frame_and_mutex(self, clauses: Clauses, fluent: upm.FNode,
                        fresh: Callable[[], int]) -> None:
        """A value appears only through an action that may set it; at most one writer per
        fluent and step, and no reader after a writer in the step's order."""
        then, now = self.state_slot(0), self.state_slot(1)
        index = self.action_index
        writers = [self.action_slot(index[a.name]) for a in self.structure.writers[fluent]]
        written = clauses.disjunction(writers)
        setters = self.setters(fluent)
        for value in self.domains[fluent]:
            clauses.clauses.append([-now(fluent, value), then(fluent, value),
                                    *shortest(setters[value], writers, written)])
            if fluent.type.is_bool_type():  # and disappears only through one that may clear it
                clauses.clauses.append([now(fluent, value), -then(fluent, value),
                                        *shortest(setters[False], writers, written)])
        self.at_most_one(clauses, writers, fresh)
        self.readers_after_writers(clauses, fluent, fresh)
        if fluent in self.structure.counters:
            self.counter_steps(clauses, fluent)

    def readers_after_writers(self, clauses: Clauses, fluent: upm.FNode, fresh) -> None:
        """No reader after a writer of the step's order (`Encoding.reader_groups`): a chain
        of literals, the k-th true when one of the first k writers is taken."""
        writers = [self.action_slot(self.action_index[w.name])
                   for w in self.structure.writers[fluent]]
        made, chain = 0, None  # writers folded into the chain so far; its last literal
        for count, readers in self.structure.reader_groups(fluent):
            while made < count:
                link = fresh()
                clauses.clauses.append([-writers[made], link])
                if chain is not None:
                    clauses.clauses.append([-chain, link])
                chain, made = link, made + 1
            slots = [self.action_slot(self.action_index[r.name]) for r in readers]
            clauses.clauses += [[-chain, -some] for some in self.some_of(clauses, slots, fresh)]

    def some_of(self, clauses: Clauses, slots: list[int], fresh) -> list[int]:
        """Literals one of which is true when one of `slots` is: the slots themselves when
        few, else one literal shared by every fluent read by the same set of actions (each
        Rovers move reads all ten doors' poses: 50,000 clauses per door become one)."""
        if len(slots) <= 2:
            return slots
        key = frozenset(slots)
        if key not in self._some:
            some = self._some[key] = fresh()
            clauses.clauses += [[-slot, some] for slot in slots]
        return [self._some[key]]

    def setters(self, fluent: upm.FNode) -> dict[Value, list[int]]:
        """Per value (and False for a Boolean), the slots of the writers that may set it."""
        values = list(self.domains[fluent]) + ([False] if fluent.type.is_bool_type() else [])
        result: dict[Value, list[int]] = {value: [] for value in values}
        for action in self.structure.writers[fluent]:
            slot = self.action_slot(self.action_index[action.name])
            settable = self.settable(action, fluent)
            for value in (values if settable is None else settable):
                if value in result:
                    result[value].append(slot)
        return result

    def exactly_one(self, clauses: Clauses, lits: list[int], fresh) -> None:
        if len(lits) == 1:
            return  # a Boolean: its one variable is the fluent
        clauses.clauses.append(list(lits))
        self.at_most_one(clauses, lits, fresh)

    @staticmethod
    def at_most_one(clauses: Clauses, lits: list[int], fresh) -> None:
        if len(lits) <= 1:
            return
        if len(lits) <= PAIRWISE_AT_MOST_ONE:
            clauses.clauses += [[-a, -b] for i, a in enumerate(lits) for b in lits[i + 1:]]
            return
        # sequential counter: s_i ↔ some of lits[0..i] is true
        previous = None
        for i, lit in enumerate(lits[:-1]):
            seen = fresh()
            clauses.clauses.append([-lit, seen])
            if previous is not None:
                clauses.clauses += [[-previous, seen], [-previous, -lit]]
            previous = seen
        clauses.clauses.append([-previous, -lits[-1]])

    # ------------------------------------------------------------------ the steps
    def initial_clauses(self) -> list[list[int]]:
        self.states.append(self.fresh_vars(self.width))
        result = []
        for (fluent, value), slot in self.state_slots.items():
            var = int(self.states[0][slot - 1])
            start = self.static(fluent)
            holds = (start.bool_constant_value() if value is True
                     else (start.object() == value if start.is_object_exp()
                           else Fraction(start.constant_value()) == value))
            result.append([var if holds else -var])
        return result

    def add_step(self) -> None:
        self.states.append(self.fresh_vars(self.width))
        self.step_vars.append(self.fresh_vars(len(self.actions) + self.step_aux))
        t = len(self.states) - 1
        self.add_clauses(self.template.mapped(self.slot_space(t)))

    def lemma(self, conditions: dict[str, upm.FNode]) -> Template:
        """`do → condition (state 0)` for each named action, over step 1's slots."""
        slots = itertools.count(self.step_slots + 1)  # the lemma's own auxiliaries
        clauses = Clauses(self, self.state_slot(0), slots.__next__)
        for name, condition in conditions.items():
            clauses.require(condition, self.action_slot(self.action_index[name]))
        return Template(clauses.clauses, next(slots) - 1)

    def add_lemma(self, lemma: Template, t: int) -> None:
        self.add_clauses(lemma.mapped(self.slot_space(t, lemma.slots - self.step_slots)))

    @property
    def step_slots(self) -> int:
        """Slots a step has: states t-1 and t, its actions, its auxiliaries."""
        return 2 * self.width + len(self.actions) + self.step_aux

    def add_goal(self, h: int) -> None:
        """The goal at state h, under an assumption (`check` assumes it)."""
        state = self.states[h]
        clauses = Clauses(self, lambda f, v: int(state[self.state_slots[f, v] - 1]),
                          lambda: int(self.fresh_vars(1)[0]))
        guard = int(self.fresh_vars(1)[0])
        for goal in self.problem.goals:
            clauses.require(goal, guard)
        self.add_clauses(clauses.clauses)
        self.goals[h] = guard

    def add_clauses(self, clauses: list[list[int]]) -> None:
        self.solver.append_formula(clauses)

    # ------------------------------------------------------------------ checks
    def check(self, h: int, max_conflicts: int | None, timeout: float | None) -> bool | None:
        """Sat, unsat, or None when a limit stopped it."""
        self.solver.conf_budget(-1 if max_conflicts is None else max_conflicts)
        timer = None
        if timeout is not None:
            timer = threading.Timer(timeout, self.solver.interrupt)
            timer.start()
        try:
            answer = self.solver.solve_limited(assumptions=[self.goals[h]],
                                               expect_interrupt=True)
        finally:
            if timer is not None:
                timer.cancel()
            self.solver.clear_interrupt()
        self.model = self.solver.get_model() if answer else None
        return answer

    def conflicts(self) -> int:
        return int(self.solver.accum_stats().get("conflicts", 0))

    @staticmethod
    def reason_unknown() -> str:
        return f"{SAT_SOLVER} stopped at its conflict or time limit"

    def plan_names(self, h: int) -> list[list[str]]:
        model = self.model
        result = []
        for t in range(1, h + 1):
            ids = self.step_vars[t][:len(self.actions)]
            result.append([self.actions[i].name for i, var in enumerate(ids)
                           if model[var - 1] > 0])
        return result

    def close(self) -> None:
        self.solver.delete()


def shortest(setters: list[int], writers: list[int], written: Literal) -> list[Literal]:
    """The setters of a value, or the literal that some writer is taken when they all are
    (a counter's value, or a fluent every writer may set)."""
    return [written] if len(setters) == len(writers) else setters


def all_goals(problem: upm.Problem) -> upm.FNode:
    return problem.environment.expression_manager.And(*problem.goals)
