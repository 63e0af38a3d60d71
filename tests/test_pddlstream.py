"""`convert --to pddlstream` and `solve --planner pddlstream`, with the real PDDLStream when it
is built (PDDLSTREAM_HOME, or the default folder of `make pddlstream`; otherwise the tests
that run it skip), real OMPL and real files."""

from __future__ import annotations

import os
import py_compile
import subprocess
import sys
import time
from pathlib import Path

import pytest

from tampddl.cli import main
from tampddl.solve.pddlstream_run import missing_pddlstream
from test_solve import EXAMPLES, processes_in_group, walled_in_goal

DOORS = EXAMPLES / "doors"
MISSING = missing_pddlstream()
needs_pddlstream = pytest.mark.skipif(MISSING is not None, reason=str(MISSING))
INSTANCES = {"doors-1": (DOORS / "domain.pddl", DOORS / "doors-1.pddl"),
             "doors-2": (DOORS / "domain.pddl", DOORS / "doors-2.pddl"),
             "doors-4": (DOORS / "domain.pddl", DOORS / "doors-4.pddl"),
             "maze": (EXAMPLES / "maze" / "domain.pddl", EXAMPLES / "maze" / "problem.pddl"),
             "carry": (EXAMPLES / "carry" / "domain.pddl", EXAMPLES / "carry" / "carry.pddl")}


def convert(domain: Path, problem: Path, folder: Path, *options: str) -> int:
    return main(["convert", str(domain), str(problem), "--to", "pddlstream", "-o", str(folder),
                 *options])


def run_problem(folder: Path, *options: str) -> subprocess.CompletedProcess:
    """problem.py as a user runs it: its own process, started from another folder."""
    return subprocess.run([sys.executable, str(folder / "problem.py"), *options],
                          cwd=folder.parent, capture_output=True, text=True, timeout=300,
                          env={**os.environ, "PYTHONHASHSEED": "0"})


def test_the_folder_is_pddlstreams_dialect_and_self_contained(tmp_path: Path, capsys) -> None:
    folder = tmp_path / "ps"
    assert convert(*INSTANCES["doors-2"], folder) == 0
    names = sorted(p.name for p in folder.iterdir())
    assert names == ["domain.pddl", "map.png", "map.yaml", "problem.py", "stream.pddl"]
    domain = (folder / "domain.pddl").read_text()
    assert ":types" not in domain and domain == domain.lower()
    assert "(door-pose ?a0 ?a1)" in domain  # the object fluent as a predicate
    assert "(not (blocked-move-1 ?t1))" in domain  # the derived encoding
    stream = (folder / "stream.pddl").read_text()
    assert "(:stream motion-move-1" in stream and "(:stream cfree-move-1-1" in stream
    py_compile.compile(str(folder / "problem.py"), doraise=True)
    assert "image: map.png" in (folder / "map.yaml").read_text()


def test_the_fluent_encoding_reads_the_obstacles_as_fluents(tmp_path: Path) -> None:
    folder = tmp_path / "ps"
    assert convert(*INSTANCES["maze"], folder, "--encoding", "fluent") == 0
    stream = (folder / "stream.pddl").read_text()
    assert ":fluents (door-pose)" in stream and ":fluents (pose door-pose)" in stream
    assert "blocked" not in (folder / "domain.pddl").read_text()


def test_nothing_is_replaced_without_force(tmp_path: Path, capsys) -> None:
    folder = tmp_path / "ps"
    folder.mkdir()
    (folder / "problem.py").write_text("mine\n")
    assert convert(*INSTANCES["doors-1"], folder) == 2
    assert (folder / "problem.py").read_text() == "mine\n"
    assert "pass --force" in capsys.readouterr().err
    assert convert(*INSTANCES["doors-1"], folder, "--force") == 0
    assert (folder / "problem.py").read_text() != "mine\n"
    assert main(["convert", *map(str, INSTANCES["doors-1"]), "--to", "pddlstream"]) == 2


def test_numbers_pddlstream_cannot_take_are_diagnosed(tmp_path: Path, capsys) -> None:
    domain = tmp_path / "domain.pddl"
    text = (DOORS / "domain.pddl").read_text().replace(
        "(visited ?to)))", "(visited ?to) (increase (odometer ?r) 1)))").replace(
        "(button ?d - door) - robot-conf)", "(button ?d - door) - robot-conf\n"
        "              (odometer ?r - robot) - number)")
    domain.write_text(text)
    for name in ("doors-1.pddl", "doors-1.yaml", "doors-1.map.yaml", "doors-1.png"):
        (tmp_path / name).write_bytes((DOORS / name).read_bytes())
    assert convert(domain, tmp_path / "doors-1.pddl", tmp_path / "out") == 2
    err = capsys.readouterr().err
    assert f"{domain}:13:16: L002 error" in err and f"{domain}:18:55: L002 error" in err
    assert not (tmp_path / "out").exists()


def test_solve_without_pddlstream_says_how_to_install_it(tmp_path: Path, capsys,
                                                         monkeypatch) -> None:
    monkeypatch.setenv("PDDLSTREAM_HOME", str(tmp_path / "nothing"))
    status = main(["solve", *map(str, INSTANCES["doors-1"]), "--planner", "pddlstream"])
    captured = capsys.readouterr()
    assert status == 2 and "make pddlstream" in captured.err
    assert "Input error." in captured.out
    status = main(["solve", *map(str, INSTANCES["doors-1"]), "--planner", "pddlstream:best"])
    assert status == 2 and "unknown PDDLStream algorithm" in capsys.readouterr().err


def test_problem_py_without_pddlstream_exits_2(tmp_path: Path) -> None:
    folder = tmp_path / "ps"
    assert convert(*INSTANCES["doors-1"], folder) == 0
    env = {**os.environ, "PDDLSTREAM_HOME": str(tmp_path / "nothing")}
    done = subprocess.run([sys.executable, str(folder / "problem.py")], capture_output=True,
                          text=True, env=env, timeout=120)
    assert done.returncode == 2 and "make pddlstream" in done.stderr


def converted_run_validates(tmp_path: Path, instance: str, *options: str) -> None:
    domain, problem = INSTANCES[instance]
    folder = tmp_path / "ps"
    assert convert(domain, problem, folder) == 0
    plan, paths = tmp_path / "plan", tmp_path / "paths.json"
    done = run_problem(folder, "--plan-file", str(plan), "--paths-file", str(paths), *options)
    assert done.returncode == 0, done.stdout + done.stderr
    assert plan.read_text().splitlines()[-1].startswith("; cost = ")
    assert main(["validate", str(domain), str(problem), str(plan), str(paths)]) == 0


@needs_pddlstream
@pytest.mark.parametrize("algorithm", ["incremental", "adaptive"])
def test_converted_doors_1_solves_and_validates(tmp_path: Path, capsys, algorithm) -> None:
    converted_run_validates(tmp_path, "doors-1", "--algorithm", algorithm)


@needs_pddlstream
@pytest.mark.slow
@pytest.mark.parametrize("instance", ["doors-2", "doors-4", "maze", "carry"])
def test_converted_instances_solve_and_validate(tmp_path: Path, capsys, instance) -> None:
    converted_run_validates(tmp_path, instance)


@needs_pddlstream
def test_solve_with_pddlstream_writes_validated_outputs(tmp_path: Path, capsys) -> None:
    plan, paths, stats = tmp_path / "plan", tmp_path / "paths.json", tmp_path / "stats.json"
    status = main(["solve", *map(str, INSTANCES["doors-1"]), "--planner",
                   "pddlstream:incremental", "--timeout", "120", "--plan-file", str(plan),
                   "--paths-file", str(paths), "--stats-file", str(stats)])
    lines = capsys.readouterr().out.splitlines()
    assert status == 0, lines
    assert "(open r1 d0)" in lines and lines[-1] == "tampddl: solved (exit code 0)"
    assert '"planner": "pddlstream:incremental"' in stats.read_text()
    assert main(["validate", *map(str, INSTANCES["doors-1"]), str(plan), str(paths)]) == 0


@needs_pddlstream
def test_timeout_on_a_walled_in_goal_kills_everything(tmp_path: Path, capsys,
                                                     monkeypatch) -> None:
    import tampddl.solve.pddlstream_run as runner

    reports = []
    original = runner.run_pddlstream
    monkeypatch.setattr(runner, "run_pddlstream",
                        lambda *a: reports.append(original(*a)) or reports[-1])
    folder = walled_in_goal(tmp_path)
    started = time.monotonic()
    status = main(["solve", str(folder / "domain.pddl"), str(folder / "doors-1.pddl"),
                   "--planner", "pddlstream", "--timeout", "5", "--motion-proofs", "off"])
    assert time.monotonic() - started < 7
    lines = capsys.readouterr().out.splitlines()
    assert status == 23, lines
    assert not [line for line in lines if line.startswith("(")]
    (report,) = reports
    assert processes_in_group(report.solver_pid) == []


BLOCKS_DOMAIN = """(define (domain blocks)
  (:requirements :strips :typing :negative-preconditions :equality :conditional-effects
                 :object-fluents)
  (:types block - object place)
  (:constants table - place)
  (:predicates (on ?x - block ?y - block) (clear ?x - block) (ontable ?x - block)
               (placed ?x - block))
  (:functions (where ?b - block) - place)
  (:action stack :parameters (?x ?y - block)
    :precondition (and (clear ?x) (clear ?y) (ontable ?x) (not (= ?x ?y)) (= (where ?x) table))
    :effect (and (on ?x ?y) (not (clear ?y)) (not (ontable ?x))
                 (forall (?z - block) (when (on ?z ?x) (when (clear ?z) (placed ?z)))))))
"""
BLOCKS_PROBLEM = """(define (problem b3) (:domain blocks) (:objects a b c - block)
  (:init (clear a) (clear b) (clear c) (ontable a) (ontable b) (ontable c)
         (= (where a) table) (= (where b) table) (= (where c) table))
  (:goal (and (on a b) (exists (?z - block) (on b ?z)))))
"""


@needs_pddlstream
def test_a_problem_without_motion_with_constants_and_conditional_effects(tmp_path: Path,
                                                                         capsys) -> None:
    domain, problem = tmp_path / "domain.pddl", tmp_path / "problem.pddl"
    domain.write_text(BLOCKS_DOMAIN)
    problem.write_text(BLOCKS_PROBLEM)
    folder = tmp_path / "ps"
    assert convert(domain, problem, folder) == 0
    text = (folder / "domain.pddl").read_text()
    assert text.count("(when ") == 1 and "(clear ?z)))) (placed ?z))" in text  # not nested
    assert "(:constants table)" in text
    plan = tmp_path / "plan"
    done = run_problem(folder, "--plan-file", str(plan))
    assert done.returncode == 0, done.stdout + done.stderr
    assert plan.read_text().splitlines()[:2] == ["(stack b c)", "(stack a b)"]
    assert main(["validate", str(domain), str(problem), str(plan)]) == 0
