"""Conditional obstacles: `(when CONDITION OBSTACLE)` inside `:avoid`, through every stage.

The example is examples/carry: a robot picks b1, carries it through the place where b1
stood (its geometry does not move with the robot) and puts it down; carry's `:avoid` leaves
the held box out. An unconditional `:avoid` makes the same problem unsolvable.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from tampddl.check import task as t
from tampddl.frontend import load
from tampddl.syntax import ast

CONDITIONAL = "(when (not (holding ?r ?b)) (?b (box-pose ?b)))"
UNCONDITIONAL = "(?b (box-pose ?b))"


def carry_obstacle(result) -> t.ObstacleSpec:
    (constraint,) = result.tasks[0].actions["carry"].motion if result.tasks else \
        result.domain.actions["carry"].motion
    (spec,) = constraint.obstacles
    return spec


# ------------------------------------------------------------------ syntax and checker


def test_the_condition_reaches_the_task(workspace) -> None:
    result = workspace.copy("carry").load("domain.pddl", "carry.pddl")
    assert [d.code for d in result.diagnostics] == []
    spec = carry_obstacle(result)
    assert [v.name for v in spec.variables] == ["?b"]
    assert isinstance(spec.condition, t.NotF)
    assert isinstance(spec.condition.part, t.PredAtom)
    assert spec.condition.part.predicate.name == "holding"


def test_nested_forms_are_kept_flat_with_their_scopes() -> None:
    inner = ast.Obstacle(None, None, (), None)
    when = ast.obstacle_when("C2", inner, None)
    forall = ast.obstacle_forall(("?x",), when, None)
    outer = ast.obstacle_when("C1", forall, None)
    assert outer.variables == ("?x",)
    assert [(c.formula, c.bound) for c in outer.conditions] == [("C1", 0), ("C2", 1)]


def codes_of(workspace, *edits: tuple[str, str]) -> list[tuple[str, int, int]]:
    ws = workspace.copy("carry")
    for old, new in edits:
        ws.edit("domain.pddl", old, new)
    return [(d.code, d.span.line, d.span.column)
            for d in ws.load("domain.pddl", "carry.pddl").diagnostics]


def test_a_condition_outside_its_forall_is_p009(workspace) -> None:
    found = codes_of(workspace, ("(forall (?b - box)\n", "(when (hand-empty ?b) (forall (?b - box)\n"),
                     ("(?b (box-pose ?b))))))", "(?b (box-pose ?b)))))))"))
    assert found == [("P009", 25, 68)]


@pytest.mark.parametrize("condition, expected", [
    ("(holding ?r ?q)", ("N006", 26, 76)),         # an unbound variable
    ("(holding ?b ?r)", ("T001", 26, 73)),         # arguments of the wrong types
    ("(held ?b)", ("N001", 26, 65)),               # an unknown predicate
    ("(path ?r ?from ?to)", ("P001", 26, 64)),     # no motion constraint inside a condition
])
def test_misuse_inside_a_condition(workspace, condition: str, expected: tuple) -> None:
    assert codes_of(workspace, ("(not (holding ?r ?b))", condition))[:1] == [expected]
