"""The fast parser (`tampddl/syntax/descent.py`) against the lark grammar, the reference.

`parse_text` must give exactly what the lark path gives (the bracket check, the cut of
unsupported forms, lark, the tree-to-AST builder): the same AST with the same spans and the
same diagnostics, on the competition corpus, the examples, seeded mutations of the examples
and inputs chosen at the edges of the tokenizer. Where the fast path declines a text, lark
reads it; the tests also show that it does not decline valid files. Every other test input
can be cross-checked with `pytest --check-fast-parser` (tests/conftest.py).
"""

from __future__ import annotations

from pathlib import Path

import pytest

from corpus import SKIP_REASON, corpus_pairs
from tampddl.diagnostics import DiagnosticSink
from tampddl.syntax import descent
from tampddl.syntax.parser import check_parentheses, parse_text, parse_with_lark
from tampddl.syntax.unsupported import cut_unsupported
from test_robustness import mutated_case

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
FILE = "test.pddl"


def reference(text: str) -> tuple[list, list]:
    """What the lark path alone gives: definitions and diagnostics."""
    sink = DiagnosticSink()
    if not check_parentheses(text, FILE, sink):
        return [], sink.items
    return parse_with_lark(cut_unsupported(text, FILE, sink), FILE, sink), sink.items


def fast(text: str) -> tuple[list, list]:
    sink = DiagnosticSink()
    return parse_text(text, FILE, sink), sink.items


def assert_same(text: str) -> None:
    ours, expected = fast(text), reference(text)
    assert ours[1] == expected[1]
    assert ours[0] == expected[0]


DOMAIN = """(define (domain d) (:requirements :typing :adl)
  (:types a b - object c)
  (:predicates (p ?x - a) (q ?x ?y))
  (:action act :parameters (?x - a ?y)
    :precondition (and (p ?x) (not (q ?x ?y)))
    :effect (and (q ?x ?y) (not (p ?x)))))"""

# Edges of the tokenizer and of the grammar: each parses, or fails, exactly as with lark.
EDGES = {
    "domain": DOMAIN,
    "upper-case keywords": DOMAIN.upper(),
    "glued type marker": DOMAIN.replace("b - object", "b -object"),
    "glued variables": DOMAIN.replace("(q ?x ?y))\n", "(q ?x?y))\n"),
    "stray marker": DOMAIN.replace("(:types a", "(:types - a"),
    "comment glued to a name": DOMAIN.replace("c)", "c;note\n)"),
    "keyword as a name": DOMAIN.replace("(p ?x - a) ", "(p ?x - a) (and) (not ?x) "),
    "atom named like a keyword": DOMAIN.replace("(not (p ?x))", "(not (and))"),
    "avoid in a delete effect": DOMAIN.replace("(not (p ?x))", "(not (p ?x :avoid))"),
    "path with obstacles": DOMAIN.replace(
        "(p ?x)", "(path ?x ?y ?y :avoid (?x ?y) (forall (?z - a) (?z (f ?z))))", 1),
    "path with conditional obstacles": DOMAIN.replace(
        "(p ?x)", "(path ?x ?y ?y :avoid (when (p ?x) (?x ?y)) (forall (?z - a) (when "
        "(not (q ?z ?x)) (forall (?w - a) (when (q ?z ?w) (?w (f ?z)))))))", 1),
    "path with carried movables": DOMAIN.replace(
        "(p ?x)", "(path ?x ?y ?y :carry (?x b1 (f ?y)) :avoid (?x ?y))", 1),
    "path carrying, no obstacles": DOMAIN.replace("(p ?x)", "(path ?x ?y ?y :CARRY ())", 1),
    "carry after avoid": DOMAIN.replace("(p ?x)", "(path ?x ?y :avoid (?x ?y) :carry (?x))", 1),
    "carry without brackets": DOMAIN.replace("(p ?x)", "(path ?x ?y :carry ?x)", 1),
    "empty precondition": DOMAIN.replace("(and (p ?x) (not (q ?x ?y)))", "()"),
    "empty form inside and": DOMAIN.replace("(and (p ?x)", "(and () (p ?x)"),
    "either": DOMAIN.replace("?y)", "?y - (either a c))", 1),
    "empty either": DOMAIN.replace("?y)", "?y - (either))", 1),
    "numbers": """(define (problem p) (:domain d) (:objects x - a)
      (:init (= (f x) -1.5e3) (= g 2) (not (p x)) (p x))
      (:goal (and (> (+ (f x) g 1) (- 2)) (= x x) (<= (* 2 (f x)) (/ g 3))))
      (:metric minimize (- (total-cost) 1)))""",
    "minus glued to a number": "(define (problem p) (:domain d) (:goal (> (-1 2) 0)))",
    "number as a term": "(define (problem p) (:domain d) (:init (p 1)))",
    "numeric effects": DOMAIN.replace("(not (p ?x))", "(increase (total-cost) 1) "
                                      "(decrease fuel (f ?x)) (scale-up (g) 2)"),
    "conditional effects": DOMAIN.replace(
        "(not (p ?x))", "(forall (?z) (when (or (p ?z) (imply (p ?z) (q ?z ?z))) (p ?z)))"),
    "quantified goal": "(define (problem p) (:domain d) "
                       "(:goal (exists (?x - a) (forall (?y) (q ?x ?y)))))",
    "functions": "(define (domain d) (:functions (f ?x) (g) - number (h) -object (k)))",
    "function type first": "(define (domain d) (:functions - number (f)))",
    "derived": "(define (domain d) (:predicates (p ?x)) (:derived (r ?x) (p ?x)))",
    "map": '(define (problem p) (:domain d) (:map "maps/a;b.yaml"))',
    "unterminated string": '(define (problem p) (:domain d) (:map "a.yaml))',
    "two definitions": "(define (domain a)) (define (problem b) (:domain a) (:goal ()))",
    "crlf and tabs": DOMAIN.replace("\n", "\r\n").replace("  ", "\t"),
    "vertical tab": DOMAIN.replace("(:types", "\v(:types"),
    "no-break space": DOMAIN.replace("(:types a", "(:types\xa0a"),
    "kelvin sign": DOMAIN.replace(":action", ":\u212aaction"),
    "unknown section": DOMAIN.replace(":types", ":kinds"),
    "unbalanced": DOMAIN[:-1],
    "garbage after": DOMAIN + " x",
    "only a comment": "; nothing here\n",
    "empty": "",
    "durative action": DOMAIN.replace("(:action act", "(:durative-action x) (:action act"),
    "preference": "(define (problem p) (:domain d) (:goal (and (preference g (p x)) (p x))))",
    "deep nesting 90": f"(define (problem p) (:domain d) (:goal {'(not ' * 90}(p){')' * 90}))",
    "deep nesting 140": f"(define (problem p) (:domain d) (:goal {'(not ' * 140}(p){')' * 140}))",
}


@pytest.mark.parametrize("text", EDGES.values(), ids=EDGES.keys())
def test_edges_parse_as_with_lark(text: str) -> None:
    assert_same(text)


def test_valid_inputs_take_the_fast_path() -> None:
    """Without this the comparisons above could all be lark against lark."""
    for name in ("domain", "upper-case keywords", "glued type marker", "numbers", "map",
                 "path with obstacles",
                 "path with conditional obstacles", "path with carried movables",
                 "path carrying, no obstacles", "crlf and tabs", "deep nesting 90"):
        assert descent.parse(EDGES[name], FILE) is not None, name
    for name in ("glued variables", "stray marker", "minus glued to a number",
                 "vertical tab", "deep nesting 140"):
        assert descent.parse(EDGES[name], FILE) is None, name


def example_files() -> list[Path]:
    return sorted(EXAMPLES.rglob("*.pddl"))


@pytest.mark.parametrize("path", example_files(), ids=lambda p: f"{p.parent.name}/{p.name}")
def test_examples_parse_as_with_lark(path: Path) -> None:
    """The fast path reads every example but the temporal ones, which it leaves to lark
    (durative actions and timed initial literals: tests/test_temporal.py)."""
    text = path.read_text(encoding="utf-8")
    parsed = descent.parse(text, FILE)
    assert parsed is not None or path.parent.name == "timed"
    if parsed is not None:
        assert_same(text)


def test_a_small_window_of_tokens_reads_the_same(monkeypatch) -> None:
    """Tokens are read a window at a time: with a window of 32 tokens, each example reads
    as with lark, and the fast path still reads those whose list elements fit in it."""
    monkeypatch.setattr(descent, "WINDOW", 32)
    read = 0
    for path in example_files():
        text = path.read_text(encoding="utf-8")
        assert_same(text)
        read += descent.parse(text, FILE) is not None
    assert read >= 3


def test_mutated_examples_parse_as_with_lark() -> None:
    """Broken and almost-valid files: same AST and same diagnostics, or lark decides."""
    compared = 0
    for number in range(800):
        mutation = mutated_case(number)
        if mutation.file.endswith(".pddl"):
            assert_same(mutation.mutated)
            compared += 1
    assert compared > 300


@pytest.mark.skipif(not corpus_pairs(), reason=SKIP_REASON)
@pytest.mark.parametrize("pair", corpus_pairs(), ids=lambda pair: pair[0])
def test_corpus_parses_as_with_lark(pair) -> None:
    for path in pair[1:]:
        text = path.read_text(encoding="utf-8-sig")
        sink = DiagnosticSink()
        cut = cut_unsupported(text, FILE, sink) if check_parentheses(text, FILE, sink) else text
        assert descent.parse(cut, FILE) is not None, path
        assert_same(text)
