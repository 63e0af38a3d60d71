"""The task planner's view of a TAMP problem: motion constraints hidden, refinements added.

Motion actions become ordinary instantaneous actions with the same parameters, conditions
and effects, plus one precondition per learned refinement. The abstract problem shares the
original's objects, fluents and initial state, so a plan for it names the same actions and
objects and maps back by name.
"""

from __future__ import annotations

from collections import OrderedDict
from dataclasses import dataclass, field
from typing import Iterable

import unified_planning.model as upm
from unified_planning.model.effect import EffectKind

from tampddl.abstraction.grounding import (add_ground_actions, ground_problem, has_parameters,
                                     substitute)
from tampddl.abstraction.carried import carried_of
from tampddl.abstraction.obstacle_conditions import conditions_of
from tampddl.abstraction.refinements import GroundExplanation, refinement


@dataclass
class Refinements:
    """Learned explanations; `preconditions` turns them into each action's extra conditions."""

    explanations: list[GroundExplanation] = field(default_factory=list)

    def add(self, explanation: GroundExplanation) -> bool:
        """False when it was known already (then the task planner learns nothing new)."""
        if explanation in self.explanations:
            return False
        self.explanations.append(explanation)
        return True

    def clear(self) -> None:
        """Drop the sampled explanations; proven ones hold at every motion time limit."""
        self.explanations = [e for e in self.explanations if e.proven]

    @property
    def all_proven(self) -> bool:
        """Every explanation in force is proven (so is none): a task planner's proof that
        no plan exists under them proves the problem unsolvable."""
        return all(e.proven for e in self.explanations)

    def preconditions(self, action, em) -> list[upm.FNode]:
        result = []
        for constraint in motion_constraints(action):
            for explanation in self.explanations:
                condition = refinement(constraint, explanation, em)
                if condition is not None and not condition.is_true():
                    result.append(condition)
        return result


def motion_constraints(action) -> list:
    return list(getattr(action, "motion_constraints", ()) or ())


def is_motion_problem(problem: upm.Problem) -> bool:
    return any(motion_constraints(a) for a in problem.actions)


def abstract_problem(problem: upm.Problem, refinements: Refinements) -> upm.Problem:
    """A copy of `problem` whose actions carry no motion constraints, refined."""
    abstract = problem.clone()
    abstract.name = f"{problem.name}-abstract"
    abstract.clear_actions()
    em = problem.environment.expression_manager
    for action in problem.actions:
        abstract.add_action(plain_action(action, refinements.preconditions(action, em)))
    return abstract


def plain_action(action, extra: Iterable[upm.FNode]) -> upm.InstantaneousAction:
    parameters = OrderedDict((p.name, p.type) for p in action.parameters)
    plain = upm.InstantaneousAction(action.name, parameters, action.environment)
    for condition in action.preconditions:
        plain.add_precondition(condition)
    for condition in extra:
        plain.add_precondition(condition)
    for effect in action.effects:
        add_effect(plain, effect)
    return plain


def add_effect(action: upm.InstantaneousAction, effect) -> None:
    arguments = (effect.fluent, effect.value, effect.condition, effect.forall)
    if effect.kind == EffectKind.INCREASE:
        action.add_increase_effect(*arguments)
    elif effect.kind == EffectKind.DECREASE:
        action.add_decrease_effect(*arguments)
    else:
        action.add_effect(*arguments)


@dataclass(frozen=True)
class GroundBinding:
    """A ground action's lifted original and the substitution of its parameters."""

    original: object
    substitution: dict


@dataclass(frozen=True)
class GroundConstraint:
    """A motion constraint's expressions on one ground action (what `refinement` reads)."""

    movable: upm.FNode
    starting: upm.FNode
    waypoints: list
    obstacles: dict
    obstacle_conditions: dict = field(default_factory=dict)  # see obstacle_conditions.py
    carried: tuple = ()  # see carried.py


class Abstraction:
    """The task planner's problem in each iteration, lifted or grounded.

    Grounded (the paper's ground refinement): the abstract problem is grounded once, and each
    refinement becomes, on every ground action, the condition it reduces to there, usually a
    single literal about an obstacle's pose, or nothing, or the removal of the action. A
    planner that splits disjunctive preconditions (Fast Downward's translator multiplies
    them out) then never sees a disjunction over parameters.
    """

    def __init__(self, problem: upm.Problem, grounded: bool):
        self.problem = problem
        self.em = problem.environment.expression_manager
        self.lifted = abstract_problem(problem, Refinements())
        self.ground = ground_problem(self.lifted) if grounded else None
        self._bindings: dict[str, GroundBinding] = {}
        # (ground action, explanation) → condition: explanations accumulate over iterations
        self._conditions: dict[tuple[str, GroundExplanation], upm.FNode] = {}
        self._constraints: dict[str, list[GroundConstraint]] = {}
        self._by_movable: dict | None = None
        self._promoted: dict[str, tuple] = {}  # lifted action → its motion expressions
        self._fixed: dict[upm.FNode, upm.FNode] = {}  # those without parameters, simplified
        self.ground_actions = {a.name: a for a in self.ground[0].actions} if grounded else {}

    def for_planner(self, refinements: Refinements):
        """The problem to plan, and the map from its plans' actions back to the lifted ones."""
        if self.ground is None:
            return abstract_problem(self.problem, refinements), None
        ground, _map_back = self.ground
        refined = ground.clone()
        refined.clear_actions()
        covered = [set(map(id, self.covered(e))) for e in refinements.explanations]
        actions = []
        for action in ground.actions:
            conditions = [self.ground_condition(action, e)
                          for e, among in zip(refinements.explanations, covered)
                          if id(action) in among]
            if not any(c.is_false() for c in conditions):
                actions.append(plain_action(action, [c for c in conditions if not c.is_true()]))
        add_ground_actions(refined, actions)
        return refined, self.map_back_by_name

    def binding(self, ground_action) -> GroundBinding:
        """Which lifted action with which arguments `ground_action` is (computed once)."""
        from unified_planning.plans import ActionInstance

        found = self._bindings.get(ground_action.name)
        if found is None:
            lifted = self.ground[1](ActionInstance(ground_action))
            original = self.problem.action(lifted.action.name)
            substitution = {self.em.ParameterExp(p): value
                            for p, value in zip(original.parameters, lifted.actual_parameters)}
            found = self._bindings[ground_action.name] = GroundBinding(original, substitution)
        return found

    def ground_condition(self, ground_action, explanation: GroundExplanation) -> upm.FNode:
        """The explanation's refinement on one ground action, simplified: true, false, or
        the literals it reduces to there."""
        key = (ground_action.name, explanation)
        if key not in self._conditions:
            parts = []
            for constraint in self.ground_constraints(ground_action):
                condition = refinement(constraint, explanation, self.em)
                if condition is not None:
                    parts.append(condition)
            self._conditions[key] = self.em.And(*parts).simplify()
        return self._conditions[key]

    def covered(self, explanation: GroundExplanation) -> list:
        """The ground actions on which the explanation's refinement may not be true: those
        with a motion of its movable from its start (when it failed on the first segment);
        on the others each `refinement` is true or None, decided by a constant."""
        actions = self.ground[0].actions
        index = self.by_movable()
        positions = sorted(index.get(explanation.movable, set()) | index.get(None, set()))
        return [actions[i] for i in positions
                if any(self.may_cover(c, explanation)
                       for c in self.ground_constraints(actions[i]))]

    def by_movable(self) -> dict:
        """Movable object (None: not a constant) → the positions of the ground actions
        with a motion of it (built once)."""
        if self._by_movable is None:
            self._by_movable = {}
            for position, action in enumerate(self.ground[0].actions):
                for constraint in self.ground_constraints(action):
                    movable = constraint.movable
                    key = movable.object() if movable.is_object_exp() else None
                    self._by_movable.setdefault(key, set()).add(position)
        return self._by_movable

    @staticmethod
    def may_cover(constraint: GroundConstraint, explanation: GroundExplanation) -> bool:
        movable, starting = constraint.movable, constraint.starting
        if movable.is_object_exp() and movable.object() != explanation.movable:
            return False
        if explanation.reached or not starting.is_object_exp():
            return True
        starts = explanation.starts if explanation.proven else {explanation.start}
        return starting.object() in starts

    def ground_constraints(self, ground_action) -> list["GroundConstraint"]:
        """The lifted action's motion constraints with this ground action's arguments
        substituted once (substituting every refinement instead was most of the time)."""
        found = self._constraints.get(ground_action.name)
        if found is None:
            binding = self.binding(ground_action)
            memo: dict = {}

            def ground(expression):
                fixed = self._fixed.get(expression)
                if fixed is not None:
                    return fixed
                return substitute(expression, binding.substitution, memo, self.em).simplify()

            found = self._constraints[ground_action.name] = [
                GroundConstraint(ground(movable), ground(starting), [ground(w) for w in waypoints],
                                 {o: ground(pose) for o, pose in obstacles.items()},
                                 {o: ground(c) for o, c in conditions.items()},
                                 tuple(ground(c) for c in carried))
                for movable, starting, waypoints, obstacles, conditions, carried
                in self.promoted(binding.original)]
        return found

    def promoted(self, lifted) -> tuple:
        """A lifted action's motion constraints as expressions (promoted once per action)."""
        found = self._promoted.get(lifted.name)
        if found is None:
            def promote(expression):
                promoted = self.em.auto_promote(expression)[0]
                if not has_parameters(promoted):  # e.g. an obstacle's pose: the same on all
                    self._fixed[promoted] = promoted.simplify()
                return promoted

            found = self._promoted[lifted.name] = tuple(
                (promote(c.movable), promote(c.starting), [promote(w) for w in c.waypoints],
                 {o: promote(pose) for o, pose in (c.obstacles or {}).items()},
                 {o: promote(condition) for o, condition in conditions_of(c).items()},
                 tuple(promote(carried) for carried in carried_of(c)))
                for c in motion_constraints(lifted))
        return found

    def map_back_by_name(self, instance):
        """The grounder's map knows its own action objects; refined copies differ only in
        their preconditions, so they are found by name."""
        from unified_planning.plans import ActionInstance

        ground, map_back = self.ground
        return map_back(ActionInstance(self.ground_actions[instance.action.name],
                                       instance.actual_parameters))
