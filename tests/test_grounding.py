"""The grounder (`tampddl.abstraction.grounding`) against UP's, the refinements' prefilter
(`Abstraction.covered`), and TAMPEST's steps and lemmas copied by renaming against the
same formulas translated afresh: real UP, real z3, shipped and generated instances."""

from __future__ import annotations

from pathlib import Path

import pytest
import z3
from unified_planning.plans import ActionInstance
from unified_planning.shortcuts import (BoolType, Fluent, InstantaneousAction, Int,
                                        MinimizeActionCosts, Not, Object, Problem, UserType)

from tampddl.cli import main
from tampddl.frontend import load
from tampddl.lower.up import lower_to_up
from tampddl.abstraction.problem import Abstraction, Refinements, abstract_problem
from tampddl.abstraction.grounding import FastGrounder, fast_groundable, up_ground_problem
from tampddl.abstraction.refinements import GroundExplanation
from tampddl.solve.tampest.search import Tampest
from tampddl.solve.tampest.encoding import Encoding, all_of, implies

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
SHIPPED = [(EXAMPLES / "doors" / "domain.pddl", EXAMPLES / "doors" / f"doors-{n}.pddl")
           for n in (1, 2, 4)] + [
    (EXAMPLES / "design" / "doors-2.pddl", EXAMPLES / "design" / "doors-2.pddl"),
    (EXAMPLES / "maze" / "domain.pddl", EXAMPLES / "maze" / "problem.pddl")]


@pytest.fixture(scope="module")
def generated(tmp_path_factory) -> list[tuple[Path, Path]]:
    """The first two instances of each domain's small grid."""
    pairs = []
    for domain in ("doors", "maze", "delivery", "rovers"):
        folder = tmp_path_factory.mktemp(domain)
        assert main(["bench", "generate", domain, "--grid", "small", "-o", str(folder)]) == 0
        rows = (folder / "index.tsv").read_text().splitlines()[1:3]
        pairs += [(folder / "domain.pddl", folder / row.split("\t")[1]) for row in rows]
    return pairs


def lowered(domain: Path, problem: Path):
    return lower_to_up(load(domain, [problem]).tasks[0], define_costs=True).problem


def described(action) -> tuple:
    return (action.name, frozenset(action.preconditions),
            frozenset((e.fluent, e.value, e.condition, e.kind) for e in action.effects))


def assert_same_grounding(lifted: Problem) -> None:
    assert fast_groundable(lifted)
    theirs, their_map = up_ground_problem(lifted)
    ours, our_map = FastGrounder(lifted).run()
    assert [described(a) for a in ours.actions] == [described(a) for a in theirs.actions]
    assert str(ours.quality_metrics) == str(theirs.quality_metrics)
    for action in theirs.actions:
        mine = ActionInstance(ours.action(action.name))
        assert str(our_map(mine)) == str(their_map(ActionInstance(action)))


def test_same_ground_actions_as_up_on_the_examples() -> None:
    for domain, problem in SHIPPED:
        assert_same_grounding(abstract_problem(lowered(domain, problem), Refinements()))


def test_same_ground_actions_as_up_on_generated_instances(generated) -> None:
    for domain, problem in generated:
        assert_same_grounding(abstract_problem(lowered(domain, problem), Refinements()))


def switches() -> Problem:
    """Static predicates that prune parameters (one object by two of them), a precondition
    that simplifies to false on some groundings, and action costs by parameter."""
    light, room = UserType("light"), UserType("room")
    on = Fluent("on", BoolType(), l=light)
    wired = Fluent("wired", BoolType(), l=light, r=room)
    lit = Fluent("lit", BoolType(), r=room)
    switch = InstantaneousAction("switch", l=light, r=room)
    switch.add_precondition(wired(switch.l, switch.r))
    switch.add_precondition(lit(switch.r))
    switch.add_precondition(Not(on(switch.l)))
    switch.add_effect(on(switch.l), True)
    problem = Problem("switches")
    for fluent in (on, wired, lit):
        problem.add_fluent(fluent, default_initial_value=False)
    problem.add_action(switch)
    lights = [Object(f"l{i}", light) for i in range(3)]
    rooms = [Object(f"k{i}", room) for i in range(3)]
    problem.add_objects(lights + rooms)
    problem.set_initial_value(wired(lights[0], rooms[0]), True)
    problem.set_initial_value(wired(lights[1], rooms[1]), True)
    problem.set_initial_value(lit(rooms[0]), True)
    problem.add_goal(on(lights[0]))
    problem.add_quality_metric(MinimizeActionCosts({switch: Int(2)}))
    return problem


def test_same_pruning_and_costs_as_up_on_static_predicates() -> None:
    problem = switches()
    assert_same_grounding(problem)
    ground, _ = FastGrounder(problem).run()
    assert [a.name for a in ground.actions] == ["switch_l0_k0"]  # k1 is not lit


@pytest.fixture(scope="module")
def rovers(generated) -> Abstraction:
    domain, problem = next(p for p in generated if "rovers" in p[1].name)
    return Abstraction(lowered(domain, problem), grounded=True)


def explanations(abstraction: Abstraction) -> list[GroundExplanation]:
    """Sampled and proven explanations for each rover from each of its first confs."""
    problem = abstraction.problem
    rovers = [o for o in problem.all_objects if o.type.name == "rover"]
    confs = [o for o in problem.all_objects if o.type.name == "waypoint"]
    doors = [o for o in problem.all_objects if o.type.name == "door"]
    door_confs = [o for o in problem.all_objects if o.type.name == "door-conf"]
    omega = frozenset({(doors[0], door_confs[0])})
    found = []
    for rover in rovers:
        for start in confs[:3]:
            sigma = frozenset(confs[3:5])
            found.append(GroundExplanation(rover, start, (), sigma, omega))
            found.append(GroundExplanation(rover, start, (), sigma, omega,
                                           frozenset({start, confs[-1]})))
    return found


def test_covered_leaves_out_only_actions_the_refinement_is_true_on(rovers) -> None:
    actions = rovers.ground[0].actions
    for explanation in explanations(rovers):
        covered = {a.name for a in rovers.covered(explanation)}
        assert 0 < len(covered) < len(actions)
        for action in actions:
            condition = rovers.ground_condition(action, explanation)
            assert action.name in covered or condition.is_true(), (action.name, explanation)
        assert any(not rovers.ground_condition(a, explanation).is_true()
                   for a in rovers.covered(explanation))


def tampest_encoding(abstraction: Abstraction) -> tuple[Tampest, Encoding]:
    tampest = Tampest.__new__(Tampest)  # only the parts the encoding needs
    tampest.problem, tampest.abstraction = abstraction.problem, abstraction
    ground = abstraction.ground[0]
    reads = {a.name: tampest.reads_of_motions(a) for a in ground.actions}
    return tampest, Encoding(ground, reads)


def equivalent(left: z3.BoolRef, right: z3.BoolRef) -> bool:
    solver = z3.Solver()
    solver.add(left != right)
    return solver.check() == z3.unsat


def test_a_renamed_step_is_the_step_translated_afresh(rovers) -> None:
    _, encoding = tampest_encoding(rovers)
    encoding.initial()
    steps = [encoding.step() for _ in range(3)]
    assert equivalent(all_of(steps[2]), all_of(encoding.transition(3)))
    assert not equivalent(all_of(steps[2]), all_of(encoding.transition(2)))


def test_renamed_lemmas_are_the_lemmas_translated_afresh(rovers) -> None:
    tampest, encoding = tampest_encoding(rovers)
    tampest.conditions = {}
    encoding.initial()
    for _ in range(3):
        encoding.step()
    for explanation in explanations(rovers)[:4]:
        conditions = Tampest.ground_conditions(tampest, explanation)
        assert conditions
        fresh = all_of([implies(encoding.chosen(3)[name], encoding.expression(c, 2))
                        for name, c in conditions.items()])
        assert equivalent(encoding.at_step(encoding.refinement(conditions), 3), fresh)


def test_plan_names_reads_exactly_the_actions_taken(rovers) -> None:
    _, encoding = tampest_encoding(rovers)
    encoding.initial()
    for _ in range(2):
        encoding.step()
    names = [a.name for a in encoding.actions]
    taken = [[names[0], names[-1]], [names[len(names) // 2]]]
    solver = z3.Solver()
    for t, chosen in enumerate(taken, 1):
        solver.add(*[var == (name in chosen) for name, var in encoding.chosen(t).items()])
    assert solver.check() == z3.sat
    assert encoding.plan_names(solver.model(), 2) == taken
