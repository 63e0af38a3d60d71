"""Structural comparison of two unified-planning problems.

Our parser must lower each corpus pair to the problem UP 1.3's ``PDDLReader`` builds. UP's own
``Problem.__eq__`` is no use for that: it compares FNodes by identity inside one environment and
is sensitive to the order of And/Or arguments. Here everything is turned into canonical strings
that depend only on names, so the two problems may come from different environments, and the
declaration order of types, objects, fluents, actions, preconditions, effects and initial values
does not matter.

Expressions are compared as trees, strictly, except that the arguments of And/Or are sorted:
no flattening of nested And, no simplification, Int 1 differs from Real 1, a parameter differs
from a quantified variable of the same name. Canonical forms:

* fluent application ``(at ?t l1)``; zero-ary fluent ``(total-cost)``
* action parameter ``?t``; quantified or forall-effect variable ``$z``; object ``l1``
* int ``3``; real ``real(5/2)``; booleans ``true``/``false``
* quantifier ``(exists ($z - loc $w - object) body)``
* effect ``forall ($q - loc) when <cond> (lambda $q) := false`` (``+=``/``-=`` for increase and
  decrease); the forall variables are sorted, as UP's ``Effect.__eq__`` treats them as a set.

Names are compared as they are, including parameter names of actions and fluent signatures: a
parser lowering PDDL has the source names at hand and UP's reader keeps them (minus the ``?``),
so a different name is a lowering difference worth reporting.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Callable, Iterable, Mapping
from typing import Any

import unified_planning.model as upm
from unified_planning.model import FNode, OperatorKind
from unified_planning.model.effect import Effect, EffectKind

# Beyond this many lines per section a listing stops helping; the count says how bad it is.
MAX_LINES_PER_SECTION = 10

_OPERATOR_NAMES: dict[OperatorKind, str] = {
    OperatorKind.AND: "and",
    OperatorKind.OR: "or",
    OperatorKind.NOT: "not",
    OperatorKind.IMPLIES: "imply",
    OperatorKind.IFF: "iff",
    OperatorKind.PLUS: "+",
    OperatorKind.MINUS: "-",
    OperatorKind.TIMES: "*",
    OperatorKind.DIV: "/",
    OperatorKind.LE: "<=",
    OperatorKind.LT: "<",
    OperatorKind.EQUALS: "=",
}
_UNORDERED = frozenset({OperatorKind.AND, OperatorKind.OR})

_EFFECT_OPERATORS: dict[EffectKind, str] = {
    EffectKind.ASSIGN: ":=",
    EffectKind.INCREASE: "+=",
    EffectKind.DECREASE: "-=",
    EffectKind.CONTINUOUS_INCREASE: "d/dt +=",
    EffectKind.CONTINUOUS_DECREASE: "d/dt -=",
}


def type_name(t: Any) -> str:
    """A type by name only; fathers are compared once, in the user-types section."""
    return t.name if t.is_user_type() else str(t)


class Canonicalizer:
    """Canonical strings of expressions and effects.

    Memoised per node, because UP shares sub-expressions (hash-consing) and big problems repeat
    the same atoms across many actions.
    """

    def __init__(self) -> None:
        self._memo: dict[FNode, str] = {}

    def expr(self, node: FNode) -> str:
        text = self._memo.get(node)
        if text is None:
            text = self._memo[node] = self._build(node)
        return text

    def _build(self, node: FNode) -> str:
        kind = node.node_type
        if kind == OperatorKind.FLUENT_EXP:
            return self._apply(node.fluent().name, node.args)
        if kind == OperatorKind.PARAM_EXP:
            return "?" + node.parameter().name
        if kind == OperatorKind.VARIABLE_EXP:
            return "$" + node.variable().name
        if kind == OperatorKind.OBJECT_EXP:
            return node.object().name
        if kind == OperatorKind.BOOL_CONSTANT:
            return "true" if node.bool_constant_value() else "false"
        if kind == OperatorKind.INT_CONSTANT:
            return str(node.int_constant_value())
        if kind == OperatorKind.REAL_CONSTANT:
            return f"real({node.real_constant_value()})"
        if kind in (OperatorKind.EXISTS, OperatorKind.FORALL):
            variables = " ".join(self.variable(v) for v in node.variables())
            return f"({kind.name.lower()} ({variables}) {self.expr(node.arg(0))})"
        if kind == OperatorKind.TIMING_EXP:
            return f"(timing {node.timing()})"
        if kind == OperatorKind.DOT:
            return f"(dot {node.agent()} {self.expr(node.arg(0))})"
        return self._apply(_OPERATOR_NAMES.get(kind, kind.name.lower()), node.args, kind in _UNORDERED)

    def _apply(self, head: str, args: Iterable[FNode], unordered: bool = False) -> str:
        parts = [self.expr(a) for a in args]
        if unordered:
            parts.sort()
        return "(" + " ".join([head, *parts]) + ")"

    @staticmethod
    def variable(v: Any) -> str:
        return f"${v.name} - {type_name(v.type)}"

    def effect(self, e: Effect) -> str:
        parts: list[str] = []
        if e.is_forall():
            parts.append("forall (" + " ".join(sorted(self.variable(v) for v in e.forall)) + ")")
        if not e.condition.is_true():
            parts.append("when " + self.expr(e.condition))
        parts.append(f"{self.expr(e.fluent)} {_EFFECT_OPERATORS[e.kind]} {self.expr(e.value)}")
        return " ".join(parts)


# --------------------------------------------------------------------------- diff helpers


def _capped(lines: list[str]) -> list[str]:
    if len(lines) <= MAX_LINES_PER_SECTION:
        return lines
    hidden = len(lines) - MAX_LINES_PER_SECTION
    return lines[:MAX_LINES_PER_SECTION] + [f"... and {hidden} more like the above"]


def diff_maps(label: str, ours: Mapping[str, str], theirs: Mapping[str, str]) -> list[str]:
    """Differences between two name-keyed maps of canonical strings."""
    lines = [f"{label} {k}: only in ours ({ours[k]})" for k in sorted(ours.keys() - theirs.keys())]
    lines += [f"{label} {k}: only in theirs ({theirs[k]})" for k in sorted(theirs.keys() - ours.keys())]
    lines += [
        f"{label} {k}: ours {ours[k]} | theirs {theirs[k]}"
        for k in sorted(ours.keys() & theirs.keys())
        if ours[k] != theirs[k]
    ]
    return _capped(lines)


def diff_multisets(label: str, ours: Iterable[str], theirs: Iterable[str]) -> list[str]:
    """Differences between two bags of canonical strings (duplicates count: UP keeps them)."""
    o, t = Counter(ours), Counter(theirs)
    lines = [f"{label} only in ours: {s}" + _times(n) for s, n in sorted((o - t).items())]
    lines += [f"{label} only in theirs: {s}" + _times(n) for s, n in sorted((t - o).items())]
    return _capped(lines)


def _times(n: int) -> str:
    return "" if n == 1 else f" (x{n})"


# --------------------------------------------------------------------------- declarations


def _user_types(p: upm.Problem) -> dict[str, str]:
    return {t.name: (t.father.name if t.father is not None else "(no father)") for t in p.user_types}


def _objects(p: upm.Problem) -> dict[str, str]:
    return {o.name: type_name(o.type) for o in p.all_objects}


def _signature(params: Iterable[Any]) -> str:
    return "(" + ", ".join(f"{x.name} - {type_name(x.type)}" for x in params) + ")"


def _fluents(p: upm.Problem) -> dict[str, str]:
    return {f.name: f"{type_name(f.type)} {f.name}{_signature(f.signature)}" for f in p.fluents}


# --------------------------------------------------------------------------- actions


def _transitions(p: upm.Problem) -> dict[str, Any]:
    """Actions, plus processes and events where the problem has them."""
    found = list(p.actions) + list(getattr(p, "processes", [])) + list(getattr(p, "events", []))
    return {t.name: t for t in found}


def _duration(d: Any, c: Canonicalizer) -> str:
    left = "(" if d.is_left_open() else "["
    right = ")" if d.is_right_open() else "]"
    return f"{left}{c.expr(d.lower)}, {c.expr(d.upper)}{right}"


def _transition_parts(t: Any, c: Canonicalizer) -> dict[str, list[str]]:
    """Each part of a transition as a bag of canonical strings (parameters: one ordered string)."""
    parts = {"parameters": [_signature(t.parameters)]}
    if isinstance(t, upm.DurativeAction):
        parts["duration"] = [_duration(t.duration, c)]
        parts["conditions"] = [f"{i} {c.expr(x)}" for i, xs in t.conditions.items() for x in xs]
        parts["effects"] = [f"at {tm}: {c.effect(e)}" for tm, es in t.effects.items() for e in es]
        parts["continuous effects"] = [f"over {i}: {c.effect(e)}"
                                       for i, es in t.continuous_effects.items() for e in es]
        return parts
    parts["preconditions"] = [c.expr(x) for x in getattr(t, "preconditions", [])]
    parts["effects"] = [c.effect(e) for e in getattr(t, "effects", [])]
    if getattr(t, "observed_fluents", None):  # sensing actions of contingent problems
        parts["observed"] = [c.expr(x) for x in t.observed_fluents]
    return parts


def _compare_transitions(ours: upm.Problem, theirs: upm.Problem, c: Canonicalizer) -> list[str]:
    o, t = _transitions(ours), _transitions(theirs)
    # Presence and kind (InstantaneousAction, DurativeAction, ...) first, then the common ones.
    kinds = [{name: type(x).__name__ for name, x in ts.items()} for ts in (o, t)]
    lines = diff_maps("action", *kinds)
    for name in sorted(o.keys() & t.keys()):
        po, pt = _transition_parts(o[name], c), _transition_parts(t[name], c)
        for part in sorted(po.keys() | pt.keys()):
            lines += diff_multisets(f"action {name}: {part}", po.get(part, []), pt.get(part, []))
    return lines


# --------------------------------------------------------------------------- initial state


class _InitialState:
    """The initial state as ``problem.initial_values`` defines it, without calling it.

    ``initial_values`` enumerates every grounding of every fluent (1.4M for one corpus pair) and,
    in UP 1.3, writes the defaults into the problem's explicit values as a side effect. A value is
    the explicit one, else the fluent's default (for groundings over this problem's objects),
    else unset; so it is enough to look at the explicit entries of both problems and, where
    defaults differ, to count the groundings that neither problem sets explicitly.
    """

    def __init__(self, p: upm.Problem, c: Canonicalizer) -> None:
        self.values: dict[str, str] = {}
        self.atoms: dict[str, tuple[str, tuple[str, ...]]] = {}  # key -> (fluent, argument names)
        for f_exp, value in p.explicit_initial_values.items():
            key = c.expr(f_exp)
            self.values[key] = c.expr(value)
            self.atoms[key] = (f_exp.fluent().name, tuple(c.expr(a) for a in f_exp.args))
        self.defaults = {f.name: c.expr(v) for f, v in p.fluents_defaults.items()}
        self._objects = {o.name for o in p.all_objects}
        self._problem = p
        self._domain_sizes: dict[Any, int] = {}

    def value(self, key: str, atom: tuple[str, tuple[str, ...]]) -> str | None:
        if key in self.values:
            return self.values[key]
        fluent, args = atom
        # A grounding over objects this problem lacks is not in its initial_values at all.
        return self.defaults.get(fluent) if self._objects.issuperset(args) else None

    def groundings(self, fluent_name: str) -> int:
        if not self._problem.has_fluent(fluent_name):
            return 0
        count = 1
        for param in self._problem.fluent(fluent_name).signature:
            count *= self._domain_size(param.type)
        return count

    def _domain_size(self, t: Any) -> int:
        if t not in self._domain_sizes:
            self._domain_sizes[t] = len(list(self._problem.objects(t))) if t.is_user_type() else 0
        return self._domain_sizes[t]


def _compare_initial_values(ours: upm.Problem, theirs: upm.Problem, c: Canonicalizer) -> list[str]:
    o, t = _InitialState(ours, c), _InitialState(theirs, c)
    atoms = {**t.atoms, **o.atoms}
    lines = []
    for key in sorted(atoms):
        vo, vt = o.value(key, atoms[key]), t.value(key, atoms[key])
        if vo != vt:
            lines.append(f"initial value {key}: ours {vo or 'unset'} | theirs {vt or 'unset'}")
    lines = _capped(lines)
    covered = Counter(fluent for fluent, _ in atoms.values())
    for name in sorted(o.defaults.keys() | t.defaults.keys()):
        do, dt = o.defaults.get(name), t.defaults.get(name)
        uncovered = max(o.groundings(name), t.groundings(name)) - covered[name]
        if do != dt and uncovered > 0:
            lines.append(
                f"initial value of the {uncovered} groundings of {name} without an explicit "
                f"value (fluent default): ours {do or 'unset'} | theirs {dt or 'unset'}"
            )
    return lines


# --------------------------------------------------------------------------- goals, metrics


def _compare_goals(ours: upm.Problem, theirs: upm.Problem, c: Canonicalizer) -> list[str]:
    def timed_goals(p: upm.Problem) -> list[str]:
        return [f"{i} {c.expr(g)}" for i, gs in p.timed_goals.items() for g in gs]

    def timed_effects(p: upm.Problem) -> list[str]:
        return [f"at {tm}: {c.effect(e)}" for tm, es in p.timed_effects.items() for e in es]

    return (
        diff_multisets("goal", map(c.expr, ours.goals), map(c.expr, theirs.goals))
        + diff_multisets("timed goal", timed_goals(ours), timed_goals(theirs))
        + diff_multisets("timed effect", timed_effects(ours), timed_effects(theirs))
        + diff_multisets(
            "trajectory constraint",
            map(c.expr, ours.trajectory_constraints),
            map(c.expr, theirs.trajectory_constraints),
        )
    )


def _metric_header(m: Any, c: Canonicalizer) -> str:
    if m.is_minimize_action_costs():
        default = "unset" if m.default is None else c.expr(m.default)
        return f"minimize action costs (default {default})"
    if m.is_minimize_expression_on_final_state():
        return f"minimize {c.expr(m.expression)}"
    if m.is_maximize_expression_on_final_state():
        return f"maximize {c.expr(m.expression)}"
    if m.is_minimize_makespan():
        return "minimize makespan"
    if m.is_minimize_sequential_plan_length():
        return "minimize sequential plan length"
    if m.is_oversubscription() or m.is_temporal_oversubscription():
        gains = sorted(f"{_goal_key(g, c)}: {v}" for g, v in m.goals.items())
        return f"{type(m).__name__} {{{', '.join(gains)}}}"
    return repr(m)  # metric kinds the PDDL reader never builds


def _goal_key(goal: Any, c: Canonicalizer) -> str:
    if isinstance(goal, FNode):
        return c.expr(goal)
    timing, expr = goal  # temporal oversubscription keys are (interval, goal)
    return f"{timing} {c.expr(expr)}"


def _action_costs(p: upm.Problem, c: Canonicalizer) -> dict[str, str]:
    """Effective cost of each action (the default where none is given), per action-cost metric.

    Compared per action rather than as one string so that a domain with hundreds of actions gives
    a readable report, and an explicit cost equal to the default is no difference. Looked up by
    action name: the metric is keyed by Action objects, whose hash changes if an action is edited.
    """
    costs: dict[str, str] = {}
    for i, m in enumerate(x for x in p.quality_metrics if x.is_minimize_action_costs()):
        by_name = {a.name: cost for a, cost in m.costs.items()}
        suffix = f" (metric {i})" if i else ""
        for a in p.actions:
            cost = by_name.get(a.name, m.default)
            costs[a.name + suffix] = "unset" if cost is None else c.expr(cost)
    return costs


def _compare_metrics(ours: upm.Problem, theirs: upm.Problem, c: Canonicalizer) -> list[str]:
    headers = [[_metric_header(m, c) for m in p.quality_metrics] for p in (ours, theirs)]
    lines = diff_multisets("quality metric", *headers)
    costs = _action_costs(ours, c), _action_costs(theirs, c)
    if all(costs):  # when only one side has action costs, the header line above says it all
        lines += diff_maps("cost of action", *costs)
    return lines


# --------------------------------------------------------------------------- entry point


def _compare_declarations(ours: upm.Problem, theirs: upm.Problem, c: Canonicalizer) -> list[str]:
    lines = [] if ours.name == theirs.name else [f"problem name: ours {ours.name} | theirs {theirs.name}"]
    lines += diff_maps("user type", _user_types(ours), _user_types(theirs))
    lines += diff_maps("object", _objects(ours), _objects(theirs))
    return lines + diff_maps("fluent", _fluents(ours), _fluents(theirs))


_SECTIONS: tuple[Callable[[upm.Problem, upm.Problem, Canonicalizer], list[str]], ...] = (
    _compare_declarations,
    _compare_transitions,
    _compare_initial_values,
    _compare_goals,
    _compare_metrics,
)


def compare_problems(ours: upm.Problem, theirs: upm.Problem) -> list[str]:
    """Human-readable differences between two UP problems; empty when they are equivalent.

    Does not modify either problem (in particular it never calls ``initial_values``).
    """
    canon = Canonicalizer()
    return [line for section in _SECTIONS for line in section(ours, theirs, canon)]
