"""Positions made when asked: the AST's words and tight atoms hold no span object.

A word (name, variable, constant) keeps its line and column; a tight atom `(on b1 b0)`
keeps only its words' spellings and where it opens (`ast.TightAtom`). These tests hold
every position so made against the text itself, and every diagnostic against the one the
same check gives on the AST with each atom in the layout that stores everything
(`ast.SpacedAtom`), on the examples, mutations of them and the shared corpus.
"""

from __future__ import annotations

from dataclasses import fields, is_dataclass
from pathlib import Path

import pytest

from corpus import SKIP_REASON, corpus_pairs, corpus_root
from tampddl.check.checker import check_domain, check_problem
from tampddl.diagnostics import DiagnosticSink, Span
from tampddl.frontend import load
from tampddl.syntax import ast
from tampddl.syntax.parser import parse_text
from test_robustness import mutated_case

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def words_and_atoms(node, found: list) -> list:
    """Every word and atom of an AST, depth first."""
    if isinstance(node, (list, tuple)):
        for part in node:
            words_and_atoms(part, found)
    elif isinstance(node, ast.Word):
        found.append(node)
    elif isinstance(node, ast.Atom):
        found.append(node)
        words_and_atoms((node.predicate, node.args), found)
    elif is_dataclass(node):
        for part in fields(node):
            words_and_atoms(getattr(node, part.name), found)
    return found


def text_at(lines: list[str], span: Span) -> str:
    if span.line == span.end_line:
        return lines[span.line - 1][span.column - 1: span.end_column - 1]
    return "\n".join([lines[span.line - 1][span.column - 1:],
                      *lines[span.line: span.end_line - 1],
                      lines[span.end_line - 1][: span.end_column - 1]])


def assert_positions_match_text(text: str, file: str) -> int:
    """Each word's span covers its text, each atom's its brackets and predicate."""
    lines = text.split("\n")
    found = words_and_atoms(parse_text(text, file, DiagnosticSink()), [])
    for node in found:
        written = text_at(lines, node.span)
        if isinstance(node, ast.Word):
            assert written == node.text, (file, node)
        else:
            assert written[0] == "(" and written[-1] == ")", (file, node.span, written)
            assert written[1:].lstrip().startswith(node.predicate.text), (file, node.span)
    return len(found)


def spaced(node):
    """The same AST with every atom in the layout that stores its names and span."""
    if isinstance(node, tuple) and not isinstance(node, Span):
        return tuple(spaced(part) for part in node)
    if isinstance(node, ast.TightAtom):
        return ast.SpacedAtom(node.predicate, node.args, node.span)
    if is_dataclass(node) and not isinstance(node, type):
        changed = {f.name: spaced(getattr(node, f.name)) for f in fields(node)}
        return type(node)(**changed) if not isinstance(node, ast.SpacedAtom) else node
    return node


def positions(diagnostics) -> list[tuple]:
    return [(d.file, d.code, d.message, d.span, tuple(n.message for n in d.notes))
            for d in diagnostics]


def checked_both_ways(domain_text: str, problem_text: str | None) -> tuple[list, list]:
    """Diagnostics and checked tasks of the parsed files, and the same with spaced atoms
    (which the checker reads by their names, where it reads tight ones by spellings)."""
    results = []
    for layout in (lambda node: node, spaced):
        sink = DiagnosticSink()
        domain = layout(parse_text(domain_text, "domain.pddl", sink)[0])
        tasks = [check_domain(domain, sink)]
        if problem_text is not None:
            for problem in parse_text(problem_text, "problem.pddl", sink):
                if isinstance(problem, ast.Problem):
                    tasks.append(check_problem(tasks[0], layout(problem), sink))
        checked = [(task.actions, task.init, [v.span for v in task.init], task.goal)
                   for task in tasks]
        results.append((positions(sink.sorted()), checked))
    return results[0], results[1]


# ------------------------------------------------------------------ layouts


@pytest.mark.parametrize("written, tight", [
    ("(on b1 b0)", True), ("(handempty)", True), ("(at ?r ?X)", True),
    ("(on\tb1\tb0)", True),  # a tab is one column, as a space is
    ("( on b1 b0)", False), ("(on b1 b0 )", False), ("(on  b1 b0)", False),
    ("(on b1\n   b0)", False), ("(at r (pos r))", False), ("(dist a 5)", False),
])
def test_an_atom_is_tight_only_when_its_layout_gives_every_position(written: str,
                                                                    tight: bool) -> None:
    text = f"(define (problem p) (:domain d) (:init {written}) (:goal (and)))"
    problem = parse_text(text, "p.pddl", DiagnosticSink())
    if not problem:  # `(dist a 5)`: a number is no term of an atom; lark says so
        assert not tight
        return
    (element,) = problem[0].init
    assert isinstance(element, ast.TightAtom) is tight
    as_spaced = ast.SpacedAtom(element.predicate, element.args, element.span)
    assert ast.atom(element.predicate, element.args, element.span) == element
    assert (as_spaced.predicate, as_spaced.args, as_spaced.span) == (
        element.predicate, element.args, element.span)
    assert_positions_match_text(text, "p.pddl")


def test_a_tight_atom_makes_the_names_the_spaced_one_holds() -> None:
    text = "(define (problem p) (:domain d)\n  (:init (On B1 ?x) (clear b0)) (:goal (and)))"
    first, second = parse_text(text, "p.pddl", DiagnosticSink())[0].init
    assert isinstance(first, ast.TightAtom) and isinstance(second, ast.TightAtom)
    assert first.predicate == ast.Name("On", Span(2, 11, 2, 13))
    assert first.predicate.key == "on"
    assert first.args == (ast.Constant(ast.Name("B1", Span(2, 14, 2, 16))),
                          ast.Variable(ast.Name("?x", Span(2, 17, 2, 19))))
    assert first.span == Span(2, 10, 2, 20) and second.span == Span(2, 21, 2, 31)
    assert hash(first) != hash(second) and first != second


def test_a_word_is_located_by_its_line_and_column() -> None:
    name = ast.Name("Robot-1", Span(3, 5, 3, 12))
    assert (name.line, name.column, name.span, name.key) == (3, 5, Span(3, 5, 3, 12),
                                                            "robot-1")
    assert name == ast.Name("Robot-1", Span(3, 5, 3, 12)) != ast.Name("Robot-1",
                                                                       Span(3, 6, 3, 13))
    assert ast.Constant(name) != name and ast.Constant(name).name.span == name.span
    with pytest.raises(ValueError):
        ast.Name("two\nlines", Span(1, 1, 2, 6))


# ------------------------------------------------------------------ the checked task


BLOCKS = """(define (domain blocks) (:requirements :typing) (:types block)
  (:predicates (on ?x ?y - block) (clear ?x - block))
  (:action unstack :parameters (?x ?y - block)
    :precondition (and (on ?x ?y) (clear ?x)) :effect (and (clear ?y) (not (on ?x ?y)))))"""
TOWER = """(define (problem tower) (:domain blocks)
  (:objects a b c - block)
  (:init (on a b) (on  b c) (clear a))
  (:goal (and (on c b) (clear c))))"""


def test_every_use_of_an_object_is_its_declarations_term(tmp_path: Path) -> None:
    (tmp_path / "domain.pddl").write_text(BLOCKS)
    (tmp_path / "tower.pddl").write_text(TOWER)
    result = load(tmp_path / "domain.pddl", [tmp_path / "tower.pddl"])
    assert not result.has_errors
    task = result.tasks[0]
    atoms = [value.target for value in task.init] + list(task.goal.parts)
    args = [arg for atom in atoms for arg in atom.args]
    assert len(args) == 8 and all(arg is task.objects[arg.name].term for arg in args)
    lines = TOWER.split("\n")
    assert [text_at(lines, value.span) for value in task.init] == [
        "(on a b)", "(on  b c)", "(clear a)"]
    assert [text_at(lines, atom.span) for atom in task.goal.parts] == ["(on c b)",
                                                                       "(clear c)"]
    assert [text_at(lines, decl.span) for decl in task.objects.values()] == ["a", "b", "c"]


# ------------------------------------------------------------------ files


def example_pairs() -> list[tuple[str, str | None]]:
    doors, maze = EXAMPLES / "doors", EXAMPLES / "maze"
    return [((doors / "domain.pddl").read_text(), (doors / "doors-1.pddl").read_text()),
            ((maze / "domain.pddl").read_text(), (maze / "problem.pddl").read_text()),
            ((EXAMPLES / "design" / "doors-2.pddl").read_text(), None)]


def test_positions_on_the_examples_and_their_mutations() -> None:
    for domain, problem in example_pairs():
        for text in (domain, problem) if problem else (domain,):
            assert assert_positions_match_text(text, "example.pddl") > 20
        ours, spaced_ones = checked_both_ways(domain, problem)
        assert ours == spaced_ones
    checked, found = 0, 0
    for number in range(120):
        case = mutated_case(number)
        if not isinstance(case.mutated, str) or not case.file.endswith(".pddl"):
            continue
        folder = EXAMPLES / case.example.folder
        domain = (case.mutated if case.file == case.example.domain
                  else (folder / case.example.domain).read_text())
        problems = [case.mutated if name == case.file else (folder / name).read_text()
                    for name in case.example.problems]
        assert_positions_match_text(case.mutated, case.file)
        if parse_text(domain, "domain.pddl", DiagnosticSink()):
            ours, spaced_ones = checked_both_ways(domain, problems[0] if problems else None)
            assert ours == spaced_ones, case.diff()
            checked += 1
            found += bool(ours[0])
    assert checked > 20 and found > checked / 2  # most mutations have findings


@pytest.mark.skipif(corpus_root() is None, reason=SKIP_REASON)
def test_positions_on_the_corpus() -> None:
    """Every word and atom of the corpus files is where the text has it, and every
    diagnostic of every pair is where the fully stored layout puts it."""
    located = 0
    for _id, domain_path, problem_path in corpus_pairs():
        domain, problem = domain_path.read_text(), problem_path.read_text()
        located += assert_positions_match_text(domain, str(domain_path))
        located += assert_positions_match_text(problem, str(problem_path))
        ours, spaced_ones = checked_both_ways(domain, problem)
        assert ours == spaced_ones, _id
    assert located > 200_000
