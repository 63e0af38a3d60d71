"""Action costs set for some pairs only, as in most competition cost domains, solved with
every task planner, and the metric's value printed next to the step count."""

from __future__ import annotations

from pathlib import Path

import pytest

from tampddl.cli import main
from tampddl.frontend import load
from tampddl.lower.up import lower_to_up

DOMAIN = """(define (domain roads)
  (:requirements :typing :action-costs)
  (:types place)
  (:predicates (at ?p - place) (road ?a ?b - place))
  (:functions (dist ?a ?b - place) - number (total-cost) - number)
  (:action drive
    :parameters (?a ?b - place)
    :precondition (and (at ?a) (road ?a ?b))
    :effect (and (not (at ?a)) (at ?b) (increase (total-cost) (dist ?a ?b)))))
"""

ROADS = {("a", "b"): 7, ("b", "c"): 3, ("a", "d"): 1, ("d", "c"): 1}


def problem(distances: dict[tuple[str, str], int]) -> str:
    roads = " ".join(f"(road {a} {b})" for a, b in ROADS)
    values = " ".join(f"(= (dist {a} {b}) {v})" for (a, b), v in distances.items())
    return f"""(define (problem roads-1)
  (:domain roads)
  (:objects a b c d - place)
  (:init (at a) {roads}
         {values}
         (= (total-cost) 0))
  (:goal (at c))
  (:metric minimize (total-cost)))
"""


@pytest.fixture
def roads(tmp_path: Path) -> tuple[Path, Path]:
    (tmp_path / "domain.pddl").write_text(DOMAIN)
    (tmp_path / "problem.pddl").write_text(problem(ROADS))
    return tmp_path / "domain.pddl", tmp_path / "problem.pddl"


@pytest.mark.parametrize("planner", ["tamer", "enhsp", "fast-downward", "fast-downward-opt"])
def test_costs_set_for_some_pairs_only_are_solved(capsys, tmp_path: Path, roads,
                                                  planner: str) -> None:
    """`(dist b a)` is never set: an action whose cost is undefined cannot be taken, and
    the plan's real cost is printed, in the plan file and the summary."""
    plan_file = tmp_path / "plan"
    status = main(["solve", *map(str, roads), "--planner", planner, "--plan-file", str(plan_file)])
    out = capsys.readouterr().out.splitlines()
    assert status == 0, out
    steps = [line[1:-1].split()[1:] for line in out if line.startswith("(")]
    cost = sum(ROADS[tuple(step)] for step in steps)
    assert plan_file.read_text().splitlines()[-2:] == [f"; cost = {cost} (general cost)",
                                                       f"; steps = {len(steps)}"]
    assert f"Plan cost: {cost}" in out and f"Plan length: {len(steps)} step(s)." in out
    if planner == "fast-downward-opt":
        assert cost == 2


def test_only_solving_guards_a_partial_cost_table(tmp_path: Path) -> None:
    """The guard `dist-defined` is added for solving and only to a partial table; plain
    lowering (lint, convert --to up) builds the problem UP's reader builds."""
    every = {(a, b): ROADS.get((a, b), 9) for a in "abcd" for b in "abcd"}
    (tmp_path / "domain.pddl").write_text(DOMAIN)
    for name, table in (("partial", ROADS), ("full", every)):
        (tmp_path / f"{name}.pddl").write_text(problem(table))

    def lowered(name: str, define_costs: bool):
        task = load(tmp_path / "domain.pddl", [tmp_path / f"{name}.pddl"]).tasks[0]
        return lower_to_up(task, define_costs=define_costs).problem

    guarded = lowered("partial", True)
    assert guarded.has_fluent("dist-defined")
    assert "UNDEFINED_INITIAL_NUMERIC" not in guarded.kind.features
    assert not lowered("full", True).has_fluent("dist-defined")
    assert not lowered("partial", False).has_fluent("dist-defined")


COUNTER = """(define (domain counter)
  (:requirements :numeric-fluents)
  (:functions (count))
  (:action bump :parameters () :precondition (< (count) 5) :effect (increase (count) 1)))
"""
COUNT_TO_2 = """(define (problem count-2)
  (:domain counter)
  (:init (= (count) 0))
  (:goal (>= (count) 2)))
"""


def test_a_planner_that_cannot_take_a_problem_says_so_in_one_line(capsys,
                                                                  tmp_path: Path) -> None:
    (tmp_path / "d.pddl").write_text(COUNTER)
    (tmp_path / "p.pddl").write_text(COUNT_TO_2)
    status = main(["solve", str(tmp_path / "d.pddl"), str(tmp_path / "p.pddl"),
                   "--planner", "fast-downward"])
    captured = capsys.readouterr()
    assert status == 2
    (line,) = captured.err.splitlines()
    assert "fast-downward cannot take this problem" in line and "enhsp" in line
    assert "Unsupported problem." in captured.out.splitlines()


LIGHTS = """(define (domain lights)
  (:predicates (on ?l) (light ?l))
  (:action switch :parameters (?l) :precondition (light ?l) :effect (on ?l)))
"""
TWO_LIGHTS = """(define (problem lights-2)
  (:domain lights)
  (:objects l1 l2)
  (:init (light l1) (light l2))
  (:goal (and (on l1) (on l2)))
  (:metric minimize (total-time)))
"""


def test_total_time_in_a_metric_is_pddl_2_1s_built_in(capsys, tmp_path: Path) -> None:
    (tmp_path / "d.pddl").write_text(LIGHTS)
    (tmp_path / "p.pddl").write_text(TWO_LIGHTS)
    files = [str(tmp_path / "d.pddl"), str(tmp_path / "p.pddl")]
    assert main(["lint", *files]) == 0
    capsys.readouterr()
    assert main(["solve", *files, "--planner", "enhsp"]) == 0
    assert "Plan cost: 2" in capsys.readouterr().out.splitlines()
