"""Checks that ``compare_problems`` is silent on equal problems and loud on each kind of change.

Reference problems come from UP 1.3's own ``PDDLReader`` on the shared corpus. PDDLReader is slow
(about 57 s for one pass over the 166 pairs, 3.5 s for the slowest), so the default run checks a
seeded sample within a time budget and the full corpus runs under ``-m slow``.

All parsing happens in UP's global environment: PDDLReader 1.3 builds quality metrics without
passing its environment on, so a reader with a private environment fails on any pair with a
metric. Since the global environment shares (hash-conses) nodes between parses, the mutations
below only replace or remove parts of the mutated problem, never edit shared objects in place.
"""

from __future__ import annotations

import random
import re
import time
from fractions import Fraction
from pathlib import Path
from typing import Any

import pytest
from unified_planning.environment import get_environment
from unified_planning.io import PDDLReader
from unified_planning.model import FNode, Parameter, Problem, Variable
from unified_planning.shortcuts import UserType

from corpus import SKIP_REASON, corpus_pairs, corpus_root
from up_equivalence import Canonicalizer, compare_problems

SAMPLE_SEED = 130  # any fixed value: the sampled order must not change between runs
SELF_CHECK_BUDGET_S = 5.0  # two parses per pair: a handful of pairs; all of them under -m slow
# Small pairs (< 0.1 s to parse) that between them have conditional and forall effects, numeric
# fluents, action costs and an expression metric, and at least two user types each.
MUTATION_PAIRS = (
    "downward-benchmarks/recharging-robots-opt23-adl",
    "ipc2023-dataset/zenotravel",
    "downward-benchmarks/miconic-simpleadl",
)

needs_corpus = pytest.mark.skipif(corpus_root() is None, reason=SKIP_REASON)


def parse(domain: Path, problem: Path) -> Problem:
    return PDDLReader().parse_problem(str(domain), str(problem))


# --------------------------------------------------------------------------- reordering


def _flip(node: FNode) -> FNode:
    """The same tree with the arguments of every And/Or reversed."""
    if not node.args:
        return node
    args = tuple(_flip(a) for a in node.args)
    if node.is_and() or node.is_or():
        args = args[::-1]
    # Rebuild through the node's own payload (fluent, quantified variables, ...): UP has no
    # public "same node, new arguments" constructor.
    return node.environment.expression_manager.create_node(node.node_type, args, node._content.payload)


_ADD_EFFECT = {"is_assignment": "add_effect", "is_increase": "add_increase_effect", "is_decrease": "add_decrease_effect"}


def _readd_effects(action: Any) -> None:
    effects = list(action.effects)
    action.clear_effects()
    for e in reversed(effects):
        method = next(m for test, m in _ADD_EFFECT.items() if getattr(e, test)())
        getattr(action, method)(e.fluent, _flip(e.value), _flip(e.condition), forall=e.forall[::-1])


def reorder(problem: Problem) -> None:
    """Reverse every declaration list and every And/Or in place, through UP's own lists."""
    for items in (problem._user_types, problem._objects, problem._fluents, problem._actions):
        items.reverse()
    for action in problem.actions:
        preconditions = list(action.preconditions)
        action.clear_preconditions()
        for p in reversed(preconditions):
            action.add_precondition(_flip(p))
        _readd_effects(action)
    goals = list(problem.goals)
    problem.clear_goals()
    for g in reversed(goals):
        problem.add_goal(_flip(g))
    # explicit_initial_values is the problem's own dict: reorder it where it lives.
    values = problem.explicit_initial_values
    items = list(values.items())
    values.clear()
    values.update(reversed(items))


def _self_check(pair_id: str, domain: Path, problem: Path) -> list[str]:
    theirs, ours = parse(domain, problem), parse(domain, problem)
    found = [f"{pair_id}: {d}" for d in compare_problems(ours, theirs)]
    reorder(ours)
    return found + [f"{pair_id} (reordered): {d}" for d in compare_problems(ours, theirs)]


# --------------------------------------------------------------------------- self comparison


@needs_corpus
def test_reader_output_equals_itself_on_a_sample() -> None:
    pairs = corpus_pairs()
    random.Random(SAMPLE_SEED).shuffle(pairs)
    deadline, checked, failures = time.monotonic() + SELF_CHECK_BUDGET_S, 0, []
    for pair in pairs:
        if time.monotonic() > deadline:
            break
        failures += _self_check(*pair)
        checked += 1
    assert not failures, f"{len(failures)} differences over {checked} pairs:\n" + "\n".join(failures[:40])


@pytest.mark.slow
@pytest.mark.parametrize(
    "pair",
    corpus_pairs() or [pytest.param(None, marks=pytest.mark.skip(reason=SKIP_REASON))],
    ids=lambda pair: pair[0] if pair else "no-corpus",
)
def test_reader_output_equals_itself(pair: tuple[str, Path, Path]) -> None:
    assert _self_check(*pair) == []


def test_reorder_really_reorders() -> None:
    """Guards the self check: reordering must produce different (but equivalent) FNodes."""
    theirs = PDDLReader().parse_problem_string(DOMAIN, PROBLEM)
    ours = PDDLReader().parse_problem_string(DOMAIN, PROBLEM)
    reorder(ours)
    assert ours.actions[0].preconditions[0] is not theirs.actions[0].preconditions[0]
    assert [f.name for f in ours.fluents] == [f.name for f in reversed(theirs.fluents)]
    assert compare_problems(ours, theirs) == []


# --------------------------------------------------------------------------- mutations of corpus pairs


def _mutation_pairs() -> list[Any]:
    by_id = {pid: (pid, d, p) for pid, d, p in corpus_pairs()}
    found = [by_id[pid] for pid in MUTATION_PAIRS if pid in by_id]
    return found or [pytest.param(None, marks=pytest.mark.skip(reason=SKIP_REASON))]


def _canon(node: FNode) -> str:
    return Canonicalizer().expr(node)


def _drop_initial_value(p: Problem) -> str:
    key = min(p.explicit_initial_values, key=_canon)
    del p.explicit_initial_values[key]  # UP hands out its own dict
    return f"initial value {_canon(key)}:"


def _change_parameter_type(p: Problem) -> str:
    action = next(a for a in p.actions if a.parameters)
    param = action.parameters[0]
    other = next(t for t in p.user_types if t != param.type)
    action._parameters[param.name] = Parameter(param.name, other, p.environment)
    return f"action {action.name}: parameters only in ours: ({param.name} - {other.name}"


def _remove_effect(p: Problem) -> str:
    action = next(a for a in p.actions if a.effects)
    removed = action.effects.pop()  # UP hands out its own list
    return f"action {action.name}: effects only in theirs: {Canonicalizer().effect(removed)}"


def _drop_metrics(p: Problem) -> str:
    p.clear_quality_metrics()
    return "quality metric only in theirs:"


def _drop_goals(p: Problem) -> str:
    p.clear_goals()
    return "goal only in theirs:"


MUTATIONS = {
    "drop-initial-value": _drop_initial_value,
    "change-parameter-type": _change_parameter_type,
    "remove-effect": _remove_effect,
    "drop-metrics": _drop_metrics,
    "drop-goals": _drop_goals,
}


@needs_corpus
@pytest.mark.parametrize("pair", _mutation_pairs(), ids=lambda pair: pair[0] if pair else "no-corpus")
@pytest.mark.parametrize("mutation", sorted(MUTATIONS))
def test_mutation_is_reported(pair: tuple[str, Path, Path], mutation: str) -> None:
    _, domain, problem = pair
    theirs, ours = parse(domain, problem), parse(domain, problem)
    if mutation == "drop-metrics" and not ours.quality_metrics:
        pytest.skip("pair has no metric")
    expected = MUTATIONS[mutation](ours)
    diffs = compare_problems(ours, theirs)
    assert any(d.startswith(expected) for d in diffs), (expected, diffs)
    assert len(diffs) <= 2, diffs  # a parameter change shows as one line out, one line in


def _rename_in_text(text: str, old: str, new: str) -> str:
    # PDDL names may contain '-', which \b would treat as a boundary.
    return re.sub(rf"(?<![\w-]){re.escape(old)}(?![\w-])", new, text, flags=re.IGNORECASE)


@needs_corpus
@pytest.mark.parametrize("pair", _mutation_pairs(), ids=lambda pair: pair[0] if pair else "no-corpus")
def test_renamed_object_is_reported(pair: tuple[str, Path, Path]) -> None:
    """Renamed in the PDDL text, so every reference changes, as a lowering bug would do it."""
    _, domain, problem = pair
    theirs = parse(domain, problem)
    domain_text, problem_text = domain.read_text(), problem.read_text()
    # A problem object (not a domain constant) that is used in the initial state.
    name = next(
        o.name
        for o in sorted(theirs.all_objects, key=lambda o: o.name)
        if not re.search(rf"(?<![\w-]){re.escape(o.name)}(?![\w-])", domain_text, re.IGNORECASE)
    )
    ours = PDDLReader().parse_problem_string(domain_text, _rename_in_text(problem_text, name, "renamed-obj"))
    diffs = compare_problems(ours, theirs)
    assert f"object renamed-obj: only in ours ({theirs.object(name).type.name})" in diffs
    assert f"object {name}: only in theirs ({theirs.object(name).type.name})" in diffs


# --------------------------------------------------------------------------- strictness, inline PDDL

DOMAIN = """(define (domain toy) (:requirements :typing :adl :numeric-fluents)
 (:types room box - object)
 (:predicates (in ?b - box ?r - room) (open ?r - room) (lit ?r - room))
 (:functions (weight ?b - box) (load))
 (:action carry :parameters (?b - box ?from ?to - room)
  :precondition (and (in ?b ?from) (or (open ?to) (lit ?to)) (and (open ?from) (lit ?from))
                     (exists (?x - room) (lit ?x)) (< (load) (- 10 (weight ?b))))
  :effect (and (not (in ?b ?from)) (in ?b ?to) (increase (load) (weight ?b))
               (when (and (lit ?to) (open ?to)) (lit ?from)))))"""
PROBLEM = """(define (problem toy1) (:domain toy) (:objects r1 r2 - room b1 - box)
 (:init (in b1 r1) (open r1) (open r2) (lit r1) (= (weight b1) 2) (= (load) 0))
 (:goal (and (in b1 r2) (lit r2))) (:metric minimize (load)))"""


def _compare_texts(our_domain: str, our_problem: str = PROBLEM) -> list[str]:
    ours = PDDLReader().parse_problem_string(our_domain, our_problem)
    return compare_problems(ours, PDDLReader().parse_problem_string(DOMAIN, PROBLEM))


def test_and_or_argument_order_is_ignored() -> None:
    swapped = DOMAIN.replace("(or (open ?to) (lit ?to))", "(or (lit ?to) (open ?to))").replace(
        "(when (and (lit ?to) (open ?to))", "(when (and (open ?to) (lit ?to))"
    )
    assert swapped != DOMAIN
    assert _compare_texts(swapped) == []


def test_nested_and_is_not_flattened() -> None:
    flat = DOMAIN.replace("(and (open ?from) (lit ?from))", "(open ?from) (lit ?from)")
    assert [d.split(":")[1] for d in _compare_texts(flat)] == [" preconditions only in ours", " preconditions only in theirs"]


def test_order_of_other_operators_matters() -> None:
    assert _compare_texts(DOMAIN.replace("(- 10 (weight ?b))", "(- (weight ?b) 10)")) != []


def test_goal_difference_is_reported() -> None:
    diffs = _compare_texts(DOMAIN, PROBLEM.replace("(lit r2)", "(open r2)"))
    assert diffs == ["goal only in ours: (and (in b1 r2) (open r2))", "goal only in theirs: (and (in b1 r2) (lit r2))"]


def test_constant_kinds_and_variables_are_distinguished() -> None:
    em, c = get_environment().expression_manager, Canonicalizer()
    room = UserType("room", UserType("object"))
    assert c.expr(em.Int(1)) != c.expr(em.Real(Fraction(1)))
    assert c.expr(em.ParameterExp(Parameter("x", room))) != c.expr(em.VariableExp(Variable("x", room)))


def test_explicit_value_equal_to_default_is_no_difference() -> None:
    theirs = PDDLReader().parse_problem_string(DOMAIN, PROBLEM)
    ours = PDDLReader().parse_problem_string(DOMAIN, PROBLEM)
    ours.set_initial_value(ours.fluent("lit")(ours.object("r2")), False)
    assert compare_problems(ours, theirs) == []


def test_missing_default_is_reported() -> None:
    theirs = PDDLReader().parse_problem_string(DOMAIN, PROBLEM)
    ours = PDDLReader().parse_problem_string(DOMAIN, PROBLEM)
    del ours._fluents_defaults[ours.fluent("lit")]  # lit r1 stays true, lit r2 becomes unset
    assert compare_problems(ours, theirs) == [
        "initial value of the 1 groundings of lit without an explicit value (fluent default): ours unset | theirs false"
    ]


def test_compare_leaves_problems_untouched() -> None:
    """UP's initial_values would write every default into explicit_initial_values."""
    problem = PDDLReader().parse_problem_string(DOMAIN, PROBLEM)
    before = dict(problem.explicit_initial_values)
    assert compare_problems(problem, problem) == []
    assert problem.explicit_initial_values == before
