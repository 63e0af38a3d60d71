"""Topological refinements (the paper's section 3) as UP preconditions.

An explanation says: movable `r`, starting at `q_S` (and having passed `reached`), could not
reach any configuration in σ because of the obstacles ω (pairs of a movable and the
configuration it stood at). For each motion constraint m = ⟨e_r, e_qS, waypoints, O⟩ of an
action, the lifted refinement is the precondition

    e_r ≠ r ∨ e_qS ≠ q_S ∨ (a reached waypoint differs) ∨ ⋀_{q ∈ σ} e_next ≠ q
        ∨ ⋁_{⟨r', c'⟩ ∈ ω} ⋀_{⟨o, e_c⟩ ∈ O} (o ≠ r' ∨ e_c ≠ c')

where e_next is the waypoint that was not reached. A *proven* explanation (from a
disconnection proof, `motion/proofs.py`) holds from a whole set of starts S (the
configurations in the failed segment's start component), whatever came before: with e_i
the failed segment's start (e_qS, or the waypoint before e_next), its refinement is

    e_r ≠ r ∨ ⋀_{s ∈ S} e_i ≠ s ∨ ⋀_{q ∈ σ} e_next ≠ q ∨ ⋁_{⟨r', c'⟩ ∈ ω} (...)

and it is a fact at every motion time limit. UP keys obstacles by object, so the inner
conjunction keeps only the entry of r' (the others are true), and an ω member that m does
not list as an obstacle makes the whole refinement true: m's motion is not the one explained.
"""

from __future__ import annotations

from dataclasses import dataclass

import unified_planning.model as upm

from tampddl.abstraction.carried import carried_of
from tampddl.abstraction.obstacle_conditions import conditions_of


@dataclass(frozen=True)
class GroundExplanation:
    """Why one ground motion failed, in terms of the UP problem's objects."""

    movable: upm.Object
    start: upm.Object
    reached: tuple[upm.Object, ...]  # waypoints passed before the failing segment
    sigma: frozenset[upm.Object]  # unreachable configurations, the failing target among them
    omega: frozenset[tuple[upm.Object, upm.Object]]  # (obstacle, its configuration)
    # proven: the starts of the failed segment it holds from; None when sampled
    starts: frozenset[upm.Object] | None = None
    # what the movable carried (`:carry`): the explanation is about that body only
    carried: frozenset[upm.Object] = frozenset()

    @property
    def proven(self) -> bool:
        return self.starts is not None

    def words(self) -> str:
        """The explanation in one line, for reports."""
        passed = "".join(f" via {o.name}" for o in self.reached)
        names = sorted(o.name for o in self.sigma)
        targets = names[0] if len(names) == 1 else "any of " + ", ".join(names)
        blocking = " while " + ", ".join(f"{o.name} stands at {c.name}" for o, c in
                                         sorted(self.omega, key=str)) if self.omega else ""
        how = "proven from the map" if self.proven else "a search that failed"
        carrying = (" carrying " + ", ".join(sorted(o.name for o in self.carried))
                    if self.carried else "")
        return (f"{self.movable.name}{carrying} cannot go from {self.start.name}{passed} to "
                f"{targets}{blocking} ({how})")


def refinement(constraint, explanation: GroundExplanation, em) -> "upm.FNode | None":
    """The precondition that rules out `constraint`'s groundings that the explanation
    covers; None when no grounding of this constraint can be covered."""
    waypoints = list(constraint.waypoints)
    index = len(explanation.reached)
    if index >= len(waypoints) or not can_denote(constraint.movable, explanation.movable):
        return None  # no grounding of this constraint is the motion explained
    escape = [none_of(constraint.movable, {explanation.movable}, em)]
    other_body = carries_otherwise(constraint, explanation.carried, em)
    if other_body is None:
        return None  # this constraint never carries exactly that set
    escape += other_body
    if explanation.proven:
        origin = ([constraint.starting] + waypoints)[index]
        starts = [q for q in explanation.starts if can_denote(origin, q)]
        if not starts:
            return None
        escape.append(none_of(origin, starts, em))
    else:
        if not can_denote(constraint.starting, explanation.start):
            return None
        escape.append(none_of(constraint.starting, {explanation.start}, em))
        escape += [none_of(expr, {obj}, em) for expr, obj in zip(waypoints, explanation.reached)]
    escape.append(none_of(waypoints[index], explanation.sigma, em))
    escape.append(obstacles_moved(constraint, explanation, em))
    return em.Or(*escape).simplify()


def carries_otherwise(constraint, carried: frozenset, em) -> list | None:
    """Disjuncts that hold when the constraint's motion carries a set other than `carried`
    (a different body, which the explanation says nothing about); None when it can never
    carry exactly that set."""
    terms = carried_of(constraint)
    if len(terms) < len(carried):
        return None
    differs = [none_of(term, carried, em) for term in terms]
    differs += [em.And(*[em.Not(em.Equals(term, em.ObjectExp(c))) for term in terms])
                for c in sorted(carried, key=str)]
    return differs


def none_of(expression, objects, em) -> "upm.FNode":
    """`expression` is none of `objects` (decided at once for a constant, as on a ground
    action: building and simplifying the conjunction was most of the grounding time)."""
    if expression.is_object_exp():
        return em.Bool(expression.object() not in objects)
    return em.And(*[em.Not(em.Equals(expression, em.ObjectExp(q)))
                    for q in sorted(objects, key=str)])


def can_denote(expression, obj: upm.Object) -> bool:
    """Whether `expression` could evaluate to `obj` (its type admits obj's type)."""
    return obj.type.is_compatible(expression.type)


def obstacles_moved(constraint, explanation: GroundExplanation, em) -> "upm.FNode":
    """⋁ over ω: that obstacle is not where it was when the motion failed, or (a
    conditional obstacle) it is no obstacle to this motion because its condition is false."""
    obstacles = constraint.obstacles or {}
    conditions = conditions_of(constraint)
    disjuncts = []
    for obstacle, configuration in sorted(explanation.omega, key=str):
        pose = obstacles.get(obstacle)
        if pose is None:
            return em.TRUE()  # this constraint does not avoid that obstacle at all
        disjuncts.append(em.Not(em.Equals(pose, em.ObjectExp(configuration))))
        if obstacle in conditions:
            disjuncts.append(em.Not(conditions[obstacle]))
    return em.Or(*disjuncts)


# ------------------------------------------------------------------ files
# A refinements file is JSON: a list of
#   {"movable": "r1", "start": "s", "reached": [], "sigma": ["g"], "omega": [["d0", "c0"]]}
# and, for a proven one, "starts": ["s", "b0"] (the failed segment's starts it holds from),
# and, for a motion that carried movables, "carried": ["b1"]
# so that refinements learned in one run can be injected into plain PDDL for another planner.


class RefinementFileError(ValueError):
    pass


def load_refinements(path, problem: upm.Problem, sink) -> list[GroundExplanation] | None:
    """The explanations in a refinements file; None after an X002 diagnostic."""
    import json

    from tampddl.diagnostics import Span
    from tampddl.sources import InputRefused, read_input_text

    try:
        data = json.loads(read_input_text(path, "utf-8"))
        return explanations_from_json(data, problem)
    except InputRefused as refused:
        sink.add(path, None, "X002", f"cannot read the refinements file: {refused.reason}")
    except OSError as error:
        sink.add(path, None, "X002", f"cannot read the refinements file: {error.strerror}")
    except json.JSONDecodeError as error:
        sink.add(path, Span.point(error.lineno, error.colno), "X002",
                 f"not JSON: {error.msg}")
    except RefinementFileError as error:
        sink.add(path, Span.point(1, 1), "X002", str(error))
    return None


def explanation_to_json(explanation: GroundExplanation) -> dict:
    document = {"movable": explanation.movable.name, "start": explanation.start.name,
                "reached": [o.name for o in explanation.reached],
                "sigma": sorted(o.name for o in explanation.sigma),
                "omega": sorted([o.name, c.name] for o, c in explanation.omega)}
    if explanation.proven:
        document["starts"] = sorted(o.name for o in explanation.starts)
    if explanation.carried:
        document["carried"] = sorted(o.name for o in explanation.carried)
    return document


def explanations_from_json(data, problem: upm.Problem) -> list[GroundExplanation]:
    if not isinstance(data, list):
        raise RefinementFileError("expected a JSON list of refinements")
    return [explanation_from_json(item, problem, n) for n, item in enumerate(data, 1)]


def explanation_from_json(item, problem: upm.Problem, n: int) -> GroundExplanation:
    keys = {"movable", "start", "reached", "sigma", "omega"}
    if not isinstance(item, dict) or not keys <= set(item) <= keys | {"starts", "carried"}:
        raise RefinementFileError(f"refinement {n}: expected the keys "
                                  + ", ".join(sorted(keys)) + " (and `starts` if proven)")

    def obj(name):
        if not isinstance(name, str) or not problem.has_object(name):
            raise RefinementFileError(f"refinement {n}: `{name}` is not an object")
        return problem.object(name)

    try:
        omega = frozenset((obj(o), obj(c)) for o, c in item["omega"])
        starts = item.get("starts")
        return GroundExplanation(obj(item["movable"]), obj(item["start"]),
                                 tuple(obj(o) for o in item["reached"]),
                                 frozenset(obj(o) for o in item["sigma"]), omega,
                                 None if starts is None else frozenset(obj(o) for o in starts),
                                 frozenset(obj(o) for o in item.get("carried", ())))
    except (TypeError, ValueError) as error:
        if isinstance(error, RefinementFileError):
            raise
        raise RefinementFileError(f"refinement {n}: {error}") from None
