"""A grounded, parameter-free UP problem as an incremental z3 planning encoding (TAMPEST).

State t holds one z3 variable per *mutable* ground fluent (one that some effect changes):
Bool for predicates, Int or Real for numeric fluents, and for object fluents an Int whose
value is the object's index, constrained to the objects of the fluent's type. Fluents no
effect changes are constants, their initial values, so they cost nothing.

Step t (t ≥ 1) goes from state t-1 to state t. Its action Bools imply their preconditions
(at t-1) and effects (at t); explanatory frame axioms let a fluent change only when an
action writing it is taken. Several actions may share a step (∃-step semantics): at most
one writer per fluent, and, in a fixed order of the actions, no action reading a fluent
that an earlier one of the step writes. Reads include the fluents of an action's motion
constraints, so run in that order each action, and each motion, sees state t-1's values of
what it reads; the plan lists a step's actions in that order. The order puts actions
without motions first: unloading at a pose and driving away can share a step.

A *counter* is a numeric fluent with an integral initial value that effects only increase
or decrease by integral constants or assign integral constants (Delivery's load). It is an
Int, and within t steps it cannot leave [low - t·down, high + t·up] (low and high: its
initial value and assigned constants; up and down: its largest step each way), bounds
asserted per state. With only Booleans, objects and counters changing, every variable is
bounded and z3's finite-domain solver applies.

Every step has the same transition, so step 1 is built from the UP expressions once and each
later step is a copy of it with its variables renamed (`at_step`: one z3 substitution in C,
where translating the ground actions again in Python took about a second per step on a
six-rover Rovers map). Lemmas over a step's actions and previous state are copied the same way.
"""

from __future__ import annotations

import bisect
from dataclasses import dataclass, field
from fractions import Fraction

import unified_planning.model as upm
import z3
from unified_planning.model.effect import EffectKind
from unified_planning.model.operators import OperatorKind as Op


@dataclass(frozen=True)
class Counter:
    low: int  # the initial value and assigned constants span [low, high]
    high: int
    up: int  # the largest increase (a decrease is a negative increase) in one step
    down: int

    def bounds(self, t: int) -> tuple[int, int]:
        """Every value reachable in t steps lies within these."""
        return self.low - t * self.down, self.high + t * self.up


class EncodingUnsupported(Exception):
    """The ground problem uses something the SMT encoding does not handle."""


@dataclass
class GroundAction:
    name: str
    action: upm.InstantaneousAction
    reads: set[upm.FNode] = field(default_factory=set)
    writes: set[upm.FNode] = field(default_factory=set)


class Encoding:
    """Builds z3 terms step by step; the caller decides what to assert and when."""

    def __init__(self, ground: upm.Problem, motion_reads: dict[str, set[upm.FNode]]):
        self.problem = ground
        self.fve = ground.environment.free_vars_extractor
        self.index = {obj: i for i, obj in enumerate(ground.all_objects)}
        self.by_index = list(ground.all_objects)
        # the order of a step's actions (∃-step semantics): actions without motions first,
        # so that a step may load or unload at a pose and then drive away
        self.actions = sorted((self.describe(a, motion_reads.get(a.name, set()))
                               for a in ground.actions),
                              key=lambda a: bool(motion_reads.get(a.name)))
        self.position = {a.name: i for i, a in enumerate(self.actions)}
        self.mutable = sorted({f for a in self.actions for f in a.writes}, key=str)
        self.writers, self.readers = self.writers_and_readers()
        self.counters = {f: c for f in self.mutable
                         if (c := self.counter(f)) is not None} if self.integral() else {}
        self.states: list[dict[upm.FNode, z3.ExprRef]] = []
        self._names = [a.name.encode() for a in self.actions]
        # per step t ≥ 1: its action Booleans, held by a z3 vector, in a C array for renaming
        self._actions_at: list[tuple[z3.AstVector, object] | None] = [None]
        self._chosen: dict[int, dict[str, z3.BoolRef]] = {}
        self._translated: dict[tuple[upm.FNode, int], z3.ExprRef] = {}
        self._template: z3.BoolRef | None = None  # step 1's transition
        self._renamings: dict[int, tuple] = {}  # step t → (size, step 1's vars, step t's)
        self._bits: dict[int, z3.BitVecRef] = {}  # step t → its actions as bits (plan_names)

    # ------------------------------------------------------------------ structure
    def describe(self, action, motion_reads: set[upm.FNode]) -> GroundAction:
        if action.parameters:
            raise EncodingUnsupported(f"{action.name}: the problem is not grounded")
        described = GroundAction(action.name, action, set(motion_reads))
        for condition in action.preconditions:
            described.reads |= self.fve.get(condition)
        for effect in action.effects:
            if effect.is_conditional() or effect.is_forall():
                raise EncodingUnsupported(f"{action.name}: conditional or universal effects "
                                          "are not supported by TAMPEST")
            described.writes.add(effect.fluent)
            described.reads |= self.fve.get(effect.value)
            described.reads |= set(self.fve.get(effect.fluent)) - {effect.fluent}
        return described

    def writers_and_readers(self) -> tuple[dict, dict]:
        """Per mutable fluent, the actions writing it and those only reading it, in the
        actions' order (one pass over the actions, not one per fluent)."""
        writers: dict = {f: [] for f in self.mutable}
        readers: dict = {f: [] for f in self.mutable}
        for action in self.actions:
            for fluent in action.writes:
                writers[fluent].append(action)
            for fluent in action.reads - action.writes:
                if fluent in readers:
                    readers[fluent].append(action)
        return writers, readers

    def reader_groups(self, fluent: upm.FNode) -> list[tuple[int, list[GroundAction]]]:
        """The fluent's readers grouped by how many of its writers come before them in the
        step order: (k, readers after exactly the first k writers), k > 0. A reader
        may share a step with a writer that comes after it (it reads the value before the
        change), not with one before it (∃-step semantics, Rintanen et al. 2006)."""
        writers = [self.position[w.name] for w in self.writers[fluent]]
        groups: dict[int, list[GroundAction]] = {}
        for reader in self.readers[fluent]:
            before = bisect.bisect_left(writers, self.position[reader.name])
            if before:
                groups.setdefault(before, []).append(reader)
        return sorted(groups.items())

    @property
    def finite(self) -> bool:
        """Only Booleans, object indices and counters (bounded) change: z3's finite-domain
        solver (QF_FD, bit-blasting to SAT) takes it, several times faster than its SMT
        core."""
        return all(f.type.is_bool_type() or f.type.is_user_type() or f in self.counters
                   for f in self.mutable)

    def integral(self) -> bool:
        """No division and no fractional constant anywhere: counters' arithmetic stays in
        the integers (a real term next to them would take QF_FD out of its logic)."""
        nodes = [c for a in self.actions for c in a.action.preconditions]
        nodes += [e.value for a in self.actions for e in a.action.effects]
        nodes += list(self.problem.goals)
        for node in walk(nodes):
            if node.is_fluent_exp() and node not in self.writers:  # a constant in the end
                node = self.initial_value(node)
            if node.node_type == Op.DIV:
                return False
            if node.is_real_constant() and Fraction(node.constant_value()).denominator != 1:
                return False
        return True

    def counter(self, fluent: upm.FNode) -> Counter | None:
        """The fluent as a counter, or None when it is not one."""
        if not (fluent.type.is_int_type() or fluent.type.is_real_type()):
            return None
        start = self.static_value(self.initial_value(fluent))
        if start is None:
            return None
        values, steps = [start], []
        for action in self.writers[fluent]:
            for effect in action.action.effects:
                if effect.fluent != fluent:
                    continue
                value = self.static_value(effect.value)
                if value is None:
                    return None
                sign = {EffectKind.INCREASE: 1, EffectKind.DECREASE: -1}.get(effect.kind)
                if sign:
                    steps.append(sign * value)
                else:
                    values.append(value)
        return Counter(min(values), max(values), max([0, *steps]),
                       max([0, *(-step for step in steps)]))

    def static_value(self, node: upm.FNode) -> int | None:
        """An integral constant's value, or a static fluent's; else None."""
        if node.is_fluent_exp() and node not in self.writers:
            node = self.initial_value(node)
        if not (node.is_int_constant() or node.is_real_constant()):
            return None
        value = Fraction(node.constant_value())
        return int(value) if value.denominator == 1 else None

    def horizon(self) -> int:
        return len(self.states) - 1

    # ------------------------------------------------------------------ states and steps
    def initial(self) -> list[z3.BoolRef]:
        """State 0 and its values."""
        assert not self.states
        state = self.new_state(0)
        self.states.append(state)
        return [var == self.constant(self.initial_value(f)) for f, var in state.items()] \
            + self.bounds(0)

    def step(self) -> list[z3.BoolRef]:
        """The next step's transition (state t-1 → t), returned for the caller to assert."""
        t = len(self.states)
        self.states.append(self.new_state(t))
        self._actions_at.append(self.new_actions(t))
        if self._template is None:
            self._template = all_of(self.transition(1))
        return [self.at_step(self._template, t), *self.counter_bounds(t)]

    def counter_bounds(self, t: int) -> list[z3.BoolRef]:
        """Per state, not in the step template: the bounds widen with t."""
        result = []
        for fluent, counter in self.counters.items():
            low, high = counter.bounds(t)
            var = self.states[t][fluent]
            result += [var >= low, var <= high]
        return result

    def transition(self, t: int) -> list[z3.BoolRef]:
        """Step t's constraints, translated from the ground actions."""
        result = self.bounds(t)
        for action in self.actions:
            result += self.action_axioms(action, t)
        for fluent in self.mutable:
            result += self.frame_and_mutex(fluent, t)
        return result

    def at_step(self, formula: z3.ExprRef, t: int) -> z3.ExprRef:
        """`formula`, over step 1 (state 0, its actions, state 1), moved to step t."""
        if t == 1:
            return formula
        renaming = self._renamings.get(t)
        if renaming is None:
            sources = [self.states[1][f] for f in self.mutable] \
                + [self.states[0][f] for f in self.mutable]
            targets = [self.states[t][f] for f in self.mutable] \
                + [self.states[t - 1][f] for f in self.mutable]
            size = len(sources) + len(self.actions)
            array = z3.z3.Ast * size
            renaming = self._renamings[t] = (
                size, array(*[v.as_ast() for v in sources], *self._actions_at[1][1]),
                array(*[v.as_ast() for v in targets], *self._actions_at[t][1]))
        size, sources, targets = renaming
        ctx = formula.ctx
        return z3.z3._to_expr_ref(z3.z3.Z3_substitute(ctx.ref(), formula.as_ast(), size,
                                                      sources, targets), ctx)

    def new_actions(self, t: int) -> tuple[z3.AstVector, object]:
        """Step t's action Booleans `do_t_NAME`, made by direct calls into z3's library:
        z3.Bool costs about 20 µs in Python, seconds per step for ten thousand actions."""
        ctx = z3.main_ctx()
        ref, sort = ctx.ref(), z3.BoolSort(ctx)
        symbol, const, push = (raw(f) for f in (z3.z3core.Z3_mk_string_symbol,
                                                 z3.z3core.Z3_mk_const,
                                                 z3.z3core.Z3_ast_vector_push))
        vector = z3.AstVector(ctx=ctx)  # holds z3's references to the constants
        array = (z3.z3.Ast * len(self._names))()
        prefix = f"do_{t}_".encode()
        for i, name in enumerate(self._names):
            array[i] = const(ref, symbol(ref, prefix + name), sort.ast)
            push(ref, vector.vector, array[i])
        return vector, array

    def chosen(self, t: int) -> dict[str, z3.BoolRef]:
        """Step t's action Booleans by action name (made when first asked)."""
        if t not in self._chosen:
            ctx = z3.main_ctx()
            array = self._actions_at[t][1]
            self._chosen[t] = {a.name: z3.BoolRef(array[i], ctx)
                               for i, a in enumerate(self.actions)}
        return self._chosen[t]

    def action_axioms(self, action: GroundAction, t: int) -> list[z3.BoolRef]:
        do = self.chosen(t)[action.name]
        result = [implies(do, self.expression(c, t - 1)) for c in action.action.preconditions]
        for effect in action.action.effects:
            after = self.states[t][effect.fluent]
            value = self.expression(effect.value, t - 1)
            before = self.states[t - 1][effect.fluent]
            if effect.kind == EffectKind.INCREASE:
                value = before + value
            elif effect.kind == EffectKind.DECREASE:
                value = before - value
            result.append(implies(do, after == value))
        return result

    def frame_and_mutex(self, fluent: upm.FNode, t: int) -> list[z3.BoolRef]:
        writers = [self.chosen(t)[a.name] for a in self.writers[fluent]]
        changed = self.states[t][fluent] != self.states[t - 1][fluent]
        written = any_of(writers)
        result = [implies(changed, written)]
        if len(writers) > 1:
            result.append(z3.AtMost(*writers, 1))
        chosen = self.chosen(t)
        for count, readers in self.reader_groups(fluent):
            # a reader after a writer in the step's order would see the old value: not in
            # one step (one implication per group, not per reader: a move reads every
            # door's pose, so there are thousands of readers)
            before = any_of([chosen[w.name] for w in self.writers[fluent][:count]])
            result.append(implies(before, z3.Not(any_of([chosen[r.name] for r in readers]))))
        return result

    def refinement(self, conditions: dict[str, upm.FNode]) -> z3.BoolRef:
        """At step 1, each named action implies its condition on the state before: one
        formula for `at_step` to copy to the other steps."""
        do = self.chosen(1)
        return all_of([z3.Not(do[name]) if condition.is_false()
                       else implies(do[name], self.expression(condition, 0))
                       for name, condition in conditions.items()])

    def goal(self, t: int) -> z3.BoolRef:
        return z3.And(*[self.expression(g, t) for g in self.problem.goals])

    def plan_names(self, model: z3.ModelRef, h: int) -> list[list[str]]:
        """The actions taken at each step 1..h (each step's actions in any order), read
        from one bit-vector per step: evaluating thousands of Booleans one by one took
        seconds per plan on a ten-rover Rovers map."""
        names = [a.name for a in self.actions]
        result = []
        for t in range(1, h + 1):
            if 1 not in self._bits:
                self._bits[1] = bits_of([self.chosen(1)[name] for name in names])
            if t not in self._bits:
                self._bits[t] = self.at_step(self._bits[1], t)
            value = model.eval(self._bits[t], model_completion=True).as_long()
            result.append([names[i] for i in range(len(names)) if value >> i & 1])
        return result

    # ------------------------------------------------------------------ variables
    def new_state(self, t: int) -> dict[upm.FNode, z3.ExprRef]:
        return {f: self.variable(f, t) for f in self.mutable}

    def variable(self, fluent: upm.FNode, t: int) -> z3.ExprRef:
        name, kind = f"{fluent}@{t}", fluent.type
        if kind.is_bool_type():
            return z3.Bool(name)
        if kind.is_int_type() or fluent in self.counters:
            return z3.Int(name)
        if kind.is_real_type():
            return z3.Real(name)
        if kind.is_user_type():
            return z3.Int(name)
        raise EncodingUnsupported(f"{fluent}: fluents of type {kind} are not supported")

    def bounds(self, t: int) -> list[z3.BoolRef]:
        """Object fluents range over their type's objects; bounded numbers over their bounds."""
        result = []
        for fluent, var in self.states[t].items():
            kind = fluent.type
            if kind.is_user_type():
                result.append(z3.Or(*[var == self.index[o] for o in self.problem.objects(kind)]))
            elif kind.is_int_type() or kind.is_real_type():
                if kind.lower_bound is not None:
                    result.append(var >= self.number(kind.lower_bound))
                if kind.upper_bound is not None:
                    result.append(var <= self.number(kind.upper_bound))
        return result

    def initial_value(self, fluent: upm.FNode) -> upm.FNode:
        try:
            return self.problem.initial_value(fluent)
        except Exception as error:  # UP raises for a fluent with neither value nor default
            raise EncodingUnsupported(f"{fluent} has no initial value") from error

    # ------------------------------------------------------------------ expressions
    def expression(self, node: upm.FNode, t: int) -> z3.ExprRef:
        """`node` evaluated in state t, translated once per state: UP's expressions are
        shared (hash-consed), and one condition such as `(= (pose r1) s)` or a lemma's
        `door-pose(d0) != c0` appears in hundreds of ground actions."""
        key = (node, t)
        found = self._translated.get(key)
        if found is None:
            found = self._translated[key] = self._translate(node, t)
        return found

    def _translate(self, node: upm.FNode, t: int) -> z3.ExprRef:
        kind = node.node_type
        if kind == Op.FLUENT_EXP:
            state = self.states[t]
            return state[node] if node in state else self.constant(self.initial_value(node))
        if kind in (Op.BOOL_CONSTANT, Op.INT_CONSTANT, Op.REAL_CONSTANT, Op.OBJECT_EXP):
            return self.constant(node)
        args = [self.expression(a, t) for a in node.args]
        if kind in SIMPLE:
            return SIMPLE[kind](*args)
        if kind == Op.EQUALS:
            return args[0] == args[1]
        if kind == Op.DIV:  # real division, also of integral constants
            return z3.ToReal(args[0]) / z3.ToReal(args[1])
        raise EncodingUnsupported(f"{node}: {kind.name} is not supported by TAMPEST")

    def constant(self, node: upm.FNode) -> z3.ExprRef:
        if node.is_bool_constant():
            return z3.BoolVal(node.bool_constant_value())
        if node.is_object_exp():
            return z3.IntVal(self.index[node.object()])
        if node.is_int_constant() or node.is_real_constant():
            return self.number(node.constant_value())
        raise EncodingUnsupported(f"{node}: not a constant")

    @staticmethod
    def number(value) -> z3.ExprRef:
        """Integral values as Ints (next to a counter; z3 widens them next to a Real)."""
        value = Fraction(value)
        if value.denominator == 1:
            return z3.IntVal(value.numerator)
        return z3.Q(value.numerator, value.denominator)


def walk(nodes: list[upm.FNode]):
    """Every node of the expressions, each once."""
    seen, stack = set(), list(nodes)
    while stack:
        node = stack.pop()
        if node not in seen:
            seen.add(node)
            stack.extend(node.args)
            yield node


def any_of(literals: list[z3.BoolRef]) -> z3.BoolRef:
    """z3.Or of many Booleans through the C API: z3.Or checks and coerces every argument
    in Python, milliseconds for the thousand move actions that read a door's pose."""
    if not literals:
        return z3.BoolVal(False)
    array, size = z3.z3._to_ast_array(literals)
    return z3.BoolRef(z3.z3.Z3_mk_or(literals[0].ctx.ref(), size, array), literals[0].ctx)


def raw(function):
    """The ctypes function under one of z3core's wrappers, which checks z3's error code
    after each call (the calls made through it here cannot fail)."""
    return function.__defaults__[0].f


def bits_of(literals: list[z3.BoolRef]) -> z3.BitVecRef:
    """A bit-vector whose bit i is literal i, concatenated as a balanced tree (a chain of
    thousands would be as deep)."""
    ctx = literals[0].ctx
    one, zero = z3.BitVecVal(1, 1, ctx), z3.BitVecVal(0, 1, ctx)
    # each result wrapped at once: the wrapper holds z3's reference count
    parts = [z3.BitVecRef(z3.z3.Z3_mk_ite(ctx.ref(), b.as_ast(), one.as_ast(), zero.as_ast()),
                          ctx)
             for b in reversed(literals)]  # the last literal is the highest bit
    while len(parts) > 1:
        paired = [z3.BitVecRef(z3.z3.Z3_mk_concat(ctx.ref(), parts[i].as_ast(),
                                                  parts[i + 1].as_ast()), ctx)
                  for i in range(0, len(parts) - 1, 2)]
        parts = paired + ([parts[-1]] if len(parts) % 2 else [])
    return parts[0]


def all_of(formulas: list[z3.BoolRef]) -> z3.BoolRef:
    """z3.And through the C API, as `any_of`."""
    if not formulas:
        return z3.BoolVal(True)
    array, size = z3.z3._to_ast_array(formulas)
    return z3.BoolRef(z3.z3.Z3_mk_and(formulas[0].ctx.ref(), size, array), formulas[0].ctx)


def implies(premise: z3.BoolRef, conclusion: z3.BoolRef) -> z3.BoolRef:
    """z3.Implies through the C API (z3.Implies coerces both sides in Python)."""
    ctx = premise.ctx
    return z3.BoolRef(z3.z3.Z3_mk_implies(ctx.ref(), premise.as_ast(), conclusion.as_ast()),
                      ctx)


SIMPLE = {
    Op.AND: lambda *a: z3.And(*a), Op.OR: lambda *a: z3.Or(*a), Op.NOT: z3.Not,
    Op.IMPLIES: z3.Implies, Op.IFF: lambda a, b: a == b,
    Op.LE: lambda a, b: a <= b, Op.LT: lambda a, b: a < b,
    Op.PLUS: lambda *a: z3.Sum(*a), Op.MINUS: lambda a, b: a - b,
    Op.TIMES: lambda *a: z3.Product(*a),
}
