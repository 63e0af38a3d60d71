"""The registry of task planners (`tampddl.solve.planners`) and `tampddl planners`, with the
real planners: what each takes agrees with its UP engine, proofs of unsolvability are what
the engines return, and the command says which planners take a problem as `solve` does."""

from __future__ import annotations

import ast
import dataclasses
import importlib.util
import shutil
import warnings
from pathlib import Path

import pytest
from unified_planning.engines import OptimalityGuarantee
from unified_planning.engines import PlanGenerationResultStatus as Status
from unified_planning.environment import get_environment
from unified_planning.shortcuts import (
    And, Fluent, InstantaneousAction, Not, OneshotPlanner, Problem,
)

from tampddl.cli import main
from tampddl.solve import planners
from tampddl.solve.pddlstream_run import missing_pddlstream
from test_unseen_inputs import HIERARCHY, HIERARCHY_PROBLEM  # Tamer has no type hierarchies

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
DOORS = EXAMPLES / "doors"
UP_ENTRIES = [p for p in planners.PLANNERS if p.engine is not None]

COUNTER = """(define (domain counter)
  (:requirements :numeric-fluents)
  (:functions (count))
  (:action inc :parameters () :effect (increase (count) 1)))
"""
COUNT_TO_2 = """(define (problem count-2) (:domain counter)
  (:init (= (count) 0)) (:goal (>= (count) 2)))
"""
SHOP = """(define (domain shop)
  (:requirements :strips :durative-actions)
  (:predicates (open) (sold))
  (:durative-action sell :parameters () :duration (= ?duration 2)
    :condition (over all (open)) :effect (at end (sold))))
"""
SHOP_PROBLEM = """(define (problem shop-1) (:domain shop) (:init (open)) (:goal (sold)))
"""


def factory():
    return get_environment().factory


def write(folder: Path, domain: str, problem: str) -> list[str]:
    (folder / "domain.pddl").write_text(domain)
    (folder / "problem.pddl").write_text(problem)
    return [str(folder / "domain.pddl"), str(folder / "problem.pddl")]


def rows(out: str) -> dict[str, list[str]]:
    """The first table of the output: planner name (without `(default)`) -> its cells."""
    table = {}
    for line in out.split("\n\n")[0].splitlines():
        cells = line.replace(" (default)", "").split()
        if cells and cells[0] in planners.BY_NAME:
            table[cells[0]] = cells[1:]
    return table


def fits(capsys, files: list[str]) -> tuple[dict[str, list[str]], str]:
    assert main(["planners", *files]) == 0
    out = capsys.readouterr().out
    body = out.split("\n", 1)[1]  # after the problem's name
    return rows(body), out


# -- the registry -------------------------------------------------------------------------


def test_the_registry_names_every_planner_once_with_the_default_and_fallbacks() -> None:
    names = [p.name for p in planners.PLANNERS]
    assert names == ["tamer", "kairos", "enhsp", "enhsp-any", "enhsp-opt", "fast-downward",
                     "fast-downward-opt", "tampest", "pddlstream", "external"]
    assert planners.DEFAULT_PLANNER in names
    assert set(planners.FALLBACK_PLANNERS) <= planners.SHORT_NAMES
    assert planners.SHORT_NAMES == {"tamer", "kairos", "enhsp", "enhsp-any", "enhsp-opt",
                                    "fast-downward", "fast-downward-opt"}
    with pytest.raises(dataclasses.FrozenInstanceError):
        planners.planner("tamer").optimal = True
    assert all(p.description and p.install for p in planners.PLANNERS)
    assert planners.planner("pddlstream").algorithms == ("adaptive", "incremental", "focused",
                                                        "binding")
    assert [p.name for p in planners.PLANNERS if p.optimal] == ["enhsp-opt",
                                                                "fast-downward-opt"]


def test_installed_is_what_this_machine_has() -> None:
    for entry in planners.PLANNERS:
        missing = entry.missing()
        if entry.runs == planners.UP:
            expected = entry.engine in factory().engines and (
                not entry.needs_java or shutil.which("java") is not None)
        elif entry.runs == planners.TAMPEST:
            expected = all(importlib.util.find_spec(m) for m in ("z3", "pysat"))
        elif entry.runs == planners.PDDLSTREAM:
            assert missing == missing_pddlstream()
            continue
        else:
            expected = True  # whatever binary --planner-cmd names
        assert (missing is None) == expected, (entry.name, missing)


def test_a_missing_planner_says_what_to_install(monkeypatch, tmp_path: Path) -> None:
    absent = planners.Planner("nothing", "an engine nobody installed", planners.UP,
                              proves_unsolvable=False, optimal=False,
                              install="pip install up-nothing", engine="no-such-engine")
    assert "`no-such-engine` is not installed; pip install up-nothing" in absent.missing()
    assert absent.capabilities() is None
    module = dataclasses.replace(planners.planner("tampest"), modules=("no_such_module_x",))
    assert module.missing() == "no_such_module_x not importable; pip install z3-solver " \
        "python-sat"
    monkeypatch.setenv("PATH", str(tmp_path))  # no java there
    assert "`java` is not on PATH; pip install up-enhsp, and Java 17" in \
        planners.planner("enhsp").missing()
    assert planners.planner("fast-downward").missing() is None


@pytest.mark.parametrize("entry", UP_ENTRIES, ids=lambda p: p.name)
def test_capabilities_are_what_the_engine_declares(entry) -> None:
    if entry.engine not in factory().engines:
        assert entry.capabilities() is None
        return
    engine = factory().engine(entry.engine)
    features = engine.supported_kind().features
    capabilities = entry.capabilities()
    assert ("classical" in capabilities) == ("ACTION_BASED" in features)
    assert ("numeric fluents" in capabilities) == bool({"INT_FLUENTS", "REAL_FLUENTS"}
                                                       & features)
    assert ("temporal" in capabilities) == bool({"CONTINUOUS_TIME", "DISCRETE_TIME"}
                                                & features)
    assert ("conditional effects" in capabilities) == ("CONDITIONAL_EFFECTS" in features)
    assert ("action costs" in capabilities) == ("ACTIONS_COST" in features)
    assert entry.optimal == engine.satisfies(OptimalityGuarantee.SOLVED_OPTIMALLY)


def test_what_the_engines_take_as_known_of_them() -> None:
    taken = {p.name: p.capabilities() for p in planners.PLANNERS}
    if taken["fast-downward"] is not None:
        assert "numeric fluents" not in taken["fast-downward"]
        assert "conditional effects" in taken["fast-downward"]
        assert "conditional effects" not in taken["fast-downward-opt"]
    if taken["tamer"] is not None:
        assert {"temporal", "numeric fluents"} <= taken["tamer"]
        assert "action costs" not in taken["tamer"]  # Tamer ignores them
    if taken["enhsp"] is not None:
        assert {"numeric fluents", "action costs"} <= taken["enhsp"]
        assert "temporal" not in taken["enhsp"]
    assert "conditional effects" not in taken["tampest"]  # rejected by its encoding
    assert taken["pddlstream"] == {"classical", "conditional effects", "action costs"}
    assert taken["external"] is None


def one_of_two() -> Problem:
    """No plan, though the delete relaxation has one: only search can prove it."""
    p, q, done = Fluent("p"), Fluent("q"), Fluent("done")
    problem = Problem("one-of-two")
    for fluent in (p, q, done):
        problem.add_fluent(fluent, default_initial_value=False)
    for name, fluent in (("a", p), ("b", q)):
        action = InstantaneousAction(name)
        action.add_precondition(Not(done))
        action.add_effect(fluent, True)
        action.add_effect(done, True)
        problem.add_action(action)
    problem.add_goal(And(p, q))
    return problem


def test_proofs_of_unsolvability_are_what_the_engines_return() -> None:
    """UNSOLVABLE_PROVEN is what the meta-engine turns into exit code 11."""
    get_environment().credits_stream = None
    problem = one_of_two()
    checked = []
    for entry in UP_ENTRIES:
        if entry.missing() is not None:
            continue
        params = {"params": {"horizon": 4}} if entry.runs == planners.TAMPEST else {}
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            with OneshotPlanner(name=entry.engine, **params) as engine:
                status = engine.solve(problem).status
        assert (status == Status.UNSOLVABLE_PROVEN) == entry.proves_unsolvable, \
            (entry.name, status)
        checked.append(entry.name)
    assert "tampest" in checked
    assert not planners.planner("pddlstream").proves_unsolvable  # "gave up (not a proof)"
    assert not planners.planner("external").proves_unsolvable  # no plan file: incomplete


def test_make_planner_returns_the_planner_or_why_not() -> None:
    from tampddl.solve.tampest import TampestPlanner
    from tampddl.solve.task_planner import TaskPlanner

    chosen, error = planners.make_planner("tamp[enhsp]")
    assert isinstance(chosen, TaskPlanner) and chosen.name == "enhsp" and error == ""
    chosen, _ = planners.make_planner("tampest", horizon=7, solver="z3")
    assert isinstance(chosen, TampestPlanner) and (chosen.horizon, chosen.solver) == (7, "z3")
    chosen, error = planners.make_planner("nope")
    assert chosen is None and error.startswith("unknown planner `nope`; installed: tampest")
    chosen, error = planners.make_planner("tamer", command="planner {domain}")
    assert chosen is None and "must mention {problem}, {plan}" in error


def test_importing_the_registry_imports_nothing_but_the_standard_library() -> None:
    """UP's engines, z3 and PySAT are imported inside the functions that need them."""
    tree = ast.parse(Path(planners.__file__).read_text())
    top = [node for node in tree.body if isinstance(node, (ast.Import, ast.ImportFrom))]
    modules = {alias.name for node in top if isinstance(node, ast.Import)
               for alias in node.names} | {node.module for node in top
                                           if isinstance(node, ast.ImportFrom)}
    assert modules <= {"__future__", "importlib.util", "shutil", "dataclasses", "functools",
                       "pathlib"}, modules


# -- tampddl planners ---------------------------------------------------------------------


def test_the_table_lists_every_planner_and_marks_the_default(capsys) -> None:
    assert main(["planners"]) == 0
    out = capsys.readouterr().out
    table = rows(out)
    assert list(table) == [p.name for p in planners.PLANNERS]
    assert "tamer (default)" in out
    assert table["pddlstream"][0] == ("no" if missing_pddlstream() else "yes")
    assert table["external"][0] == "-"
    head = out.splitlines()[0].split()
    assert head[:3] == ["planner", "installed", "classical"]
    column = {name: i for i, name in enumerate(
        ["installed", "classical", "numeric", "temporal", "conditional", "costs", "proves",
         "optimal"])}
    for name in ("enhsp", "fast-downward", "fast-downward-opt"):
        assert table[name][column["proves"]] == "yes"
    assert table["tampest"][column["proves"]] == "no"
    assert table["tamer"][column["proves"]] == "no"
    assert table["fast-downward-opt"][column["optimal"]] == "yes"
    if missing_pddlstream():
        assert "make pddlstream" in out.split("not installed:", 1)[1]


def test_doors_fits_every_installed_planner_that_takes_its_features(capsys) -> None:
    table, out = fits(capsys, [str(DOORS / "domain.pddl"), str(DOORS / "doors-2.pddl")])
    assert out.startswith("problem doors-2 of domain doors")
    # object fluents compiled away become conditional effects, which LM-cut lacks: for it
    # they are compiled away in turn
    for name in ("tamer", "enhsp", "fast-downward", "fast-downward-opt", "tampest"):
        assert table[name][0] == "yes", name
    assert table["pddlstream"][0] == ("no" if missing_pddlstream() else "yes")
    assert table["external"][0] == "?"
    assert "`solve` without --planner runs tamer" in out


def test_too_many_conditional_effects_to_compile_away_are_refused_saying_where_from(
        capsys) -> None:
    """Doors with 4 doors: compiling object fluents away makes 2^12 + 2^16 subsets of
    conditional effects, too many for UP's remover; the refusal says where they come from."""
    table, _ = fits(capsys, [str(DOORS / "domain.pddl"), str(DOORS / "doors-4.pddl")])
    assert table["fast-downward-opt"][:2] == ["no", "does"]
    assert "CONDITIONAL_EFFECTS" in " ".join(table["fast-downward-opt"])
    status = main(["solve", str(DOORS / "domain.pddl"), str(DOORS / "doors-4.pddl"),
                   "--planner", "fast-downward-opt"])
    err = capsys.readouterr().err
    assert status == 2 and "CONDITIONAL_EFFECTS (made by compiling its object fluents away" in err


def test_maze_names_what_solve_would_run(capsys) -> None:
    table, out = fits(capsys, [str(EXAMPLES / "maze" / "domain.pddl"),
                               str(EXAMPLES / "maze" / "problem.pddl")])
    assert table["tamer"][0] == "yes" and "runs tamer" in out


def test_a_numeric_problem_is_not_for_fast_downward(capsys, tmp_path: Path) -> None:
    table, out = fits(capsys, write(tmp_path, COUNTER, COUNT_TO_2))
    assert table["fast-downward"][0] == "no" and "SIMPLE_NUMERIC_PLANNING" in out
    assert table["enhsp"][0] == "yes" and table["tampest"][0] == "yes"
    assert "L002" in " ".join(table["pddlstream"])  # PDDLStream's numbers: action costs only


def test_the_default_named_is_the_one_solve_runs(capsys, tmp_path: Path) -> None:
    files = write(tmp_path, HIERARCHY, HIERARCHY_PROBLEM)
    table, out = fits(capsys, files)
    assert table["tamer"][0] == "no" and "HIERARCHICAL_TYPING" in out
    assert "`solve` without --planner runs fast-downward" in out
    assert main(["solve", *files]) == 0
    assert "solving with fast-downward instead" in capsys.readouterr().err


def test_a_temporal_problem_fits_the_temporal_planners_only(capsys) -> None:
    timed = Path(__file__).resolve().parents[1] / "examples" / "timed"
    table, out = fits(capsys, [str(timed / "domain.pddl"), str(timed / "hold-door.pddl")])
    assert table["tamer"][0] == "yes"
    for name in ("fast-downward", "enhsp", "tampest", "external"):
        assert " ".join(table[name]) == "no " + planners.SEQUENTIAL, name
    assert "`solve` without --planner runs tamer" in out


def test_a_temporal_problem_without_motion_is_solved_by_tamer(capsys, tmp_path: Path) -> None:
    files = write(tmp_path, SHOP, SHOP_PROBLEM)
    table, out = fits(capsys, files)
    assert table["tamer"][0] == "yes" and table["fast-downward"][0] == "no"
    assert main(["solve", *files]) == 0
    assert "0.000: (sell) [2.000]" in capsys.readouterr().out


def test_bad_input_exits_2_with_a_diagnostic(capsys, tmp_path: Path) -> None:
    broken = tmp_path / "domain.pddl"
    broken.write_text("(define (domain d)")
    assert main(["planners", str(broken), str(DOORS / "doors-1.pddl")]) == 2
    captured = capsys.readouterr()
    assert "S002 error" in captured.err and "Traceback" not in captured.err
    assert captured.out == ""
    assert main(["planners", str(DOORS / "domain.pddl")]) == 2
    assert "a domain and a problem" in capsys.readouterr().err
    assert main(["planners", str(DOORS / "domain.pddl"), str(tmp_path / "none.pddl")]) == 2
    assert "X001" in capsys.readouterr().err
