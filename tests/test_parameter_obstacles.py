"""An obstacle whose movable is an action parameter (issue 11, item 1): a robot pushes a
pallet down a corridor, and the pallet's path must avoid the robot that pushes it.

UP keys obstacles by object, so the lowering makes one copy of `shift` per robot; plans are
printed, written and validated with the action as written."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
from PIL import Image

from tampddl.cli import main
from tampddl.frontend import load
from tampddl.lower.up import lower_to_up

DOMAIN = """(define (domain pallets)
  (:requirements :typing :object-fluents :motion-constraints)
  (:types robot pallet - movable
          robot-conf pallet-conf - configuration)
  (:predicates (push-spot ?at - robot-conf ?from - pallet-conf) (slot ?to - pallet-conf))
  (:functions (pose ?r - robot) - robot-conf
              (pallet-pose ?p - pallet) - pallet-conf)
  (:action move
    :parameters (?r - robot ?from ?to - robot-conf)
    :precondition (and (= (pose ?r) ?from)
                       (path ?r ?from ?to :avoid (forall (?q - pallet) (?q (pallet-pose ?q)))))
    :effect (assign (pose ?r) ?to))
  (:action shift
    :parameters (?r - robot ?p - pallet ?at - robot-conf ?from ?to - pallet-conf)
    :precondition (and (= (pose ?r) ?at) (= (pallet-pose ?p) ?from) (push-spot ?at ?from)
                       (slot ?to)
                       (path ?p ?from ?to :avoid (?r (pose ?r))
                                                 (forall (?q - pallet) (?q (pallet-pose ?q)))))
    :effect (assign (pallet-pose ?p) ?to)))
"""

# r1 starts between the pallet and its slot, where the pallet cannot pass it; from `far`,
# beyond the slot, it is out of the way
PROBLEM = """(define (problem corridor)
  (:domain pallets)
  (:map "corridor.yaml")
  (:objects r1 - robot p1 - pallet mid far - robot-conf home slot-b - pallet-conf)
  (:init (= (pose r1) mid) (= (pallet-pose p1) home)
         (push-spot mid home) (push-spot far home) (slot slot-b))
  (:goal (= (pallet-pose p1) slot-b)))
"""

MANIFEST = """version: 1
workspace: {map: corridor.map.yaml}
types:
  robot: {footprint: [[-0.3, -0.2], [0.3, -0.2], [0.3, 0.2], [-0.3, 0.2]], motion: {model: se2}}
  pallet: {footprint: [[-0.7, -0.7], [0.7, -0.7], [0.7, 0.7], [-0.7, 0.7]], motion: {model: se2}}
configurations:
  mid: [6.0, 3.0, 0]
  far: [11.0, 3.0, 0]
  home: [3.0, 3.0, 0]
  slot-b: [9.0, 3.0, 0]
"""


def corridor(folder: Path) -> Path:
    """A 12 x 6 m map at 0.1 m whose only free space is a corridor 2.8 m wide (y from 1.6
    to 4.4 m): beside the 0.4 m robot 1.2 m are left, too narrow for the 1.4 m pallet, and
    the pallet's own path has room enough for a quick search."""
    walls = np.ones((60, 120), dtype=bool)  # rows top-down
    walls[16:44, 5:115] = False
    Image.fromarray(np.where(walls, 0, 255).astype(np.uint8), mode="L").save(
        folder / "corridor.png")
    (folder / "corridor.map.yaml").write_text(
        "image: corridor.png\nresolution: 0.1\norigin: [0.0, 0.0, 0.0]\nnegate: 0\n"
        "occupied_thresh: 0.65\nfree_thresh: 0.196\n")
    (folder / "corridor.yaml").write_text(MANIFEST)
    (folder / "domain.pddl").write_text(DOMAIN)
    (folder / "problem.pddl").write_text(PROBLEM)
    return folder


def tampddl(*args: str) -> subprocess.CompletedProcess:
    """The command in a process of its own: in one UP environment, objects equal by name
    and type are one expression, so a robot `r1` lowered by an earlier test in this
    process would bring its own footprint to the motions checked here."""
    return subprocess.run([sys.executable, "-m", "tampddl", *args], capture_output=True,
                          text=True, timeout=300)


def test_the_pushing_robot_is_an_obstacle_of_its_own_copy_of_shift(tmp_path: Path) -> None:
    folder = corridor(tmp_path)
    problem = PROBLEM.replace("r1 - robot", "r1 r2 - robot").replace(
        "(= (pose r1) mid)", "(= (pose r1) mid) (= (pose r2) far)")
    (folder / "problem.pddl").write_text(problem)
    (folder / "corridor.yaml").write_text(MANIFEST)
    result = load(folder / "domain.pddl", [folder / "problem.pddl"])
    assert not result.has_errors, result.diagnostics
    lowered = lower_to_up(result.tasks[0])
    names = sorted(a.name for a in lowered.problem.actions)
    assert names == ["move", "shift-r1", "shift-r2"]
    for robot in ("r1", "r2"):
        shift = lowered.actions[f"shift-{robot}"]
        assert [p.name for p in shift.parameters] == ["p", "at", "from", "to"]  # ?r is fixed
        (constraint,) = shift.motion_constraints
        assert {o.name: str(c) for o, c in constraint.obstacles.items()} == {
            robot: f"pose({robot})", "p1": "pallet-pose(p1)"}
    step = ("shift", ("r2", "p1", "far", "home", "slot-b"))
    assert lowered.up_step(*step) == ("shift-r2", ("p1", "far", "home", "slot-b"))
    assert lowered.task_step(*lowered.up_step(*step)) == step
    assert lowered.up_step("move", ("r1", "mid", "far")) == ("move", ("r1", "mid", "far"))


def test_the_pallet_is_pushed_around_the_robot_solved_and_validated(capsys,
                                                                   tmp_path: Path) -> None:
    """The plan moves r1 out of the pallet's way first: with r1 at `mid` the pallet's path
    is impossible. Lint is clean; the printed plan, the plan file and the paths name
    `shift` with all its arguments; `validate` accepts them and rejects the plan that
    pushes through the robot."""
    folder = corridor(tmp_path)
    files = [str(folder / "domain.pddl"), str(folder / "problem.pddl")]
    assert main(["lint", *files]) == 0
    assert capsys.readouterr().out.strip() == "no findings"
    plan, paths = tmp_path / "plan", tmp_path / "paths.json"
    run = tampddl("solve", *files, "--planner", "enhsp", "--timeout", "120",
                  "--plan-file", str(plan), "--paths-file", str(paths))
    lines = run.stdout.splitlines()
    assert run.returncode == 0, lines
    steps = [line for line in lines if line.startswith("(")]
    assert steps == ["(move r1 mid far)", "(shift r1 p1 far home slot-b)"]
    assert plan.read_text().splitlines()[:2] == steps
    assert '"action": "(shift r1 p1 far home slot-b)"' in paths.read_text()
    assert tampddl("validate", *files, str(plan), str(paths)).returncode == 0
    plan.write_text("(shift r1 p1 mid home slot-b)\n")  # a task plan, as such applicable,
    assert main(["validate", *files, str(plan)]) == 1  # but r1 at mid blocks the pallet
    assert ("no path from `home` to `slot-b` exists (proven: disconnected by r1)"
            in capsys.readouterr().out)
    plan.write_text("(shift p1 p1 mid home slot-b)\n")  # p1 is no robot
    assert main(["validate", *files, str(plan)]) == 1
    assert "invalid: task plan: step 1:" in capsys.readouterr().out


def test_a_pallet_path_through_the_pushing_robot_is_invalid(tmp_path: Path) -> None:
    folder = corridor(tmp_path)
    files = [str(folder / "domain.pddl"), str(folder / "problem.pddl")]
    plan, paths = tmp_path / "plan", tmp_path / "paths.json"
    plan.write_text("(shift r1 p1 mid home slot-b)\n")
    straight = [[3.0 + 0.2 * k, 3.0, 0.0] for k in range(31)]  # home to slot-b, through mid
    paths.write_text(json.dumps({"1": {"action": "(shift r1 p1 mid home slot-b)",
                                       "paths": [straight]}}))
    run = tampddl("validate", *files, str(plan), str(paths))
    assert run.returncode == 1 and "collides with r1" in run.stdout, run.stdout


def test_an_obstacle_at_a_parameter_configuration_is_solved(tmp_path: Path) -> None:
    """`:avoid (?r ?at)`: the obstacle's configuration is an action parameter, not a
    fluent's value. Lint is clean, so solve must take it (it once stopped with an
    AttributeError while grounding the motion)."""
    folder = corridor(tmp_path)
    (folder / "domain.pddl").write_text(DOMAIN.replace("(?r (pose ?r))", "(?r ?at)"))
    files = [str(folder / "domain.pddl"), str(folder / "problem.pddl")]
    assert tampddl("lint", *files).returncode == 0
    run = tampddl("solve", *files, "--planner", "enhsp", "--timeout", "120")
    steps = [line for line in run.stdout.splitlines() if line.startswith("(")]
    assert run.returncode == 0, run.stdout + run.stderr
    assert steps == ["(move r1 mid far)", "(shift r1 p1 far home slot-b)"]
