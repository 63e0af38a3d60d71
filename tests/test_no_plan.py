"""Proofs that no plan exists whatever the planner (`solve/no_plan.py`,
`abstraction/relaxed.py`): sound on every solvable shipped and generated instance, decisive on
walled-in goals and on a robot that starts inside a wall, with every planner, from the UP
engines, and in lint."""

from __future__ import annotations

import subprocess
import sys
from fractions import Fraction
from pathlib import Path

import pytest
import unified_planning.model as upm
from unified_planning.shortcuts import BoolType, Not, Or, UserType

from tampddl.abstraction.relaxed import relaxed_reachability
from tampddl.cli import main
from tampddl.solve.pddlstream_run import missing_pddlstream
from test_solve import DOORS, solve_with_statistics, walled_in_goal

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = [(DOORS / "domain.pddl", DOORS / f"doors-{n}.pddl") for n in (1, 2, 4)] + [
    (ROOT / "examples" / "maze" / "domain.pddl", ROOT / "examples" / "maze" / "problem.pddl"),
    (DOORS / "domain.pddl", ROOT / "examples" / "design" / "doors-2.pddl")]
PROVE = """
import sys
from pathlib import Path
from tampddl.frontend import load
from tampddl.lower.up import lower_to_up
from tampddl.solve.motion_oracle import UpMotionOracle
from tampddl.abstraction.no_plan import NoPlanProver

pairs = sys.argv[1:]
for domain, problem in zip(pairs[::2], pairs[1::2]):
    task = load(Path(domain), [Path(problem)]).tasks[0]
    lowered = lower_to_up(task, define_costs=True).problem
    workspace = task.manifest.workspace if task.manifest else None
    prover = NoPlanProver(lowered, UpMotionOracle(lowered, given_workspace=workspace))
    proof = prover.prove()
    known = sum(part is not None for part in prover.parts.values())
    print(problem, "proven" if proof else "none", known, flush=True)
"""


def proofs(pairs: list[tuple[Path, Path]]) -> list[tuple[str, str, int]]:
    """(problem, proven|none, configurations whose part is known), all in one process as
    lint and benchmarks do (UP shares object expressions between its problems)."""
    done = subprocess.run([sys.executable, "-c", PROVE, *[str(p) for pair in pairs for p in pair]],
                          capture_output=True, text=True, timeout=900, cwd=ROOT)
    assert done.returncode == 0, done.stderr[-3000:]
    rows = [line.split() for line in done.stdout.splitlines()]
    return [(name, answer, int(known)) for name, answer, known in rows]


def test_no_proof_on_a_solvable_shipped_example() -> None:
    found = proofs(EXAMPLES)
    assert len(found) == len(EXAMPLES)
    assert [answer for _, answer, _ in found] == ["none"] * len(EXAMPLES)
    assert all(known > 0 for _, _, known in found)  # the map was asked: the check means something


def generated(tmp_path: Path, domain: str, dim: str) -> list[tuple[Path, Path]]:
    folder = tmp_path / f"{domain}-{dim}"
    assert main(["bench", "generate", domain, "--dim", dim, "--grid", "small",
                 "-o", str(folder)]) == 0
    rows = (folder / "index.tsv").read_text().splitlines()[1:]
    return [(folder / "domain.pddl", folder / row.split("\t")[1]) for row in rows]


@pytest.mark.slow
@pytest.mark.parametrize("domain, dim", [("doors", "2d"), ("maze", "2d"), ("delivery", "2d"),
                                         ("rovers", "2d"), ("maze", "3d"), ("delivery", "3d"),
                                         ("rovers", "3d")])
def test_no_proof_on_a_generated_benchmark_instance(tmp_path: Path, domain: str,
                                                    dim: str) -> None:
    """Every instance of the small grids is solvable (the benchmarks solve them)."""
    pairs = generated(tmp_path, domain, dim)
    found = proofs(pairs)
    assert [answer for _, answer, _ in found] == ["none"] * len(pairs)
    assert all(known > 0 for _, _, known in found)


def test_the_doors_grid_in_one_process_after_a_maze(tmp_path: Path) -> None:
    """Quick guard of the same: a maze's objects share names with doors' (r1, g)."""
    pairs = generated(tmp_path, "doors", "2d")[:2]
    maze = (ROOT / "examples" / "maze" / "domain.pddl", ROOT / "examples" / "maze" / "problem.pddl")
    assert [answer for _, answer, _ in proofs([maze, *pairs])] == ["none"] * 3


@pytest.mark.skipif(missing_pddlstream() is not None, reason=str(missing_pddlstream()))
def test_a_walled_in_goal_with_pddlstream(capsys, tmp_path: Path) -> None:
    """PDDLStream would end in "no relaxed solution": the proof comes first, before its
    process starts."""
    folder = walled_in_goal(tmp_path)
    status = main(["solve", str(folder / "domain.pddl"), str(folder / "doors-1.pddl"),
                   "--planner", "pddlstream", "--timeout", "60"])
    printed = capsys.readouterr()
    assert status == 11, printed
    assert "the fixed map walls g off from every configuration r1 can reach" in printed.err


def start_in_a_wall(tmp_path: Path) -> Path:
    """doors-1 with r1's start s moved into the outer wall (x = 0.2 m)."""
    for name in ("domain.pddl", "doors-1.pddl", "doors-1.map.yaml", "doors-1.png"):
        (tmp_path / name).write_bytes((DOORS / name).read_bytes())
    manifest = (DOORS / "doors-1.yaml").read_text()
    (tmp_path / "doors-1.yaml").write_text(manifest.replace("s:  [3, 26, -1.5708]",
                                                            "s:  [0.2, 26, -1.5708]"))
    return tmp_path


@pytest.mark.parametrize("planner", ["tamer", "tampest"])
def test_a_robot_that_starts_inside_a_wall_can_never_move(capsys, tmp_path: Path,
                                                          planner: str) -> None:
    folder = start_in_a_wall(tmp_path)
    status = main(["solve", str(folder / "domain.pddl"), str(folder / "doors-1.pddl"),
                   "--planner", planner, "--timeout", "60"])
    printed = capsys.readouterr()
    assert status == 11, printed
    assert "r1 collides with the fixed map at s (0.2, 26, -1.5708): no motion of it starts " \
        "or ends there" in printed.err
    assert "Task planner calls: 0" in printed.out


def walled_in_button(tmp_path: Path) -> Path:
    """doors-1 with the button b0 inside a box of walls: the door never opens, and only the
    motion s → g, proven impossible with the door closed, tells the planners so."""
    from PIL import Image, ImageDraw

    for name in ("domain.pddl", "doors-1.pddl", "doors-1.yaml", "doors-1.map.yaml"):
        (tmp_path / name).write_bytes((DOORS / name).read_bytes())
    image = Image.open(DOORS / "doors-1.png").convert("L")
    bx, by = 122, 300 - 150  # b0 at (12.2, 15) m, 0.1 m per pixel, rows from the top
    ImageDraw.Draw(image).rectangle([bx - 20, by - 20, bx + 20, by + 20], outline=0, width=3)
    image.save(tmp_path / "doors-1.png")
    return tmp_path


@pytest.mark.parametrize("planner", ["tamer", "tampest"])
def test_a_proof_found_between_planner_calls(capsys, tmp_path: Path, planner: str) -> None:
    """Before the first call the goal looks reachable (through the door); the first plan's
    motion s → g is proven impossible with the door closed, and with that refinement the
    relaxation finds the door never opens: unsolvable, after one call, whatever the planner."""
    status, printed, document = solve_with_statistics(capsys, walled_in_button(tmp_path),
                                                      planner)
    assert status == 11, printed
    assert document["no_plan_checks"] == 2 and document["task_planner_calls"] <= 1
    assert "the fixed map walls b0 off from every configuration r1 can reach (s)" in printed.err
    assert "with the 1 motion refinement(s) proven so far" in printed.err


def test_lint_warns_at_a_walled_off_goal(capsys, tmp_path: Path) -> None:
    folder = walled_in_goal(tmp_path)
    status = main(["lint", str(folder / "domain.pddl"), str(folder / "doors-1.pddl")])
    out = capsys.readouterr().out
    assert status == 1, out
    goal_line = next(n for n, line in enumerate(
        (folder / "doors-1.pddl").read_text().splitlines(), 1) if "(:goal" in line)
    assert f"doors-1.pddl:{goal_line}:" in out and "G003 warning: no plan can reach the goal " \
        "`visited(g)`: none of the 3 action(s) that make it true can ever apply: 2 of them " \
        "move r1, and the fixed map walls g off" in out


def test_lint_is_silent_on_the_doors_examples(capsys) -> None:
    assert main(["lint", str(DOORS / "domain.pddl"),
                 *[str(DOORS / f"doors-{n}.pddl") for n in (1, 2, 4)]]) == 0
    assert capsys.readouterr().out.strip().endswith("no findings")


@pytest.mark.parametrize("name", ["tamp[enhsp]", "tampest"])
def test_the_up_engines_report_a_proven_unsolvable_problem(tmp_path: Path, name: str) -> None:
    from unified_planning.engines import PlanGenerationResultStatus as Status
    from unified_planning.shortcuts import OneshotPlanner, get_environment

    import tampddl.solve  # noqa: F401  (registers the engines)
    from tampddl.frontend import load
    from tampddl.lower.up import lower_to_up

    folder = walled_in_goal(tmp_path)
    task = load(folder / "domain.pddl", [folder / "doors-1.pddl"]).tasks[0]
    problem = lower_to_up(task).problem
    get_environment().credits_stream = None
    with OneshotPlanner(name=name) as planner:
        result = planner.solve(problem)
        proof = planner.last_result.proof
    assert result.status == Status.UNSOLVABLE_PROVEN
    assert proof is not None and proof.goals[0].goal == "visited(g)"
    assert any("walls g off" in m.message for m in result.log_messages)


# -- the relaxation alone, on problems built with UP ------------------------------------


def corridor(rooms: int, locked: int | None) -> upm.Problem:
    """A robot in room 0 moves to adjacent rooms; the door into room `locked` needs a key
    that nothing gives. The goal: be in the last room."""
    room = UserType("room")
    at = upm.Fluent("at", BoolType(), r=room)
    key = upm.Fluent("key", BoolType())
    problem = upm.Problem("corridor")
    problem.add_fluent(at, default_initial_value=False)
    problem.add_fluent(key, default_initial_value=False)
    places = [upm.Object(f"r{n}", room) for n in range(rooms)]
    problem.add_objects(places)
    for a, b in zip(places, places[1:]):
        move = upm.InstantaneousAction(f"move_{a.name}_{b.name}")
        move.add_precondition(at(a))
        if locked is not None and b.name == f"r{locked}":
            move.add_precondition(key())
        move.add_effect(at(a), False)
        move.add_effect(at(b), True)
        problem.add_action(move)
    problem.set_initial_value(at(places[0]), True)
    problem.add_goal(at(places[-1]))
    return problem


def test_the_relaxation_finds_the_locked_door() -> None:
    problem = corridor(5, locked=3)
    reach = relaxed_reachability(problem)
    assert [str(g) for g in reach.unreachable_goals(problem.goals)] == ["at(r4)"]
    assert {a.name for a in reach.applied} == {"move_r0_r1", "move_r1_r2"}


def test_the_relaxation_is_optimistic_about_negations_and_deletes() -> None:
    """A deleted fact stays possible (r0 left behind is still `at`), and a negated one whose
    fluent may be false is possible: the relaxation only ever errs towards reachable."""
    problem = corridor(3, locked=None)
    back = upm.InstantaneousAction("wait_in_r2_after_r0")
    back.add_precondition(problem.fluent("at")(problem.object("r2")))
    back.add_precondition(problem.fluent("at")(problem.object("r0")))
    problem.add_action(back)
    reach = relaxed_reachability(problem)
    assert reach.unreachable_goals(problem.goals) == []
    assert "wait_in_r2_after_r0" in {a.name for a in reach.applied}
    assert reach.can_hold(Not(problem.fluent("at")(problem.object("r0"))))
    assert reach.can_hold(Or(problem.fluent("key")(), problem.fluent("at")(problem.object("r1"))))
    assert not reach.can_hold(problem.fluent("key")())


def test_numeric_fluents_are_anything() -> None:
    from unified_planning.shortcuts import GE, RealType

    problem = corridor(2, locked=None)
    fuel = upm.Fluent("fuel", RealType())
    problem.add_fluent(fuel, default_initial_value=Fraction(0))
    problem.action("move_r0_r1").add_precondition(GE(fuel(), 100))
    assert relaxed_reachability(problem).unreachable_goals(problem.goals) == []
