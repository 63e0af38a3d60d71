"""Valid PDDL from competition files that the front end used to reject, each as a small
input of our own."""

from __future__ import annotations

import resource
import subprocess
import sys
from pathlib import Path

import pytest

from tampddl.cli import main
from tampddl.frontend import load
from tampddl.lower.up import lower_to_up

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "benchmarks"))  # the generator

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


# -- names and types UP cannot hold as written: renamed in the lowering, mapped back ------


def solved_plan(capsys, folder: Path, domain: str, problem: str, *options: str) -> list[str]:
    """Lint is clean, and `solve` prints these plan steps (exit 0)."""
    files = [str(folder / "d.pddl"), str(folder / "p.pddl")]
    (folder / "d.pddl").write_text(domain)
    (folder / "p.pddl").write_text(problem)
    assert main(["lint", *files]) == 0, capsys.readouterr().out
    capsys.readouterr()
    status = main(["solve", *files, "--timeout", "120", *options])
    lines = capsys.readouterr().out.splitlines()
    assert status == 0, lines
    return [line for line in lines if line.startswith("(")]


def lowered(folder: Path):
    result = load(folder / "d.pddl", [folder / "p.pddl"])
    return lower_to_up(result.tasks[0])


COUNTER = """(define (domain counter)
  (:requirements :typing :numeric-fluents)
  (:types number)
  (:predicates (inc ?a ?b - number) (at ?a - number))
  (:functions (steps) - number)
  (:action step :parameters (?a ?b - number)
    :precondition (and (at ?a) (inc ?a ?b))
    :effect (and (at ?b) (not (at ?a)))))
"""
COUNTER_PROBLEM = """(define (problem count-2) (:domain counter)
  (:objects n0 n1 n2 - number)
  (:init (at n0) (inc n0 n1) (inc n1 n2) (= (steps) 0))
  (:goal (at n2)))
"""


def test_a_type_named_number(capsys, tmp_path: Path) -> None:
    """A declared type `number` is an object type (UP: "fluent parameters must have finite
    domains" when it became the reals); a function's value `number` stays numeric."""
    steps = solved_plan(capsys, tmp_path, COUNTER, COUNTER_PROBLEM)
    assert steps == ["(step n0 n1)", "(step n1 n2)"]
    problem = lowered(tmp_path).problem
    assert problem.fluent("inc").signature[0].type == problem.user_type("number")
    assert problem.fluent("steps").type.is_real_type()


UNION = """(define (domain union)
  (:requirements :typing :universal-preconditions)
  (:types a b - c  d - object)
  (:predicates (p ?x - (either a b)) (q ?x - (either a b d)) (r ?y - b))
  (:action go :parameters (?x - (either a b)) :precondition (p ?x) :effect (q ?x))
  (:action mark :parameters (?y - b) :precondition (p ?y) :effect (r ?y)))
"""
UNION_PROBLEM = """(define (problem union-1) (:domain union)
  (:objects x - b w - a)
  (:init (p x) (p w))
  (:goal (and (r x) (forall (?z - (either a b)) (q ?z)))))
"""


def test_either_types_in_signatures_parameters_and_quantifiers(capsys, tmp_path: Path) -> None:
    """`(either a b)`: a signature takes the closest common type (here c; with d, object),
    an action one copy per member, a quantifier one part per member; the plan names `go`."""
    steps = solved_plan(capsys, tmp_path, UNION, UNION_PROBLEM, "--planner", "fast-downward")
    assert sorted(steps) == ["(go w)", "(go x)", "(mark x)"]
    result = lowered(tmp_path)
    problem = result.problem
    assert problem.fluent("p").signature[0].type == problem.user_type("c")
    assert problem.fluent("q").signature[0].type == problem.user_type("object")
    assert sorted(a.name for a in problem.actions) == ["go-a", "go-b", "mark"]
    assert result.up_step("go", ("x",)) == ("go-b", ("x",))
    assert result.task_step("go-a", ("w",)) == ("go", ("w",))


ZENO_LIKE = """(define (domain zeno-like)
  (:requirements :typing)
  (:types aircraft person city)
  (:predicates (at ?x - (either person aircraft) ?c - city) (in ?p - person ?a - aircraft))
  (:action board :parameters (?p - person ?a - aircraft ?c - city)
    :precondition (and (at ?p ?c) (at ?a ?c))
    :effect (and (in ?p ?a) (not (at ?p ?c))))
  (:action fly :parameters (?a - aircraft ?from ?to - city)
    :precondition (at ?a ?from)
    :effect (and (at ?a ?to) (not (at ?a ?from)))))
"""
ZENO_PROBLEM = """(define (problem zeno-1) (:domain zeno-like)
  (:objects plane - aircraft ann - person home away - city)
  (:init (at plane home) (at ann away))
  (:goal (in ann plane)))
"""
ZENO_UNTYPED = """(define (domain zeno-untyped)
  (:requirements :strips)
  (:predicates (at ?x ?c) (in ?p ?a) (aircraft ?x) (person ?x) (city ?x))
  (:action board :parameters (?p ?a ?c)
    :precondition (and (person ?p) (aircraft ?a) (city ?c) (at ?p ?c) (at ?a ?c))
    :effect (and (in ?p ?a) (not (at ?p ?c))))
  (:action fly :parameters (?a ?from ?to)
    :precondition (and (aircraft ?a) (city ?to) (at ?a ?from))
    :effect (and (at ?a ?to) (not (at ?a ?from)))))
"""
ZENO_UNTYPED_PROBLEM = """(define (problem zeno-2) (:domain zeno-untyped)
  (:objects plane ann home away)
  (:init (aircraft plane) (person ann) (city home) (city away) (at plane home) (at ann away))
  (:goal (in ann plane)))
"""


def test_zenotravel_like_domains(capsys, tmp_path: Path) -> None:
    """IPC 2002 Zenotravel's `(at ?x - (either person aircraft) ...)` with `(at ?a ?c)` for
    an aircraft (UP: "The expression 'at(a, c)' is not well-formed"); and the untyped form."""
    expected = ["(fly plane home away)", "(board ann plane away)"]
    fast_downward = ("--planner", "fast-downward")  # Tamer takes no type hierarchy
    assert solved_plan(capsys, tmp_path, ZENO_LIKE, ZENO_PROBLEM, *fast_downward) == expected
    assert solved_plan(capsys, tmp_path, ZENO_UNTYPED, ZENO_UNTYPED_PROBLEM) == expected


TILES = """(define (domain tiles)
  (:requirements :typing)
  (:types tile cart)
  (:predicates (up ?x ?y - tile) (robot-at ?x - tile) (cart-at ?c - cart ?x - tile))
  (:action up :parameters (?from ?to - tile)
    :precondition (and (robot-at ?from) (up ?to ?from))
    :effect (and (robot-at ?to) (not (robot-at ?from))))
  (:action push :parameters (?c - cart ?from ?to - tile)
    :precondition (and (robot-at ?from) (cart-at ?c ?from) (up ?to ?from))
    :effect (and (cart-at ?c ?to) (not (cart-at ?c ?from)))))
"""
TILES_PROBLEM = """(define (problem tiles-1) (:domain tiles)
  (:objects t0 t1 t2 - tile cart - cart)
  (:init (robot-at t0) (cart-at cart t0) (up t1 t0) (up t2 t1))
  (:goal (and (robot-at t2) (cart-at cart t1))))
"""


def test_a_predicate_and_an_action_or_a_type_and_an_object_sharing_a_name(
        capsys, tmp_path: Path) -> None:
    """IPC floortile's predicate and action `up`, tidybot's type and object `cart`: legal
    PDDL. UP needs distinct names, so the predicate and the type are renamed; the plan
    names the action and the object as written."""
    steps = solved_plan(capsys, tmp_path, TILES, TILES_PROBLEM)
    assert steps == ["(push cart t0 t1)", "(up t0 t1)", "(up t1 t2)"]
    problem = lowered(tmp_path).problem
    assert problem.has_action("up") and problem.has_fluent("up-predicate")
    assert problem.has_object("cart") and problem.object("cart").type.name == "cart-type"


def test_an_object_named_like_an_action(capsys, tmp_path: Path) -> None:
    """The object keeps its name and the action is renamed in UP; plans and `validate`
    use the action's own name."""
    problem = TILES_PROBLEM.replace("t0 t1 t2 - tile", "t0 t1 up - tile").replace(
        "t2", "up")
    steps = solved_plan(capsys, tmp_path, TILES, problem)
    assert steps == ["(push cart t0 t1)", "(up t0 t1)", "(up t1 up)"]
    plan = tmp_path / "plan"
    plan.write_text("\n".join(steps) + "\n")
    assert main(["validate", str(tmp_path / "d.pddl"), str(tmp_path / "p.pddl"),
                 str(plan)]) == 0
    assert lowered(tmp_path).origins["up-action"].action == "up"


# -- a type with no objects: legal, and every planner solves around it ------------------

EMPTY_TYPE = """(define (domain empty-type)
  (:requirements :typing :object-fluents)
  (:types item objective)
  (:predicates (done ?i - item) (seen ?o - objective))
  (:functions (aim ?o - objective) - item)
  (:action finish :parameters (?i - item) :effect (done ?i))
  (:action look :parameters (?o - objective ?i - item)
    :precondition (= (aim ?o) ?i) :effect (seen ?o)))
"""
EMPTY_TYPE_PROBLEM = """(define (problem empty-type-1) (:domain empty-type)
  (:objects a - item)
  (:init)
  (:goal (done a)))
"""


@pytest.mark.parametrize("planner", ["tamer", "enhsp", "fast-downward", "tampest"])
def test_a_type_with_no_objects_with_every_planner(capsys, tmp_path: Path,
                                                   planner: str) -> None:
    """No objective: `seen`, `aim` and `look` have no groundings. up_tamer's conversion
    fails on such fluents (KeyError), so they are left out of what Tamer is given."""
    steps = solved_plan(capsys, tmp_path, EMPTY_TYPE, EMPTY_TYPE_PROBLEM, "--planner", planner)
    assert steps == ["(finish a)"]


def test_what_is_over_an_empty_type_is_left_out_only_when_unused(tmp_path: Path) -> None:
    from tampddl.solve.task_planner import without_empty_types

    (tmp_path / "d.pddl").write_text(EMPTY_TYPE)
    (tmp_path / "p.pddl").write_text(EMPTY_TYPE_PROBLEM)
    pruned = without_empty_types(lowered(tmp_path).problem)
    assert [f.name for f in pruned.fluents] == ["done"]
    assert [a.name for a in pruned.actions] == ["finish"]
    (tmp_path / "p.pddl").write_text(EMPTY_TYPE_PROBLEM.replace(
        "(done a)", "(and (done a) (forall (?o - objective) (seen ?o)))"))
    quantified = lowered(tmp_path).problem
    assert without_empty_types(quantified) is quantified  # the goal still mentions `seen`


HOP = """(define (domain hop)
  (:requirements :strips :typing)
  (:types place)
  (:predicates (at ?p - place) (link ?a ?b - place))
  (:action go :parameters (?a ?b - place) :precondition (and (at ?a) (link ?a ?b))
    :effect (and (not (at ?a)) (at ?b))))
"""
HOP_PROBLEM = """(define (problem hop-1) (:domain hop)
  (:objects start end - place)
  (:init (at start) (link start end))
  (:goal (at end)))
"""


@pytest.mark.parametrize("planner", ["enhsp", "tamer", "fast-downward", "tampest"])
def test_objects_named_with_temporal_words(capsys, tmp_path: Path, planner: str) -> None:
    """ENHSP's parser reserves `start` and `end` even in classical problems; it used to
    report this problem unsolvable. The plan names the objects as written."""
    steps = solved_plan(capsys, tmp_path, HOP, HOP_PROBLEM, "--planner", planner)
    assert steps == ["(go start end)"]


def test_a_planner_that_could_not_read_its_input_proves_nothing() -> None:
    import io

    from tampddl.solve.task_planner import rejected_input

    log = io.StringIO("Domain parsed\nline 4:3 no viable alternative at input 'start'\n"
                      "Grammar is violated\nUnsolvable Problem\n")
    assert "no viable alternative at input 'start'" in rejected_input(log)
    assert rejected_input(io.StringIO("Problem Solved\nFound Plan:\n")) == ""
    assert rejected_input(None) == ""


HIERARCHY = """(define (domain hierarchy)
  (:requirements :strips :typing)
  (:types thing - object box - thing)
  (:predicates (done ?t - thing))
  (:action finish :parameters (?t - thing) :effect (done ?t)))
"""
HIERARCHY_PROBLEM = """(define (problem hierarchy-1) (:domain hierarchy)
  (:objects a - box)
  (:init)
  (:goal (done a)))
"""


def test_the_default_planner_gives_way_when_it_cannot_take_the_problem(
        capsys, tmp_path: Path) -> None:
    """Tamer has no type hierarchies: without --planner, the first planner that can takes
    the problem (and says so); asked for by name, Tamer refuses in one line."""
    steps = solved_plan(capsys, tmp_path, HIERARCHY, HIERARCHY_PROBLEM)
    assert steps == ["(finish a)"]
    files = [str(tmp_path / "d.pddl"), str(tmp_path / "p.pddl")]
    assert main(["solve", *files]) == 0
    assert "the default planner, tamer, does not support HIERARCHICAL_TYPING; solving with " \
        "fast-downward instead" in capsys.readouterr().err
    assert main(["solve", *files, "--planner", "tamer"]) == 2
    assert "tamer cannot take this problem" in capsys.readouterr().err


# -- size: an input too large for the memory available is refused, never a traceback -----


def lint_with_memory(limit: int, *files: Path) -> subprocess.CompletedProcess:
    """`tampddl lint` in a child whose address space is limited to `limit` bytes."""
    def limit_memory() -> None:
        resource.setrlimit(resource.RLIMIT_AS, (limit, limit))

    return subprocess.run([sys.executable, "-m", "tampddl", "lint", *map(str, files)],
                          capture_output=True, text=True, preexec_fn=limit_memory, timeout=300)


def test_a_problem_too_large_for_the_memory_is_refused(tmp_path: Path) -> None:
    """A valid 12 MB Blocksworld problem with 1 GB of address space: X003 before reading,
    exit 2; the same problem small enough lints clean under the same limit."""
    from large_problem import DOMAIN, write_problem

    (tmp_path / "d.pddl").write_text(DOMAIN)
    write_problem(tmp_path / "big.pddl", 12)
    run = lint_with_memory(1 << 30, tmp_path / "d.pddl", tmp_path / "big.pddl")
    assert run.returncode == 2, run.stderr
    assert "X003 error: the input is too large for the memory available" in run.stdout
    assert "Traceback" not in run.stdout + run.stderr
    write_problem(tmp_path / "small.pddl", 0.01)
    run = lint_with_memory(1 << 30, tmp_path / "d.pddl", tmp_path / "small.pddl")
    assert run.returncode == 0 and run.stdout.strip() == "no findings", run.stdout + run.stderr
