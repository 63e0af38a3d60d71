"""Proofs that no plan exists, whatever the task planner: what the geometry alone decides,
combined with the task's relaxed reachability.

A ground motion is impossible when one of its configurations has the body in collision with
the fixed map, or when two consecutive ones lie in different components of the fixed map's
free space for the body (the disconnection proofs' sound over-approximation, with every
movable obstacle removed: obstacles only take space away). The actions with such a motion
are left out, the proven refinements learned so far are added to the others, and if the
goal is then unreachable even under the relaxation (`abstraction/relaxed.py`), no plan
exists: the answer is a proof, and the report says why in words (`NoPlanProof.lines`).
Nothing here is a search: it costs a grounding (once per run) and one labelling of the map
per body.
"""

from __future__ import annotations

import time

import unified_planning.model as upm

from tampddl.abstraction.problem import Abstraction, Refinements
from tampddl.abstraction.relaxed import (NotRelaxable, Reachability, conjuncts,
                                         relaxed_reachability)
from tampddl.solve.result import (CutMotion, MotionOracle, NoPlanProof, Outcome, SolveResult,
                                  Statistics, UnreachableGoal)

SHARE = 0.1  # after the first, proofs are tried while they took at most this share of a run


class NoPlanProver:
    """Proofs for one problem; the grounding and the map's parts are computed once."""

    def __init__(self, problem: upm.Problem, oracle: MotionOracle,
                 abstraction: Abstraction | None = None):
        self.problem, self.oracle = problem, oracle
        self._abstraction = abstraction if abstraction is not None and \
            abstraction.ground is not None else None
        self._cut: dict[str, CutMotion] | None = None
        self.parts: dict[tuple[upm.Object, upm.Object], int | None] = {}
        self.seconds = 0.0  # spent proving, over every call

    @property
    def abstraction(self) -> Abstraction:
        if self._abstraction is None:
            self._abstraction = Abstraction(self.problem, grounded=True)
        return self._abstraction

    def check(self, statistics: Statistics, refinements: Refinements | None = None,
              elapsed: float = 0.0) -> SolveResult | None:
        """For an engine: the unsolvable result when a proof holds, else None. After the
        first check, one is only tried while proofs took at most `SHARE` of the `elapsed`
        seconds of the run (they are cheap, but not free on a large grounding)."""
        if statistics.no_plan_checks and self.seconds > SHARE * max(elapsed, 1.0):
            return None
        before = self.seconds
        proof = self.prove(refinements)
        statistics.no_plan_checks += 1
        statistics.no_plan_check_time += self.seconds - before
        if proof is None:
            return None
        return SolveResult(Outcome.UNSOLVABLE, message=proof.message(), proof=proof)

    def prove(self, refinements: Refinements | None = None) -> NoPlanProof | None:
        """A proof that no plan exists under the proven `refinements` (and the map), or None
        when the relaxation finds the goal reachable or cannot be applied."""
        began = time.monotonic()
        try:
            return self._prove(refinements)
        except (NotRelaxable, ValueError, KeyError, NotImplementedError):
            return None  # features the relaxation cannot follow: no proof, not an error
        finally:
            self.seconds += time.monotonic() - began

    def _prove(self, refinements: Refinements | None) -> NoPlanProof | None:
        proven = Refinements([e for e in (refinements.explanations if refinements else [])
                              if e.proven])
        ground, _ = self.abstraction.for_planner(proven)
        cut = self.cut_motions()
        reach = relaxed_reachability(ground, set(cut))
        unreachable = reach.unreachable_goals(ground.goals)
        if not unreachable:
            return None
        goals = [self.unreachable_goal(g, ground, cut, reach) for g in unreachable]
        return NoPlanProof(goals, self.reachable(reach, cut), self.colliding(),
                           self.parts_by_movable(), self.poses(), len(proven.explanations),
                           self.seconds)

    # -- the map -------------------------------------------------------------------------

    def cut_motions(self) -> dict[str, CutMotion]:
        """Ground action → the first of its motions the fixed map rules out (computed once:
        the map does not change)."""
        if self._cut is None:
            self._cut = {}
            for action in self.abstraction.ground[0].actions:
                for constraint in self.abstraction.ground_constraints(action):
                    found = self.cut_motion(action.name, constraint)
                    if found is not None:
                        self._cut[action.name] = found
                        break
        return self._cut

    def cut_motion(self, action: str, constraint) -> CutMotion | None:
        points = [constraint.starting, *constraint.waypoints]
        if not constraint.movable.is_object_exp() or \
                not all(p.is_object_exp() for p in points):
            return None  # which movable or configuration is only known when planning
        movable = self.own(constraint.movable.object())
        objects = [self.own(p.object()) for p in points]
        parts = [self.part(movable, q) for q in objects]
        if parts[0] == 0:
            return CutMotion(action, movable.name, objects[0].name, objects[-1].name,
                             "collides at start")
        for k in range(1, len(parts)):
            if parts[k] == 0:
                return CutMotion(action, movable.name, objects[0].name, objects[k].name,
                                 "collides at target")
            if parts[k - 1] is not None and parts[k] is not None and parts[k - 1] != parts[k]:
                return CutMotion(action, movable.name, objects[k - 1].name, objects[k].name,
                                 "walled off")
        return None

    def own(self, obj: upm.Object) -> upm.Object:
        """The problem's own object of that name: UP shares one expression per object name
        and type in an environment, so an expression may hold the object of an earlier
        problem with other coordinates (several problems are checked in one process)."""
        return self.problem.object(obj.name)

    def part(self, movable: upm.Object, configuration: upm.Object) -> int | None:
        key = (movable, configuration)
        if key not in self.parts:
            ask = getattr(self.oracle, "fixed_map_part", None)
            self.parts[key] = ask(movable, configuration) if ask is not None else None
        return self.parts[key]

    # -- the report ----------------------------------------------------------------------

    def unreachable_goal(self, goal: upm.FNode, ground: upm.Problem,
                         cut: dict[str, CutMotion], reach: Reachability) -> UnreachableGoal:
        read = fluent_expressions(goal)
        achievers = [a for a in ground.actions if any(writes(e.fluent, read) for e in a.effects)]
        found = UnreachableGoal(str(goal), len(achievers))
        for action in achievers:
            if action.name in cut:
                found.cut.append(cut[action.name])
            else:
                never = next((c for c in action.preconditions if not reach.can_hold(c)), None)
                if never is not None:
                    found.blocked.append(f"{action.name}: {never} is never true")
        return found

    def reachable(self, reach: Reachability, cut: dict[str, CutMotion]) -> dict[str, list[str]]:
        """Movable → the configurations of the motions that can apply (by name)."""
        found: dict[str, set[str]] = {}
        for action in reach.applied:
            if action.name in cut:
                continue
            for constraint in self.abstraction.ground_constraints(
                    self.abstraction.ground_actions[action.name]):
                if constraint.movable.is_object_exp():
                    names = found.setdefault(constraint.movable.object().name, set())
                    names.update(p.object().name for p in
                                 [constraint.starting, *constraint.waypoints]
                                 if p.is_object_exp())
        return {m: sorted(names) for m, names in sorted(found.items())}

    def colliding(self) -> dict[str, list[str]]:
        found: dict[str, list[str]] = {}
        for (movable, configuration), part in self.parts.items():
            if part == 0:
                found.setdefault(movable.name, []).append(configuration.name)
        return {m: sorted(names) for m, names in sorted(found.items())}

    def parts_by_movable(self) -> dict[str, dict[str, int]]:
        found: dict[str, dict[str, int]] = {}
        for (movable, configuration), part in self.parts.items():
            if part is not None:
                found.setdefault(movable.name, {})[configuration.name] = part
        return found

    def poses(self) -> dict[str, list[float]]:
        return {c.name: [float(v) for v in c.configuration] for _, c in self.parts
                if getattr(c, "configuration", None) is not None}


def writes(target: upm.FNode, read: list[upm.FNode]) -> bool:
    """Whether an effect on `target` can change one of the fluent expressions `read`."""
    if not all(a.is_constant() for a in target.args):
        return any(r.fluent() == target.fluent() for r in read)
    return any(r == target or (r.fluent() == target.fluent()
                               and not all(a.is_constant() for a in r.args)) for r in read)


def fluent_expressions(expression: upm.FNode) -> list[upm.FNode]:
    found = [expression] if expression.is_fluent_exp() else []
    for argument in expression.args:
        found += fluent_expressions(argument)
    return found


# -- lint ------------------------------------------------------------------------------


def goal_findings(task, problem: upm.Problem) -> list:
    """G003 at each goal conjunct that the fixed map alone makes unreachable, whatever the
    planner (the proof above, with no refinements): `lint` says before `solve` searches."""
    from tampddl.check import task as t
    from tampddl.diagnostics import DiagnosticSink
    from tampddl.solve.motion_oracle import UpMotionOracle

    workspace = task.manifest.workspace if task.manifest is not None else None
    oracle = UpMotionOracle(problem, given_workspace=workspace, exact_collisions=False)
    proof = NoPlanProver(problem, oracle).prove()
    if proof is None or not proof.parts:
        return []  # nothing the map decides (a task-level dead end is the planner's to say)
    written = flat_conjuncts(task.goal, t.AndF)
    lowered = [str(g) for g in conjuncts(problem.goals)]
    sink = DiagnosticSink()
    for goal in proof.goals:
        place = written[lowered.index(goal.goal)] if len(written) == len(lowered) and \
            goal.goal in lowered else task.goal
        sink.add(task.problem_file or task.domain_file, getattr(place, "span", None), "G003",
                 goal_finding(goal, proof))
    return sink.items


def goal_finding(goal: UnreachableGoal, proof: NoPlanProof) -> str:
    lines = proof.goal_lines(goal)[1:]
    why = "; ".join(line.strip() for line in lines[:2]) or "no action can make it true"
    return f"no plan can reach the goal `{goal.goal}`: {why}"


def flat_conjuncts(formula, and_type) -> list:
    if isinstance(formula, and_type):
        return [c for part in formula.parts for c in flat_conjuncts(part, and_type)]
    return [formula]

