"""Proofs that no plan exists, whatever the task planner: what the geometry alone decides,
combined with the task's relaxed reachability.

A ground motion is impossible when one of its configurations has the body in collision with
the fixed map, or when two consecutive ones lie in different components of the fixed map's
free space for the body (the disconnection proofs' sound over-approximation, with every
movable obstacle removed: obstacles only take space away; `motion/parts.py`). The actions
with such a motion are left out, the proven refinements learned so far are added to the
others, and if the goal is then unreachable even under the relaxation (`relaxed.py`), no
plan exists: the answer is a proof, and `NoPlanProof.lines` says why in words. Nothing here
is a search: it costs a grounding (once per run) and one labelling of the map per body.
The engines ask through `solve/no_plan.py`; `lint` through `goal_findings`.
"""

from __future__ import annotations

import time
from dataclasses import asdict, dataclass, field

import unified_planning.model as upm

from tampddl.abstraction.carried import carried_of
from tampddl.abstraction.problem import Abstraction, Refinements
from tampddl.abstraction.relaxed import (NotRelaxable, Reachability, conjuncts,
                                         relaxed_reachability)

# -- the report, in names only (it crosses process boundaries and goes into JSON) ------

SHOWN = 5  # actions or configurations named per line of a report


@dataclass
class CutMotion:
    """A motion of a ground action that the fixed map rules out, and why."""

    action: str
    movable: str
    start: str
    target: str
    why: str  # "collides at start", "collides at target", "walled off"


@dataclass
class UnreachableGoal:
    goal: str
    achievers: int  # ground actions with an effect on the goal's fluent
    cut: list[CutMotion] = field(default_factory=list)  # of them, ruled out by the map
    blocked: list[str] = field(default_factory=list)  # the others: a precondition never true


@dataclass
class NoPlanProof:
    """Why no plan exists: names only (it crosses process boundaries and goes into JSON)."""

    goals: list[UnreachableGoal]
    reachable: dict[str, list[str]]  # movable → the configurations its motions can use
    colliding: dict[str, list[str]]  # movable → configurations where it hits the fixed map
    parts: dict[str, dict[str, int]]  # movable → configuration → component (0: collides)
    poses: dict[str, list[float]]  # configuration → its coordinates
    refinements: int  # proven refinements in force
    seconds: float = 0.0
    # movable → component → the box (x0, y0, x1, y1) in metres of its cells
    extents: dict[str, dict[str, list[float]]] = field(default_factory=dict)

    def message(self) -> str:
        goals = ", ".join(g.goal for g in self.goals[:SHOWN])
        source = "the map" if self.parts else "the task"
        return (f"unsolvable (proven from {source}, whatever the task planner): "
                f"no plan makes {goals} true")

    def lines(self) -> list[str]:
        """The report in words, a line per fact."""
        lines = [self.message()]
        for movable, names in self.colliding.items():
            for name in names[:SHOWN]:
                lines.append(f"  {movable} collides with the fixed map at {name} "
                             f"{self.pose_text(name)}: no motion of it starts or ends there")
        for goal in self.goals:
            lines += self.goal_lines(goal)
        if self.refinements:
            lines.append(f"  with the {self.refinements} motion refinement(s) proven so far")
        return lines

    def goal_lines(self, goal: UnreachableGoal) -> list[str]:
        if goal.achievers == 0:
            return [f"  goal {goal.goal}: no action makes it true, and it is false at the start"]
        lines = [f"  goal {goal.goal}: none of the {goal.achievers} action(s) that make it "
                 "true can ever apply:"]
        walled = [c for c in goal.cut if c.why == "walled off"]
        for movable in sorted({c.movable for c in walled}):
            count = sum(c.movable == movable for c in walled)
            reached = self.reachable.get(movable, [])
            parts = self.parts.get(movable, {})
            reached_parts = {parts.get(name) for name in reached}
            far = sorted({end for c in walled if c.movable == movable
                          for end in (c.start, c.target)
                          if end not in reached and parts.get(end) not in reached_parts})
            lines.append(f"    {count} of them move {movable}, and the fixed map walls "
                         f"{names_text(far) or 'their configurations'} off from every "
                         f"configuration {movable} can reach ({names_text(reached) or 'none'}):"
                         " no path joins them, wherever the movable obstacles stand")
            lines += [f"      {line}" for line in self.enclosures(movable, far)]
        for cut in goal.cut:
            if cut.why != "walled off":
                where = cut.start if cut.why == "collides at start" else cut.target
                lines.append(f"    {cut.action}: {cut.movable} collides with the fixed map at "
                             f"{where}")
        for text in goal.blocked[:SHOWN]:
            lines.append(f"    {text}")
        return lines

    def enclosures(self, movable: str, names: list[str]) -> list[str]:
        """Where the walls that close the walled-off configurations' parts stand."""
        parts = self.parts.get(movable, {})
        lines = []
        for part in sorted({parts[n] for n in names if parts.get(n)}):
            box = self.extents.get(movable, {}).get(str(part))
            inside = [n for n in names if parts.get(n) == part]
            if box:
                lines.append(f"walls enclose {names_text(inside)}: there {movable} can only be "
                             f"within x {box[0]:g} to {box[2]:g} m, y {box[1]:g} to {box[3]:g} m")
        return lines

    def pose_text(self, name: str) -> str:
        pose = self.poses.get(name)
        return "(" + ", ".join(f"{v:g}" for v in pose) + ")" if pose else ""

    def document(self) -> dict:
        return asdict(self)


def names_text(names: list[str]) -> str:
    shown = ", ".join(names[:SHOWN])
    return shown + (f" and {len(names) - SHOWN} more" if len(names) > SHOWN else "")


class NoPlanProver:
    """Proofs for one problem; the grounding and the map's parts are computed once."""

    def __init__(self, problem: upm.Problem, geometry,
                 abstraction: Abstraction | None = None):
        """`geometry` answers `fixed_map_part(movable, configuration[, carried])` (the solve's motion
        oracle, or `geometry.MapParts`); without that method, only the task decides."""
        from tampddl.abstraction.temporal import instantaneous_view, is_temporal

        if is_temporal(problem):  # proven on a relaxation that every timed plan fits
            problem, abstraction = instantaneous_view(problem), None
        self.problem, self.geometry = problem, geometry
        self._abstraction = abstraction if abstraction is not None and \
            abstraction.ground is not None else None
        self._cut: dict[str, CutMotion] | None = None
        self.parts: dict[tuple[upm.Object, upm.Object], int | None] = {}
        # the same for a movable with what it carries: another body, whose part numbers
        # are its own (the reports per movable read `parts` only)
        self.body_parts: dict[tuple, int | None] = {}
        self.seconds = 0.0  # spent proving, over every call
        self._written: dict[str, str] = {}

    @property
    def abstraction(self) -> Abstraction:
        if self._abstraction is None:
            self._abstraction = Abstraction(self.problem, grounded=True)
        return self._abstraction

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
                           self.seconds, self.extents())

    # -- the map -------------------------------------------------------------------------

    def cut_motions(self) -> dict[str, CutMotion]:
        """Ground action → the first of its motions the fixed map rules out (computed once:
        the map does not change)."""
        if self._cut is None:
            self._cut = {}
            for action in self.abstraction.ground[0].actions:
                for constraint in self.abstraction.ground_constraints(action):
                    found = self.cut_motion(self.written(action.name), constraint)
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
        parts = [self.part(movable, q, self.carried(constraint, movable)) for q in objects]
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

    def carried(self, constraint, movable: upm.Object) -> tuple[upm.Object, ...]:
        """What the motion carries, when the constraint names it: the parts are then the
        union body's (a larger body, so sound); else the mover's, which the union contains."""
        carried = carried_of(constraint)
        if not all(c.is_object_exp() for c in carried):
            return ()
        return tuple(dict.fromkeys(self.own(c.object()) for c in carried
                                   if c.object().name != movable.name))

    def part(self, movable: upm.Object, configuration: upm.Object,
             carried: tuple[upm.Object, ...] = ()) -> int | None:
        known, key = ((self.body_parts, (movable, configuration, carried)) if carried
                      else (self.parts, (movable, configuration)))
        if key not in known:
            ask = getattr(self.geometry, "fixed_map_part", None)
            known[key] = (None if ask is None else ask(movable, configuration, carried)
                          if carried else ask(movable, configuration))
        return known[key]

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
                    found.blocked.append(f"{self.written(action.name)}: {never} is never true")
        return found

    def written(self, ground_name: str) -> str:
        """A ground action as a plan writes it, `(push r1 parcel pc ch0 ch1)`."""
        found = self._written.get(ground_name)
        if found is None:
            binding = self.abstraction.binding(self.abstraction.ground_actions[ground_name])
            arguments = [str(binding.substitution[self.abstraction.em.ParameterExp(p)])
                         for p in binding.original.parameters]
            found = self._written[ground_name] = \
                "(" + " ".join([binding.original.name, *arguments]) + ")"
        return found

    def reachable(self, reach: Reachability, cut: dict[str, CutMotion]) -> dict[str, list[str]]:
        """Movable → where it starts and the configurations of the motions that can apply
        (by name)."""
        found: dict[str, set[str]] = {m: set(c) for m, c in self.starts().items()}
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

    def extents(self) -> dict[str, dict[str, list[float]]]:
        """Movable → part → the box of its cells, for every part a configuration is in."""
        ask = getattr(self.geometry, "part_extent", None)
        found: dict[str, dict[str, list[float]]] = {}
        if ask is None:
            return found
        for (movable, configuration), part in self.parts.items():
            boxes = found.setdefault(movable.name, {})
            if part and str(part) not in boxes:
                box = ask(movable, configuration)
                if box is not None:
                    boxes[str(part)] = [round(float(v), 2) for v in box]
        return found

    def starts(self) -> dict[str, set[str]]:
        """Movable → the configurations the initial state puts it at: an object fluent of
        the movable whose value is a configuration (`(= (pose r1) s)`), or a true predicate
        of both (`(at r1 s)`)."""
        movables = {m.name for m, _ in self.parts}
        configurations = {c.name for _, c in self.parts}
        found: dict[str, set[str]] = {}
        for fluent_exp, value in self.problem.initial_values.items():
            names = [a.object().name for a in fluent_exp.args if a.is_object_exp()]
            if value.is_object_exp() and value.object().name in configurations:
                at = {value.object().name}
            elif value.is_true():
                at = {n for n in names if n in configurations}
            else:
                continue
            for name in names:
                if name in movables:
                    found.setdefault(name, set()).update(at)
        return found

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
    planner (the proof above, with no refinements, collisions by the proofs' disc only):
    `lint` says before `solve` searches."""
    from tampddl.abstraction.geometry import MapParts
    from tampddl.check import task as t
    from tampddl.diagnostics import DiagnosticSink

    if task.manifest is None or task.manifest.workspace is None:
        return []
    proof = NoPlanProver(problem, MapParts(task.manifest.workspace, exact=False)).prove()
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
    """The report's lines on one goal as one message (the first two reasons)."""
    first, *reasons = proof.goal_lines(goal)
    why = first.split(": ", 1)[1].rstrip(":")
    if reasons:
        why += ": " + "; ".join(line.strip() for line in reasons[:2])
    return f"no plan can reach the goal `{goal.goal}`: {why}"


def flat_conjuncts(formula, and_type) -> list:
    if isinstance(formula, and_type):
        return [c for part in formula.parts for c in flat_conjuncts(part, and_type)]
    return [formula]

