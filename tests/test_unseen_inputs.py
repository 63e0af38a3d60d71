"""Valid PDDL from competition files that the front end used to reject, each as a small
input of our own."""

from __future__ import annotations

from pathlib import Path

from tampddl.cli import main
from tampddl.frontend import load
from tampddl.lower.up import lower_to_up

STORAGE_LIKE = """(define (domain storage-like)
  (:requirements :typing)
  (:types hoist surface area - object
          crate area - surface)
  (:predicates (on ?c - crate ?s - surface) (in ?a - area))
  (:action put :parameters (?c - crate ?a - area) :precondition (in ?a) :effect (on ?c ?a)))
"""
STORAGE_PROBLEM = """(define (problem storage-1)
  (:domain storage-like)
  (:objects c1 - crate a1 - area)
  (:init (in a1))
  (:goal (on c1 a1)))
"""


def test_a_type_declared_below_object_and_below_another_type(capsys, tmp_path: Path) -> None:
    """IPC 2006 storage: `area - object` on one line, `area - surface` on another; the
    more specific parent wins, as Fast Downward reads it."""
    (tmp_path / "d.pddl").write_text(STORAGE_LIKE)
    (tmp_path / "p.pddl").write_text(STORAGE_PROBLEM)
    assert main(["lint", str(tmp_path / "d.pddl"), str(tmp_path / "p.pddl")]) == 0
    result = load(tmp_path / "d.pddl", [tmp_path / "p.pddl"])
    problem = lower_to_up(result.tasks[0]).problem
    assert problem.user_type("area").father == problem.user_type("surface")
