"""PDDL 2.1 durative actions and PDDL 2.2 timed initial literals: read, checked, lowered to UP's
temporal classes as UP 1.3's PDDLReader builds them, converted; `solve` refuses them in one line.

The small files are our own; UP's own temporal test files and examples (in the installed
package, never copied here) check the lowering more broadly against PDDLReader.
"""

from __future__ import annotations

import json
import tempfile
from pathlib import Path

import pytest
import unified_planning
import unified_planning.model as upm
from unified_planning.environment import Environment
from unified_planning.io import PDDLReader, PDDLWriter
from up_equivalence import compare_problems

from tampddl.cli import main
from tampddl.diagnostics import DiagnosticSink
from tampddl.frontend import load
from tampddl.lower.up import LoweringError, lower_to_up
from tampddl.syntax import ast, descent
from tampddl.syntax.parser import parse_text

DOMAIN = """(define (domain shop)
  (:requirements :strips :typing :durative-actions :duration-inequalities
                 :timed-initial-literals :numeric-fluents :conditional-effects
                 :universal-preconditions :negative-preconditions :continuous-effects)
  (:types item)
  (:predicates (open) (free) (sold ?i - item) (wanted ?i - item) (offered ?i - item))
  (:functions (slowness ?i - item) (takings))
  (:durative-action sell
    :parameters (?i - item)
    :duration (and (>= ?duration 2) (<= ?duration (slowness ?i)))
    :condition (and (at start (free)) (over all (open)) (at end (open)))
    :effect (and (at start (not (free))) (at end (free)) (at end (sold ?i))
                 (at end (increase (takings) 5)) (increase (takings) (* #t 2))
                 (forall (?j - item) (when (at end (wanted ?j)) (at end (offered ?j))))))
  (:durative-action tidy
    :parameters ()
    :duration (= ?duration 4)
    :condition (forall (?j - item) (at start (sold ?j)))
    :effect (at end (free)))
  (:action open-shop :parameters () :precondition (not (open)) :effect (open)))
"""

PROBLEM = """(define (problem shop-1) (:domain shop)
  (:objects a b - item)
  (:init (free) (wanted b) (= (slowness a) 3) (= (slowness b) 5) (= (takings) 0)
         (at 1 (open)) (at 20.5 (not (open))))
  (:goal (and (sold a) (sold b)))
  (:metric minimize (total-time)))
"""


def write(folder: Path, domain: str = DOMAIN, problem: str = PROBLEM) -> tuple[Path, Path]:
    (folder / "domain.pddl").write_text(domain, encoding="utf-8")
    (folder / "problem.pddl").write_text(problem, encoding="utf-8")
    return folder / "domain.pddl", folder / "problem.pddl"


def places(domain: Path, problem: Path) -> list[tuple[str, int, int, str]]:
    return [(Path(d.file).stem, d.span.line, d.span.column, d.code)
            for d in load(domain, [problem]).diagnostics]


def lowered(domain: Path, problem: Path) -> upm.Problem:
    result = load(domain, [problem])
    assert not result.has_errors, result.diagnostics
    return lower_to_up(result.tasks[0], Environment()).problem


def lowering_errors(domain: Path, problem: Path) -> list[tuple[int, int, str]]:
    result = load(domain, [problem])
    assert not result.has_errors, result.diagnostics
    with pytest.raises(LoweringError) as error:
        lower_to_up(result.tasks[0])
    return [(d.span.line, d.span.column, d.code) for d in error.value.sink.items]


# ------------------------------------------------------------------ parse, check, lower


def test_lowers_to_what_pddl_reader_builds(tmp_path):
    domain, problem = write(tmp_path)
    ours = lowered(domain, problem)
    assert compare_problems(ours, PDDLReader().parse_problem(str(domain), str(problem))) == []
    sell = ours.action("sell")
    assert isinstance(sell, upm.DurativeAction) and isinstance(ours.action("open-shop"),
                                                               upm.InstantaneousAction)
    assert str(sell.duration) == "[2, slowness(i)]"
    assert set(map(str, sell.conditions)) == {"[start]", "(start, end)", "[end]"}
    assert sorted(map(str, ours.timed_effects)) == ["start + 1", "start + 41/2"]
    assert ours.quality_metrics[0].is_minimize_makespan()
    (change,) = [e for effects in sell.continuous_effects.values() for e in effects]
    assert (str(change.fluent), str(change.value)) == ("takings", "2")


def test_a_fixed_duration_stands_for_duration_in_effects(tmp_path):
    """UP 1.3 has no expression for `?duration`: with `(= ?duration 4)` it is 4."""
    domain, problem = write(tmp_path, DOMAIN.replace(
        ":effect (at end (free)))", ":effect (and (at end (free))\n"
        "                 (at end (increase (takings) (* 2 ?duration)))))"))
    (effect,) = [e for e in lowered(domain, problem).action("tidy").effects[upm.EndTiming()]
                 if e.is_increase()]
    assert str(effect.value) == "(2 * 4)"


def test_duration_in_an_effect_of_an_interval_action_is_l001_for_lint_too(tmp_path, capsys):
    domain, problem = write(tmp_path, DOMAIN.replace(
        "(at end (increase (takings) 5))", "(at end (increase (takings) ?duration))"))
    assert lowering_errors(domain, problem) == [(13, 46, "L001")]
    main(["lint", "--format", "json", str(domain), str(problem)])
    linted = json.loads(capsys.readouterr().out)
    assert [(d["line"], d["column"], d["code"]) for d in linted] == [(13, 46, "L001")]


def test_a_duration_without_upper_bound_is_l001(tmp_path):
    domain, problem = write(tmp_path, DOMAIN.replace(
        "(and (>= ?duration 2) (<= ?duration (slowness ?i)))", "(>= ?duration 2)"))
    assert lowering_errors(domain, problem) == [(10, 15, "L001")]


def test_without_a_lower_bound_a_duration_starts_at_zero(tmp_path):
    domain, problem = write(tmp_path, DOMAIN.replace(
        "(and (>= ?duration 2) (<= ?duration (slowness ?i)))", "(< ?duration 7)"))
    assert str(lowered(domain, problem).action("sell").duration) == "[0, 7)"


# ------------------------------------------------------------------ where times may stand

MISPLACED = {
    "time-tick-at-a-time": ("domain", "(at end (increase (takings) 5))",
                            "(at end (increase (takings) (* #t 5)))", ("domain", 13, 49, "D005")),
    "time-in-a-goal": ("problem", "(:goal (and (sold a) (sold b)))",
                       "(:goal (and (sold a) (at end (sold b))))", ("problem", 5, 24, "D001")),
    "time-inside-a-time": ("domain", "(at end (open)))", "(at end (at end (open))))",
                           ("domain", 11, 65, "D001")),
    "time-in-an-instantaneous-effect": ("domain", ":effect (open)))", ":effect (at end (open))))",
                                        ("domain", 20, 72, "D001")),
    "untimed-condition": ("domain", "(at start (free))", "(free)", ("domain", 11, 21, "D002")),
    "untimed-effect": ("domain", "(at end (sold ?i))", "(sold ?i)", ("domain", 12, 58, "D002")),
    "when-without-times": ("domain", "(when (at end (wanted ?j)) (at end (offered ?j)))",
                           "(when (wanted ?j) (offered ?j))", ("domain", 14, 38, "D002")),
    "fixed-and-bounded": ("domain", "(= ?duration 4)", "(and (= ?duration 4) (<= ?duration 5))",
                          ("domain", 17, 36, "D004")),
    "no-duration": ("domain", ":duration (= ?duration 4)\n", "", ("domain", 15, 21, "D004")),
    "path-in-a-durative-action": ("domain", "(at end (open)))", "(at end (path ?i ?i)))",
                                  ("domain", 11, 65, "U004")),
    "condition-and-effect-at-two-times": (
        "domain", "(when (at end (wanted ?j))", "(when (at start (wanted ?j))",
        ("domain", 14, 44, "U004")),
    "duration-in-an-instantaneous-action": (
        "domain", ":precondition (not (open))", ":precondition (> ?duration 1)",
        ("domain", 20, 54, "N006")),
    "durative-actions-undeclared": ("domain", ":strips :typing :durative-actions",
                                    ":strips :typing", ("domain", 8, 3, "R003")),
}


@pytest.mark.parametrize("file,old,new,expected", MISPLACED.values(), ids=MISPLACED.keys())
def test_each_misplaced_time_is_one_finding_at_its_place(tmp_path, file, old, new, expected):
    texts = {"domain": DOMAIN, "problem": PROBLEM}
    assert old in texts[file]
    texts[file] = texts[file].replace(old, new, 1)
    found = places(*write(tmp_path, texts["domain"], texts["problem"]))
    assert [f for f in found if f[3] == expected[3]] == [expected], found


def test_duration_outside_a_durative_action_says_where_it_is_bound(tmp_path):
    domain, problem = write(tmp_path, DOMAIN.replace(":precondition (not (open))",
                                                     ":precondition (> ?duration 1)"))
    (message,) = [d.message for d in load(domain, [problem]).diagnostics if d.code == "N006"]
    assert "durative action" in message


def test_at_start_over_objects_stays_an_atom(tmp_path):
    """`at` as a predicate over an object named `start` is no time specifier, in either
    parser; a timed literal needs a number."""
    domain = """(define (domain walk) (:requirements :strips)
  (:constants start)
  (:predicates (at ?x ?y) (road ?x ?y))
  (:action go :parameters (?x ?y) :precondition (and (at start ?x) (road ?x ?y))
    :effect (and (not (at start ?x)) (at start ?y))))
"""
    problem = """(define (problem walk-1) (:domain walk) (:objects home park)
  (:init (at start home) (road home park)) (:goal (at start park)))
"""
    domain_path, problem_path = write(tmp_path, domain, problem)
    assert places(domain_path, problem_path) == []
    assert descent.parse(domain, "d") == parse_text(domain, "d", DiagnosticSink())


def test_the_fast_parser_declines_temporal_text():
    assert descent.parse(DOMAIN, "domain.pddl") is None
    assert descent.parse(PROBLEM, "problem.pddl") is None
    (parsed,) = parse_text(DOMAIN, "domain.pddl", DiagnosticSink())
    assert [type(a) for a in parsed.actions] == [ast.DurativeAction, ast.DurativeAction,
                                                 ast.Action]


# ------------------------------------------------------------------ commands


def test_lint_takes_it_clean_and_convert_writes_it(tmp_path, capsys):
    domain, problem = write(tmp_path)
    assert main(["lint", str(domain), str(problem)]) == 0
    assert capsys.readouterr().out == "no findings\n"
    assert main(["convert", "--to", "up", str(domain), str(problem)]) == 0
    out = capsys.readouterr().out
    assert "durative action sell" in out and "timed effects" in out
    assert main(["convert", "--to", "pddl", "-o", str(tmp_path / "plain"), str(domain),
                 str(problem)]) == 0
    written = (tmp_path / "plain" / "domain.pddl").read_text(encoding="utf-8")
    assert ":durative-action sell" in written and "(over all (open))" in written


def test_convert_to_pddlstream_says_it_has_no_durative_actions(tmp_path, capsys):
    domain, problem = write(tmp_path)
    assert main(["convert", "--to", "pddlstream", "-o", str(tmp_path / "ps"), str(domain),
                 str(problem)]) == 2
    assert "domain.pddl:8:21: L002 error: PDDLStream has no durative actions" in \
        capsys.readouterr().err


def test_solve_says_in_one_line_what_the_default_planner_lacks(tmp_path, capsys):
    domain, problem = write(tmp_path)
    assert main(["solve", str(domain), str(problem)]) == 2
    (line,) = capsys.readouterr().err.splitlines()
    assert line.startswith("tampddl: tamer cannot take this problem: it does not support "
                           "FORALL_EFFECTS, UNIVERSAL_CONDITIONS; ")


def test_validate_refuses_a_sequential_plan_file_for_a_temporal_problem(tmp_path, capsys):
    domain, problem = write(tmp_path)
    plan = tmp_path / "plan.txt"
    plan.write_text("(open-shop)\n", encoding="utf-8")
    assert main(["validate", str(domain), str(problem), str(plan)]) == 2
    assert capsys.readouterr().err.splitlines() == [
        f"tampddl: {plan}: a sequential plan file for a temporal problem"]


# ------------------------------------------------------------------ UP's own temporal files

UP_TESTS = Path(unified_planning.__file__).parent / "test"
UP_TEMPORAL = ["matchcellar", "robot_fastener", "visit_precedence", "parking_action_cost"]


@pytest.mark.parametrize("name", UP_TEMPORAL)
def test_ups_temporal_test_files_lower_as_pddl_reader_reads_them(name):
    folder = UP_TESTS / "pddl" / name
    if not (folder / "domain.pddl").is_file():
        pytest.skip(f"UP's test files are not installed ({folder})")
    domain, problem = folder / "domain.pddl", folder / "problem.pddl"
    ours = lowered(domain, problem)
    assert any(isinstance(a, upm.DurativeAction) for a in ours.actions)
    assert compare_problems(ours, PDDLReader().parse_problem(str(domain), str(problem))) == []


def test_ups_temporal_examples_written_as_pddl_lower_as_pddl_reader_reads_them():
    """Every temporal example of UP's test suite that its PDDLWriter writes: read back by
    us and by PDDLReader, the same problem (continuous effects included). Left out: timed
    values of functions (U003), which tampddl does not take."""
    from unified_planning.test.examples import get_example_problems

    compared, folder = [], Path(tempfile.mkdtemp())
    for name, example in sorted(get_example_problems().items()):
        if not example.problem.kind.has_continuous_time() or any(
                not e.fluent.type.is_bool_type()
                for effects in example.problem.timed_effects.values() for e in effects):
            continue
        writer = PDDLWriter(example.problem)
        try:
            domain_text, problem_text = writer.get_domain(), writer.get_problem()
        except Exception:  # the writer's own limits (timed goals, scheduling problems)
            continue
        domain, problem = write(folder, domain_text, problem_text)
        ours = lowered(domain, problem)
        theirs = PDDLReader().parse_problem(str(domain), str(problem))
        assert compare_problems(ours, theirs) == [], name
        compared.append(name)
    assert len(compared) >= 10, compared
