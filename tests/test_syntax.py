"""The grammar and the AST builder: DESIGN's examples parse as written, spans are exact,
names are case-insensitive, and the parser is built once."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from tampddl.diagnostics import DiagnosticSink
from tampddl.format.layout import format_text
from tampddl.syntax import ast
from tampddl.syntax.lark_tree import pddl_parser
from tampddl.syntax.parser import parse_text

PROJECT = Path(__file__).resolve().parents[1]
DESIGN = PROJECT / "docs" / "design.md"
DESIGN_EXAMPLE = PROJECT / "examples" / "design" / "doors-2.pddl"


def parse(text: str) -> tuple[list, list]:
    sink = DiagnosticSink()
    return parse_text(text, "test.pddl", sink), sink.items


def design_blocks(language: str) -> list[str]:
    text = DESIGN.read_text(encoding="utf-8")
    return re.findall(rf"```{language}\n(.*?)```", text, flags=re.S)


def test_design_lisp_blocks_parse_as_written() -> None:
    blocks = design_blocks("lisp")
    assert blocks
    for block in blocks:
        definitions, diagnostics = parse(block)
        assert diagnostics == []
        assert [type(d) for d in definitions] == [ast.Domain, ast.Problem]


def test_shipped_design_example_is_designs_in_the_canonical_layout() -> None:
    """The shipped file is the design's text with only whitespace changed (by `tampddl fmt`),
    so that every shipped example passes `fmt --check`; the manifest is verbatim."""
    lisp, = design_blocks("lisp")
    yaml_block, = design_blocks("yaml")
    assert DESIGN_EXAMPLE.read_text() == format_text(lisp)
    assert (DESIGN_EXAMPLE.parent / "doors-2.yaml").read_text() == yaml_block


def test_design_example_structure() -> None:
    (domain, problem), diagnostics = parse(DESIGN_EXAMPLE.read_text())
    assert diagnostics == []
    move = domain.actions[0]
    assert move.name.key == "move"
    path = move.precondition.parts[1]
    assert isinstance(path, ast.PathAtom)
    assert [a.name.key for a in path.args] == ["?r", "?from", "?to"]
    (obstacle,) = path.obstacles
    assert [v.name.key for v in obstacle.variables] == ["?d"]
    assert isinstance(obstacle.configuration, ast.FunctionTerm)
    assert problem.map.path == "doors-2.yaml"
    assert problem.domain_name.key == "doors"


def test_spans_are_one_based_and_end_exclusive() -> None:
    text = "(define (domain d)\n  (:predicates (on ?x ?y)))"
    (domain,), _ = parse(text)
    name = domain.predicates[0].name
    assert (name.span.line, name.span.column, name.span.end_column) == (2, 17, 19)
    assert text.splitlines()[1][name.span.column - 1:name.span.end_column - 1] == "on"


def test_keywords_are_case_insensitive_and_whole_words() -> None:
    text = """(DEFINE (DOMAIN D) (:Predicates (NOTHING-IS-MOVING) (and-then ?x))
      (:ACTION A :PARAMETERS (?x) :PRECONDITION (AND (NOTHING-IS-MOVING)) :EFFECT (NOT (and-then ?x))))"""
    (domain,), diagnostics = parse(text)
    assert diagnostics == []
    assert [p.name.key for p in domain.predicates] == ["nothing-is-moving", "and-then"]
    assert isinstance(domain.actions[0].effect, ast.DeleteEffect)


def test_typed_lists_group_names_before_each_type() -> None:
    (domain,), _ = parse("(define (domain d) (:types a b - c d e - (either f g) h))")
    grouped = [(t.name.key, t.type.names[0].key if t.type else None) for t in domain.types]
    assert grouped == [("a", "c"), ("b", "c"), ("d", "f"), ("e", "f"), ("h", None)]
    assert domain.types[2].type.either


def test_functions_take_the_type_after_them() -> None:
    (domain,), _ = parse("(define (domain d) (:functions (f ?x) (g) - number (h) - conf (k)))")
    types = [(s.name.key, s.type.names[0].key if s.type else None) for s in domain.functions]
    assert types == [("f", "number"), ("g", "number"), ("h", "conf"), ("k", None)]


def test_numeric_effects_and_metric() -> None:
    text = """(define (problem p) (:domain d) (:init (= (total-cost) 0) (= (fuel t1) 2.5))
      (:goal (and (>= (fuel t1) 1) (not (at t1 l2)))) (:metric minimize (total-cost)))"""
    (problem,), diagnostics = parse(text)
    assert diagnostics == []
    assert [type(i) for i in problem.init] == [ast.InitAssign, ast.InitAssign]
    assert problem.init[1].value.value == 2.5
    assert problem.metric.direction == "minimize"


def test_a_file_may_hold_several_definitions() -> None:
    definitions, _ = parse("(define (domain a)) (define (problem b) (:domain a))")
    assert [d.name.key for d in definitions] == ["a", "b"]


def test_parser_is_built_once() -> None:
    assert pddl_parser() is pddl_parser()


def test_comments_and_crlf_are_ignored() -> None:
    (domain,), diagnostics = parse("; header\r\n(define (domain d) ; note\r\n (:predicates (p)))\r\n")
    assert diagnostics == [] and domain.predicates[0].name.key == "p"
