"""Attachments: `(path MOVABLE START WAYPOINT+ :carry (TERM*) ...)` through every stage.

The example is examples/fetch: a robot picks a 1.2 x 0.3 m box in one room and carries it
lengthwise, at its grasp, through a 0.75 m doorway into the other room. The moving body is
the robot and the box together: held across (a sideways grasp) it does not fit the doorway.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest
import shapely
from unified_planning.shortcuts import get_environment

from tampddl.abstraction.carried import carried_of
from tampddl.abstraction.geometry import MapParts, geometry, moving_body
from tampddl.abstraction.no_plan import NoPlanProver
from tampddl.abstraction.refinements import (GroundExplanation, explanation_from_json,
                                             explanation_to_json, refinement)
from tampddl.cli import main
from tampddl.frontend import load
from tampddl.lower.up import lower_to_up
from tampddl.motion.bodies import carrying_body
from tampddl.motion.types import MotionQuery
from tampddl.solve.pddlstream_run import missing_pddlstream
from tampddl.render import configuration_poses, plan_states, ride, riders

FETCH = Path(__file__).resolve().parents[1] / "examples" / "fetch"
CARRY_FORM = ":carry (?b)"
SIDEWAYS = "grasp: [0.55, 0, 1.5708]"


def codes(result) -> list[str]:
    return [d.code for d in result.diagnostics]


# ------------------------------------------------------------------ language and manifest


def test_the_carried_terms_reach_the_task() -> None:
    result = load(FETCH / "domain.pddl", [FETCH / "fetch.pddl"])
    assert codes(result) == []
    (constraint,) = result.tasks[0].actions["carry"].motion
    assert [c.name for c in constraint.carried] == ["?b"]
    (move,) = result.tasks[0].actions["move"].motion
    assert move.carried == ()


@pytest.mark.parametrize("carried", ["(?r)", "(?from)", "(?b ?b)"])
def test_a_carried_term_must_be_another_movable(workspace, carried: str) -> None:
    ws = workspace.copy("fetch").edit("domain.pddl", CARRY_FORM, f":carry {carried}")
    assert codes(ws.load("domain.pddl", "fetch.pddl")) == ["P010"]


def test_carry_outside_a_path_is_p008(workspace) -> None:
    ws = workspace.copy("fetch").edit("domain.pddl", "(holding ?r ?b)\n",
                                      "(holding ?r ?b :carry (?b))\n")
    assert codes(ws.load("domain.pddl", "fetch.pddl")) == ["P008"]


def test_a_carried_movable_needs_its_grasp(workspace) -> None:
    ws = workspace.copy("fetch").edit("fetch.yaml", "    grasp: [0.95, 0, 0]\n", "")
    result = ws.load("domain.pddl", "fetch.pddl")
    assert codes(result) == ["M015"]
    (diagnostic,) = result.diagnostics
    assert diagnostic.file.endswith("fetch.pddl") and "grasp" in diagnostic.message


def test_a_grasp_of_the_wrong_size_is_refused(workspace) -> None:
    ws = workspace.copy("fetch").edit("fetch.yaml", "grasp: [0.95, 0, 0]", "grasp: [0.95, 0]")
    assert "M002" in codes(ws.load("domain.pddl", "fetch.pddl"))  # the schema's


def test_a_grasp_that_holds_the_box_apart_is_m015(workspace) -> None:
    ws = workspace.copy("fetch").edit("fetch.yaml", "grasp: [0.95, 0, 0]", "grasp: [1.2, 0, 0]")
    result = ws.load("domain.pddl", "fetch.pddl")
    assert codes(result) == ["M015"]
    assert "does not touch `r1`" in result.diagnostics[0].message


def test_fmt_keeps_the_example_as_it_is(capsys) -> None:
    assert main(["fmt", "--check", *(str(FETCH / n) for n in (
        "domain.pddl", "fetch.pddl", "fetch-chair.pddl"))]) == 0


# ------------------------------------------------------------------ the body and UP


@pytest.fixture(scope="module")
def fetch():
    get_environment().credits_stream = None
    return lower_to_up(load(FETCH / "domain.pddl", [FETCH / "fetch.pddl"]).tasks[0])


def test_the_body_is_the_union_at_the_grasp(fetch) -> None:
    robot, box = fetch.objects["r1"], fetch.objects["b1"]
    body = moving_body(robot, (box,))
    union = shapely.Polygon(body.footprint)
    assert union.area == pytest.approx(0.25 + 2 * 0.15 * 0.05 + 1.2 * 0.3 - 0.05 * 0.1)
    assert union.bounds == pytest.approx((-0.25, -0.25, 1.55, 0.25))
    assert moving_body(robot) == geometry(robot)


def test_a_grasp_away_from_the_carrier_is_refused(fetch) -> None:
    box = geometry(fetch.objects["b1"])
    with pytest.raises(ValueError, match="touch its carrier"):  # as M015 says at lint
        carrying_body(geometry(fetch.objects["r1"]),
                      (type(box)(box.footprint, None, box.motion, (3.0, 0.0, 0.0)),))


def test_the_cache_key_tells_the_bodies_apart(fetch) -> None:
    robot, box = fetch.objects["r1"], fetch.objects["b1"]
    alone = MotionQuery("r1", moving_body(robot), (2.0, 4.5, 0.0), ((8.5, 3.0, 0.0),))
    carrying = MotionQuery("r1", moving_body(robot, (box,)), alone.start, alone.waypoints)
    assert alone.key() != carrying.key()


def test_the_carried_movables_sit_beside_the_waypoints(fetch) -> None:
    (constraint,) = fetch.problem.action("carry").motion_constraints
    assert [str(c) for c in carried_of(constraint)] == ["b"]
    (move,) = fetch.problem.action("move").motion_constraints
    assert carried_of(move) == ()
    clone = fetch.problem.clone()
    (cloned,) = clone.action("carry").motion_constraints
    assert [str(c) for c in carried_of(cloned)] == ["b"]


def wide_box_blocked(objects) -> GroundExplanation:
    """r1 could not go from kp to kd carrying b1."""
    return GroundExplanation(objects["r1"], objects["kp"], (), frozenset({objects["kd"]}),
                             frozenset(), None, frozenset({objects["b1"]}))


def test_a_refinement_learned_carrying_does_not_forbid_the_empty_robot(fetch) -> None:
    em = fetch.problem.environment.expression_manager
    explanation = wide_box_blocked(fetch.objects)
    (move,) = fetch.problem.action("move").motion_constraints
    assert refinement(move, explanation, em) is None  # move never carries b1
    (carry,) = fetch.problem.action("carry").motion_constraints
    condition = refinement(carry, explanation, em)
    assert condition is not None and "b1" in str(condition)
    # and one learned with nothing carried says nothing about carrying b1
    empty = GroundExplanation(*[getattr(explanation, f) for f in (
        "movable", "start", "reached", "sigma", "omega", "starts")])
    assert refinement(carry, empty, em).is_true()


def test_the_carried_set_survives_the_refinements_file(fetch) -> None:
    explanation = wide_box_blocked(fetch.objects)
    document = json.loads(json.dumps(explanation_to_json(explanation)))
    assert document["carried"] == ["b1"]
    assert explanation_from_json(document, fetch.problem, 1) == explanation


def test_no_plan_cuts_a_carry_by_the_union_body(workspace) -> None:
    """kd moved near the right wall: the robot fits there, the box held ahead of it does
    not. The cut names carry's motions to kd, never move's."""
    ws = workspace.copy("fetch").edit("fetch.yaml", "kd: [8.5, 3.0, 0]", "kd: [10.6, 3.0, 0]")
    task = ws.load("domain.pddl", "fetch.pddl").tasks[0]
    problem = lower_to_up(task).problem
    prover = NoPlanProver(problem, MapParts(task.manifest.workspace))
    cut = prover.cut_motions()
    assert cut["carry_r1_b1_kp_kd"].why == "collides at target"
    assert cut["carry_r1_b1_kd_kp"].why == "collides at start"
    assert not any(name.startswith("move") for name in cut)


# ------------------------------------------------------------------ validate


def scraping_paths() -> dict:
    """The plan's motions by hand: the carry goes to the wall at y = 4.5, where the box
    (1.55 m ahead of the robot's centre) reaches into the wall and the robot does not,
    then down to the doorway and through it."""
    def line(a, b, steps):
        return [[a[0] + (b[0] - a[0]) * i / steps, a[1] + (b[1] - a[1]) * i / steps, 0.0]
                for i in range(steps + 1)]
    move = line((1.5, 1.5), (2.0, 4.5), 200)
    carry = line((2.0, 4.5), (5.3, 4.5), 200)[:-1] + line((5.3, 4.5), (5.3, 3.0), 100)[:-1] \
        + line((5.3, 3.0), (8.5, 3.0), 200)
    return {"1": {"action": "(move r1 s kp)", "paths": [move]},
            "3": {"action": "(carry r1 b1 kp kd)", "paths": [carry]}}


PLAN = "(move r1 s kp)\n(pick r1 b1 kp p1)\n(carry r1 b1 kp kd)\n(place r1 b1 kd d)\n"


def validate(capsys, ws) -> tuple[int, str]:
    ws.write("plan.txt", PLAN)
    ws.write("paths.json", json.dumps(scraping_paths()))
    status = main(["validate", *(str(ws.path(n)) for n in (
        "domain.pddl", "fetch.pddl", "plan.txt", "paths.json"))])
    return status, capsys.readouterr().out


def test_validate_rejects_a_carried_box_that_scrapes_a_wall(capsys, workspace) -> None:
    status, out = validate(capsys, workspace.copy("fetch"))
    assert status != 0
    assert "step 3 (carry r1 carrying b1)" in out and "collides with the map" in out


def test_the_same_path_without_the_box_is_valid(capsys, workspace) -> None:
    ws = workspace.copy("fetch").edit("domain.pddl", CARRY_FORM + "\n", "\n")
    status, out = validate(capsys, ws)
    assert status == 0, out


# ------------------------------------------------------------------ render


def test_render_draws_the_carried_box_on_its_carrier() -> None:
    task = load(FETCH / "domain.pddl", [FETCH / "fetch.pddl"]).tasks[0]
    steps = [line.strip("()").split() for line in PLAN.splitlines()]
    states, carries = plan_states(task, [(s[0], tuple(s[1:])) for s in steps])
    assert carries == {2: {"b1": "r1"}}
    riding = riders(states, carries)
    assert riding == [{}, {}, {}, {"b1": "r1"}, {}]  # from the carry until the place
    after_carry = ride(task, configuration_poses(task, states[3]), riding[3])
    assert after_carry["b1"] == pytest.approx((8.5 + 0.95, 3.0, 0.0))  # kd with the grasp
    placed = ride(task, configuration_poses(task, states[4]), riding[4])
    assert placed["b1"] == pytest.approx((9.6, 3.0, 0.0))  # put down at d


def test_render_writes_a_gif_of_a_carrying_plan(capsys, workspace) -> None:
    ws = workspace.copy("fetch")
    ws.write("plan.txt", PLAN)
    ws.write("paths.json", json.dumps(scraping_paths()))
    picture = ws.path("fetch.gif")
    assert main(["render", *(str(ws.path(n)) for n in ("domain.pddl", "fetch.pddl",
                                                        "plan.txt")),
                 "--paths", str(ws.path("paths.json")), "-o", str(picture)]) == 0
    assert picture.stat().st_size > 0


# ------------------------------------------------------------------ solving


def solve(capsys, tmp_path: Path, domain: Path, problem: Path, *extra: str) -> tuple:
    plan, paths = tmp_path / "plan", tmp_path / "paths.json"
    status = main(["solve", str(domain), str(problem), "--timeout", "120", *extra,
                   "--plan-file", str(plan), "--paths-file", str(paths)])
    return status, capsys.readouterr().out.splitlines(), plan, paths


@pytest.mark.slow
def test_fetch_solves_validates_and_renders(capsys, tmp_path: Path) -> None:
    domain, problem = FETCH / "domain.pddl", FETCH / "fetch.pddl"
    status, lines, plan, paths = solve(capsys, tmp_path, domain, problem)
    assert status == 0, lines
    assert "(carry r1 b1 kp kd)" in lines and "(place r1 b1 kd d)" in lines
    assert main(["validate", str(domain), str(problem), str(plan), str(paths)]) == 0
    assert capsys.readouterr().out.startswith("valid:")
    for picture in (tmp_path / "fetch.png", tmp_path / "fetch.gif"):
        assert main(["render", str(domain), str(problem), str(plan), "--paths", str(paths),
                     "-o", str(picture)]) == 0
        assert picture.stat().st_size > 0


@pytest.mark.slow
@pytest.mark.parametrize("planner", ["tamer", "tampest"])
def test_held_across_the_box_does_not_pass_but_the_robot_alone_does(
        capsys, tmp_path: Path, workspace, planner: str) -> None:
    """The failed carry is learned for the robot carrying b1 only: the robot then puts the
    box down and goes through the doorway alone."""
    ws = workspace.copy("fetch").edit("fetch.yaml", "grasp: [0.95, 0, 0]", SIDEWAYS)
    ws.edit("fetch.pddl", "(hand-empty r1)", "(holding r1 b1)")
    ws.edit("fetch.pddl", "(= (pose r1) s)", "(= (pose r1) kp)")
    ws.edit("fetch.pddl", "(:goal (= (box-pose b1) d))", "(:goal (= (pose r1) kd))")
    status, lines, _, _ = solve(capsys, tmp_path, ws.path("domain.pddl"),
                                ws.path("fetch.pddl"), "--motion-timeout", "2",
                                "--planner", planner)
    assert status == 0, lines
    assert "(place r1 b1 kp p1)" in lines and "(move r1 kp kd)" in lines


def test_pddlstream_streams_take_the_carried_box_as_an_input(tmp_path: Path) -> None:
    assert main(["convert", str(FETCH / "domain.pddl"), str(FETCH / "fetch.pddl"), "--to",
                 "pddlstream", "-o", str(tmp_path / "ps")]) == 0
    stream = (tmp_path / "ps" / "stream.pddl").read_text()
    assert ":inputs (?m ?c0 ?q0 ?q1)" in stream and "(box ?c0)" in stream
    domain = (tmp_path / "ps" / "domain.pddl").read_text()
    assert "(motion-carry-1 ?r ?b ?from ?to ?t3)" in domain
    assert "(not (holding ?r ?o))" in domain  # the held box is no obstacle
    assert "'grasp': [0.95, 0.0, 0.0]" in (tmp_path / "ps" / "problem.py").read_text()


@pytest.mark.slow
@pytest.mark.skipif(missing_pddlstream() is not None, reason="PDDLStream is not built")
def test_pddlstream_carries_the_box_and_validate_accepts_it(tmp_path: Path, capsys) -> None:
    domain, problem = FETCH / "domain.pddl", FETCH / "fetch.pddl"
    status, lines, plan, paths = solve(capsys, tmp_path, domain, problem, "--planner",
                                       "pddlstream", "--timeout", "240")
    assert status == 0, lines
    assert "(carry r1 b1 kp kd)" in lines
    assert main(["validate", str(domain), str(problem), str(plan), str(paths)]) == 0


@pytest.mark.slow
def test_the_chair_in_the_doorway_is_carried_away_first(capsys, tmp_path: Path) -> None:
    domain, problem = FETCH / "domain.pddl", FETCH / "fetch-chair.pddl"
    status, lines, plan, paths = solve(capsys, tmp_path, domain, problem, "--timeout", "240")
    assert status == 0, lines
    steps = [line for line in lines if line.startswith("(")]
    assert steps.index("(pick r1 h1 kc c0)") < steps.index("(carry r1 b1 kp kd)")
    assert main(["validate", str(domain), str(problem), str(plan), str(paths)]) == 0


def test_carrying_in_a_3d_world_is_refused_at_lint(workspace) -> None:
    trimesh = pytest.importorskip("trimesh")
    ws = workspace.copy("fetch")
    trimesh.creation.box(extents=(10.0, 10.0, 0.1)).export(ws.path("floor.stl"))
    trimesh.creation.box(extents=(0.5, 0.5, 0.5)).export(ws.path("robot.stl"))
    trimesh.creation.box(extents=(1.2, 0.3, 0.3)).export(ws.path("box.stl"))
    poses = {name: f"[{x}, {y}, 1, 0, 0, 0, 1]" for name, x, y in (
        ("s", 1.5, 1.5), ("kp", 2, 4.5), ("kd", 8.5, 3), ("p1", 3.1, 4.5), ("d", 9.6, 3))}
    ws.write("fetch.yaml", "version: 1\nworkspace: {mesh: floor.stl, bounds: [[0, 0, 0], "
             "[10, 10, 4]]}\ntypes:\n  box: {mesh: box.stl, grasp: [0.95, 0, 0, 0, 0, 0, 1]}\n"
             "objects:\n  r1: {mesh: robot.stl, motion: {model: se3}}\nconfigurations:\n"
             + "".join(f"  {name}: {pose}\n" for name, pose in poses.items()))
    result = ws.load("domain.pddl", "fetch.pddl")
    assert codes(result) == ["M015"]
    assert "2D maps only" in result.diagnostics[0].message
