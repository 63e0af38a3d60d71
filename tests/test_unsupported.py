"""PDDL 3 features we do not take: one diagnostic per construct (U001, U002), no cascade;
durative actions and timed initial literals next to them are read.

The inputs are small files of our own, written to tmp_path.
"""

from __future__ import annotations

from pathlib import Path

from tampddl.cli import main
from tampddl.frontend import load

DOMAIN = """(define (domain boxes)
  (:requirements :strips :typing :preferences :action-costs)
  (:types box place)
  (:predicates (at ?b - box ?p - place) (clear ?p - place))
  (:functions (total-cost) - number)
  (:action move :parameters (?b - box ?from ?to - place)
    :precondition (and (at ?b ?from) (preference p-clear (clear ?to)))
    :effect (and (not (at ?b ?from)) (at ?b ?to) (increase (total-cost) 1))))
"""

PROBLEM = """(define (problem boxes-1) (:domain boxes)
  (:objects b1 b2 - box x y z - place)
  (:init (at b1 x) (at b2 y) (= (total-cost) 0))
  (:goal (and (at b1 z)
              (preference g1 (at b2 z))
              (forall (?b - box) (preference g2 (at ?b x)))))
  (:metric minimize (+ (total-cost) (* 5 (is-violated g1)) (is-violated g2))))
"""

TEMPORAL_DOMAIN = """(define (domain shop)
  (:requirements :strips :durative-actions :timed-initial-literals :constraints)
  (:predicates (open) (served) (tidy))
  (:durative-action serve :parameters () :duration (= ?duration 3)
    :condition (at start (open)) :effect (at end (served)))
  (:action clean :parameters () :precondition (open) :effect (tidy))
  (:constraints (always (open))))
"""

TEMPORAL_PROBLEM = """(define (problem shop-1) (:domain shop)
  (:init (open) (at 10 (not (open))) (AT 2.5 (tidy)))
  (:constraints (and (sometime (tidy)) (preference c1 (always (open)))))
  (:goal (served))
  (:metric minimize (total-time)))
"""


def write(folder: Path, **files: str) -> list[Path]:
    paths = []
    for name, text in files.items():
        path = folder / f"{name}.pddl"
        path.write_text(text, encoding="utf-8")
        paths.append(path)
    return paths


def found(domain: Path, *problems: Path) -> list[tuple[str, int, int, str]]:
    result = load(domain, list(problems))
    return [(Path(d.file).stem, d.span.line, d.span.column, d.code) for d in result.diagnostics]


def test_one_diagnostic_per_preference_and_nothing_else(tmp_path):
    domain, problem = write(tmp_path, domain=DOMAIN, problem=PROBLEM)
    assert found(domain, problem) == [
        ("domain", 7, 38, "U001"),   # in a precondition
        ("problem", 5, 15, "U001"),  # in the goal
        ("problem", 6, 34, "U001"),  # under a forall, which goes with it (no R003 for it)
    ]  # the metric's is-violated terms follow from the preferences: not reported


def test_lint_on_preferences_exits_1_without_n001(tmp_path, capsys):
    domain, problem = write(tmp_path, domain=DOMAIN, problem=PROBLEM)
    assert main(["lint", str(domain), str(problem)]) == 1
    out = capsys.readouterr().out
    assert out.count("U001 error: PDDL 3 preferences are not supported") == 3
    assert "N00" not in out and "3 errors, 0 warnings" in out


def test_is_violated_is_reported_once_when_its_file_has_no_preference(tmp_path):
    without = PROBLEM.replace("(preference g1 (at b2 z))", "(at b2 z)").replace(
        "(forall (?b - box) (preference g2 (at ?b x)))", "")
    domain, problem = write(tmp_path, domain=DOMAIN, problem=without)
    assert [f for f in found(domain, problem) if f[0] == "problem"] == [
        ("problem", 7, 42, "U001")]


def test_constraints_next_to_timed_literals_and_durative_actions(tmp_path):
    domain, problem = write(tmp_path, domain=TEMPORAL_DOMAIN, problem=TEMPORAL_PROBLEM)
    assert found(domain, problem) == [
        ("domain", 7, 3, "U002"),
        ("problem", 3, 3, "U002"),
        ("problem", 3, 40, "U001"),  # a preference inside the constraints is one too
    ]  # and the total-time metric of the durative actions is no N002
    task = load(domain, [problem]).tasks[0]
    assert [(v.time.text, v.value.value) for v in task.timed_init] == [("10", False),
                                                                     ("2.5", True)]
    assert task.is_temporal and "serve" in task.actions  # `AT`: keywords ignore case



def test_what_is_left_is_still_checked_at_its_own_position(tmp_path):
    """After a cut, a real error on the same line keeps its column."""
    domain_text = DOMAIN.replace("(preference p-clear (clear ?to)))",
                                 "(preference p-clear (clear ?to)) (clearr ?to))")
    domain, problem = write(tmp_path, domain=domain_text, problem=PROBLEM)
    assert ("domain", 7, 72, "N001") in found(domain, problem)


def test_an_at_predicate_in_init_is_not_a_timed_literal(tmp_path):
    plain = DOMAIN.replace(" (preference p-clear (clear ?to))", "")
    goal = PROBLEM.split("  (:goal")[0] + "  (:goal (at b1 z)))\n"
    domain, problem = write(tmp_path, domain=plain, problem=goal)
    result = load(domain, [problem])
    assert result.diagnostics == [] and len(result.tasks[0].init) == 3
