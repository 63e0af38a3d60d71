"""The temporal task planner's view of a TAMP problem whose durative actions move things.

Each durative action with motions (`DurativeMotionAction`) becomes a plain UP durative action
with the same conditions and effects, and:

- a duration read from a static numeric fluent `motion_time_<action>(parameters)` when the
  action lasts `(motion-time)`: every ground motion has its own value, a sound lower bound
  (the straight line and the turn at the speed limits) until its path is planned, then the
  path's time (`Durations`);
- each learned refinement as a condition over the closed interval [start, end]: a motion
  needs its way clear all the time it moves;
- for each pair of ground motions that may not overlap in time (their bodies meet), a lock
  held from start to end by ground copies of the two actions, which the lifted action
  leaves to them (`Exclusions`).

`snap_problem` is the plan's timeline as instantaneous actions, one for the start and one for
the end of each durative action, so UP's sequential simulator gives the state at each
happening: the motions are grounded in the states where their actions start.
"""

from __future__ import annotations

import itertools
from collections import OrderedDict
from dataclasses import dataclass, field

import unified_planning.model as upm
from unified_planning.model.effect import EffectKind
from unified_planning.plans import ActionInstance
from unified_planning.shortcuts import BoolType, RealType

from tampddl.abstraction.geometry import configuration, geometry
from tampddl.abstraction.problem import Refinements, motion_constraints
from tampddl.motion.timing import SpeedLimits, lower_bound

GroundKey = tuple[str, tuple[str, ...]]  # (action name, argument names)


def key_of(instance: ActionInstance) -> GroundKey:
    return instance.action.name, tuple(str(p) for p in instance.actual_parameters)


def speed_limits(movable: upm.Object) -> SpeedLimits | None:
    """The movable's speed limits from its motion spec; None without `max_speed`."""
    motion = geometry(movable).motion
    if motion is None or motion.max_speed is None:
        return None
    return SpeedLimits.for_model(motion.model, motion.max_speed, motion.max_turn_rate)


class TemporalRefusal(Exception):
    """A temporal problem the temporal meta-engine does not take, in one line."""


@dataclass
class Durations:
    """Each ground motion action's duration: its lower bound until a path is known."""

    known: dict[GroundKey, float] = field(default_factory=dict)

    def learn(self, key: GroundKey, seconds: float) -> bool:
        """True when the duration grew (the plan's schedule is then out of date)."""
        if seconds <= self.known.get(key, 0.0) + 1e-6:
            return False
        self.known[key] = seconds
        return True


@dataclass
class Exclusions:
    """Pairs of ground actions whose motions may not overlap in time."""

    pairs: list[tuple[GroundKey, GroundKey]] = field(default_factory=list)

    def add(self, first: GroundKey, second: GroundKey) -> bool:
        pair = tuple(sorted((first, second)))
        if pair in self.pairs:
            return False
        self.pairs.append(pair)
        return True

    def keys(self) -> set[GroundKey]:
        return {k for pair in self.pairs for k in pair}


class TemporalAbstraction:
    """The temporal task planner's problem in each iteration (lifted, with ground copies
    only for the actions that hold locks)."""

    def __init__(self, problem: upm.Problem):
        self.problem = problem
        self.em = problem.environment.expression_manager
        self.timed = [a for a in problem.actions if getattr(a, "motion_time_bound", None)]
        for action in problem.actions:
            if motion_constraints(action) and not isinstance(action, upm.DurativeAction):
                raise TemporalRefusal(f"`{action.name}` moves things at one instant; in a "
                                      "temporal problem every motion is a durative action's")
            self.require_parameters(action)
        self.duration_fluents = {
            a.name: upm.Fluent(f"motion_time_{a.name}", RealType(),
                               OrderedDict((p.name, p.type) for p in a.parameters),
                               problem.environment) for a in self.timed}
        self.bounds = {key: bound for a in self.timed for key, bound in self.lower_bounds(a)}

    def require_parameters(self, action) -> None:
        """A ground action's motion must be fixed by its arguments, so that its duration is
        a value of the duration fluent."""
        for constraint in motion_constraints(action):
            for expression in (constraint.movable, constraint.starting, *constraint.waypoints):
                promoted = self.em.auto_promote(expression)[0]
                if not (promoted.is_parameter_exp() or promoted.is_object_exp()):
                    raise TemporalRefusal(
                        f"`{action.name}`'s path reads `{promoted}`; a timed motion's movable, "
                        "start and waypoints must be parameters or objects")

    def ground_instances(self, action) -> list[tuple[upm.Object, ...]]:
        kinds = [list(self.problem.objects(p.type)) for p in action.parameters]
        return list(itertools.product(*kinds))

    def motion_objects(self, action, arguments) -> list[tuple[upm.Object, list[upm.Object]]]:
        """(movable, [start, waypoints...]) of each motion of a ground action."""
        binding = {p.name: a for p, a in zip(action.parameters, arguments)}

        def value(expression) -> upm.Object:
            promoted = self.em.auto_promote(expression)[0]
            if promoted.is_parameter_exp():
                return binding[promoted.parameter().name]
            return self.problem.object(promoted.object().name)

        return [(value(c.movable), [value(c.starting), *map(value, c.waypoints)])
                for c in motion_constraints(action)]

    def lower_bounds(self, action):
        """(ground key, duration lower bound) for every grounding of a timed action."""
        for arguments in self.ground_instances(action):
            bound = 0.0
            for movable, confs in self.motion_objects(action, arguments):
                limits = speed_limits(movable)
                if limits is None:
                    raise TemporalRefusal(f"`{movable.name}` has no max_speed, and "
                                          f"`{action.name}` lasts its motion's time")
                if not all(c.type.is_configuration_type() for c in confs):
                    break
                poses = [configuration(c) for c in confs]
                bound = max(bound, sum(lower_bound(a, b, limits)
                                       for a, b in zip(poses, poses[1:])))
            yield (action.name, tuple(a.name for a in arguments)), bound

    def duration(self, key: GroundKey, durations: Durations) -> float:
        return max(self.bounds.get(key, 0.0), durations.known.get(key, 0.0))

    # ------------------------------------------------------------ the planner's problem

    def for_planner(self, refinements: Refinements, durations: Durations,
                    exclusions: Exclusions):
        """The temporal problem to plan, and the map from its plans' actions back to the
        problem's."""
        abstract = self.problem.clone()
        abstract.name = f"{self.problem.name}-timed-abstract"
        abstract.clear_actions()
        for action in self.timed:
            fluent = self.duration_fluents[action.name]
            abstract.add_fluent(fluent, default_initial_value=0)
            for arguments in self.ground_instances(action):
                key = (action.name, tuple(a.name for a in arguments))
                abstract.set_initial_value(fluent(*arguments), self.duration(key, durations))
        locked = exclusions.keys()
        copies: dict[str, ActionInstance] = {}
        locks = self.lock_fluents(abstract, exclusions)
        for action in self.problem.actions:
            extra = refinements.preconditions(action, self.em)
            own = sorted(k for k in locked if k[0] == action.name)
            abstract.add_action(self.plain(action, extra, own))
            for k in own:
                copy, instance = self.ground_copy(action, k, extra, locks)
                abstract.add_action(copy)
                copies[copy.name] = instance
        return abstract, self.map_back(copies)

    def lock_fluents(self, abstract: upm.Problem, exclusions: Exclusions) -> dict:
        """GroundKey → the locks it holds (one Boolean fluent per excluded pair)."""
        held: dict[GroundKey, list] = {}
        for number, pair in enumerate(exclusions.pairs):
            lock = upm.Fluent(f"motion_lock_{number}", BoolType(), None,
                              self.problem.environment)
            abstract.add_fluent(lock, default_initial_value=True)
            for k in pair:
                held.setdefault(k, []).append(lock)
        return held

    def plain(self, action, extra: list, excluded: list[GroundKey]) -> upm.Action:
        """`action` without its motions, refined, and never one of its `excluded` ground
        instances (their copies hold the locks)."""
        if not isinstance(action, upm.DurativeAction):
            return action
        parameters = OrderedDict((p.name, p.type) for p in action.parameters)
        plain = upm.DurativeAction(action.name, parameters, action.environment)
        arguments = [plain.parameter(p.name) for p in action.parameters]
        self.copy_parts(action, plain, arguments, extra)
        for _, names in excluded:
            plain.add_condition(upm.StartTiming(), self.em.Not(self.em.And(*[
                self.em.Equals(parameter, self.problem.object(name))
                for parameter, name in zip(arguments, names)])))
        return plain

    def ground_copy(self, action, key: GroundKey, extra: list, locks: dict):
        """One ground instance of `action` as an action of its own that holds its locks."""
        objects = [self.problem.object(name) for name in key[1]]
        name = "_".join(["lock", action.name, *key[1]])
        copy = upm.DurativeAction(name, OrderedDict(), action.environment)
        self.copy_parts(action, copy, [self.em.ObjectExp(o) for o in objects], extra)
        for lock in locks.get(key, []):
            copy.add_condition(upm.StartTiming(), lock())
            copy.add_effect(upm.StartTiming(), lock(), False)
            copy.add_effect(upm.EndTiming(), lock(), True)
        return copy, ActionInstance(action, tuple(objects))

    def copy_parts(self, action, target, arguments: list, extra: list) -> None:
        """Duration, conditions, effects and the refinements of `action` on `target`, with
        the action's parameters replaced by `arguments`."""
        substitution = {self.em.ParameterExp(p): a for p, a in zip(action.parameters, arguments)}

        def put(expression):
            return self.em.auto_promote(expression)[0].substitute(substitution)

        if action.name in self.duration_fluents:
            target.set_fixed_duration(self.duration_fluents[action.name](*arguments))
        else:
            target.set_duration_constraint(action.duration.__class__(
                put(action.duration.lower), put(action.duration.upper),
                action.duration.is_left_open(), action.duration.is_right_open()))
        for interval, conditions in action.conditions.items():
            for condition in conditions:
                target.add_condition(interval, put(condition))
        whole = upm.ClosedTimeInterval(upm.StartTiming(), upm.EndTiming())
        for condition in extra:
            target.add_condition(whole, put(condition))
        for timing, effects in action.effects.items():
            for effect in effects:
                add_effect(target, timing, effect, put)

    @staticmethod
    def map_back(copies: dict[str, ActionInstance]):
        def back(instance: ActionInstance) -> ActionInstance:
            found = copies.get(instance.action.name)
            return found if found is not None else instance
        return back

    # ------------------------------------------------------------ the timeline

    def snap_problem(self) -> upm.Problem:
        """Each durative action as two instantaneous ones, `<name>__start` (its at-start
        conditions and effects) and `<name>__end` (at end), for simulating a timeline; the
        durations and over-all conditions are the validator's business."""
        snaps = self.problem.clone()
        snaps.clear_actions()
        for action in self.problem.actions:
            if not isinstance(action, upm.DurativeAction):
                snaps.add_action(action)
                continue
            for suffix, timing in (("start", upm.StartTiming()), ("end", upm.EndTiming())):
                snaps.add_action(self.snap(action, suffix, timing))
        return snaps

    def snap(self, action: upm.DurativeAction, suffix: str, timing) -> upm.InstantaneousAction:
        parameters = OrderedDict((p.name, p.type) for p in action.parameters)
        snap = upm.InstantaneousAction(f"{action.name}__{suffix}", parameters,
                                       action.environment)
        for interval, conditions in action.conditions.items():
            if interval.lower == timing and interval.upper == timing:
                for condition in conditions:
                    snap.add_precondition(condition)
        for effect in action.effects.get(timing, []):
            add_effect(snap, None, effect, lambda e: e)
        return snap


def add_effect(target, timing, effect, put) -> None:
    """One effect on `target` (at `timing` when it is durative), its parts through `put`."""
    arguments = (put(effect.fluent), put(effect.value), put(effect.condition), effect.forall)
    head = (timing,) if timing is not None else ()
    if effect.kind == EffectKind.INCREASE:
        target.add_increase_effect(*head, *arguments)
    elif effect.kind == EffectKind.DECREASE:
        target.add_decrease_effect(*head, *arguments)
    else:
        target.add_effect(*head, *arguments)


def is_temporal(problem: upm.Problem) -> bool:
    return bool(problem.timed_effects) or any(isinstance(a, upm.DurativeAction)
                                              for a in problem.actions)


def instantaneous_view(problem: upm.Problem) -> upm.Problem:
    """A relaxation of a temporal problem for the proofs that no plan exists: each durative
    action as one instantaneous action with its at-start conditions, its motions and every
    effect it has, and each timed initial literal as an action that may happen at any time.
    Every plan of the problem is then, in its happenings' order, a plan of this one, so a
    goal this one cannot reach the problem cannot either."""
    from unified_planning.model.tamp import InstantaneousMotionAction

    view = problem.clone()
    view.clear_actions()
    view._timed_effects = {}
    for action in problem.actions:
        if not isinstance(action, upm.DurativeAction):
            view.add_action(action)
            continue
        parameters = OrderedDict((p.name, p.type) for p in action.parameters)
        kind = InstantaneousMotionAction if motion_constraints(action) else \
            upm.InstantaneousAction
        flat = kind(action.name, parameters, action.environment)
        for interval, conditions in action.conditions.items():
            if interval.lower == upm.StartTiming() and interval.upper == upm.StartTiming():
                for condition in conditions:
                    flat.add_precondition(condition)
        for effects in action.effects.values():
            for effect in effects:
                add_effect(flat, None, effect, lambda e: e)
        for constraint in motion_constraints(action):
            flat.add_motion_constraint(constraint)
        view.add_action(flat)
    for number, (timing, effects) in enumerate(problem.timed_effects.items()):
        literal = upm.InstantaneousAction(f"timed_literal_{number}", OrderedDict(),
                                          problem.environment)
        for effect in effects:
            add_effect(literal, None, effect, lambda e: e)
        view.add_action(literal)
    return view
