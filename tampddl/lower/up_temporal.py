"""Durative actions and timed initial literals as UP 1.3's temporal classes.

The result is the problem UP's PDDLReader builds from the same files (tests/test_corpus.py
and tests/test_temporal.py compare them): `(over all φ)` is a condition on the open interval
(start, end); a duration `(= ?duration d)` is fixed, bounds make a DurationInterval, open
where the bound is strict. Beyond the reader: a missing lower bound is 0 (a duration is
never negative), and `?duration` inside a condition or effect is replaced by the fixed
duration (UP 1.3 has no expression for it, so with an interval it cannot be lowered).

A durative action with motions, `(over all (path ...))`, is a `DurativeMotionAction`: UP's
DurativeAction with the motion constraints beside it, as UP's InstantaneousMotionAction has
them. When its duration is `(motion-time)` the UP duration is only a placeholder (fixed 0):
the temporal engines read `motion_time_bound` and give each ground motion its time.
"""

from __future__ import annotations

from fractions import Fraction

import unified_planning.model as upm

from tampddl.check import task as t

EFFECT_TIMINGS = {t.START: upm.StartTiming, t.END: upm.EndTiming}


class DurativeMotionAction(upm.DurativeAction):
    """A durative action whose motions (UP `Waypoints`) happen over its whole interval;
    `motion_time_bound` is `=` or `>=` when `(motion-time)` bounds its duration."""

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self._motion_constraints: list = []
        self.motion_time_bound: str | None = None

    @property
    def motion_constraints(self) -> list:
        return self._motion_constraints

    def add_motion_constraint(self, constraint) -> None:
        self._motion_constraints.append(constraint)

    def clone(self) -> "DurativeMotionAction":
        copy = super().clone()  # UP's DurativeAction, then given the motion parts
        copy.__class__ = DurativeMotionAction
        copy._motion_constraints = list(self._motion_constraints)
        copy.motion_time_bound = self.motion_time_bound
        return copy


def condition_interval(when: str):
    if when == t.OVER_ALL:
        return upm.OpenTimeInterval(upm.StartTiming(), upm.EndTiming())
    return EFFECT_TIMINGS[when]()


class AtTime:
    """A durative action seen as one whose effects all happen at `timing`: the lowering's
    effect code (conditional, forall and numeric effects, action costs) serves both kinds."""

    def __init__(self, action: upm.DurativeAction, timing):
        self.action = action
        self.timing = timing

    def add_effect(self, *args) -> None:
        self.action.add_effect(self.timing, *args)

    def add_increase_effect(self, *args) -> None:
        self.action.add_increase_effect(self.timing, *args)

    def add_decrease_effect(self, *args) -> None:
        self.action.add_decrease_effect(self.timing, *args)


def lower_durative(lowerer, action: t.DurativeAction, up_action: upm.DurativeAction,
                   env: dict) -> None:
    """Duration, conditions and effects of one copy of `action` (`lowerer`: UpLowerer)."""
    fixed = fixed_duration(action)
    if action.motion_time_bound is not None:
        set_motion_time(lowerer, action, up_action)
        fixed = None
    elif fixed is not None:
        up_action.set_fixed_duration(lowerer.term(fixed, env))
    else:
        set_interval(lowerer, action, up_action, env)
    if fixed is None and not refuse_duration_uses(lowerer, action):
        return
    timed_env = {**env, t.DURATION: lowerer.term(fixed, env)} if fixed is not None else env
    for condition in action.conditions:
        up_action.add_condition(condition_interval(condition.when),
                                lowerer.formula(condition.formula, timed_env))
    for term in lowerer.guarded_cost_terms(action):
        guard = lowerer.guards[term.function.name]
        up_action.add_condition(upm.StartTiming(), lowerer.em.FluentExp(
            guard, [lowerer.term(a, timed_env) for a in term.args]))
    for effect in action.effects:
        lowerer.effect(AtTime(up_action, EFFECT_TIMINGS[effect.when]()), effect.effect,
                       timed_env, lowerer.em.TRUE(), ())
    for change in action.continuous:
        add = (up_action.add_increase_continuous_effect if change.op == "increase"
               else up_action.add_decrease_continuous_effect)
        add(upm.ClosedTimeInterval(upm.StartTiming(), upm.EndTiming()),
            lowerer.term(change.fluent, timed_env), lowerer.term(change.rate, timed_env))


def set_motion_time(lowerer, action: t.DurativeAction, up_action) -> None:
    """A placeholder duration; the engines give each ground motion its own."""
    others = [b for b in action.duration if not isinstance(b.value, t.MotionTime)]
    if others:
        lowerer.unsupported(others[0].span, "a duration bound by `(motion-time)` takes no "
                            "other bound yet")
    up_action.set_fixed_duration(0)
    up_action.motion_time_bound = action.motion_time_bound


def fixed_duration(action: t.DurativeAction) -> t.NumExpr | None:
    return next((b.value for b in action.duration if b.op == "="), None)


def set_interval(lowerer, action: t.DurativeAction, up_action: upm.DurativeAction,
                 env: dict) -> None:
    lower = next((b for b in action.duration if b.op in (">=", ">")), None)
    upper = next((b for b in action.duration if b.op in ("<=", "<")), None)
    if upper is None:
        lowerer.unsupported(lower.span if lower else action.name_span,
                            f"`{action.name}`'s duration has no upper bound; UP 1.3 "
                            "durations are intervals: add `(<= ?duration HIGH)`")
        return
    low = lowerer.term(lower.value, env) if lower else lowerer.em.Int(0)
    up_action.set_duration_constraint(upm.DurationInterval(
        low, lowerer.term(upper.value, env), lower is not None and lower.op == ">",
        upper.op == "<"))


def refuse_duration_uses(lowerer, action: t.DurativeAction) -> bool:
    """False (and L001) when `?duration` appears in a condition or effect of an action
    whose duration is an interval."""
    use = first_duration_use((action.conditions, action.effects, action.continuous))
    if use is None:
        return True
    lowerer.unsupported(use.span, "`?duration` in a condition or effect needs a fixed "
                        "duration `(= ?duration VALUE)`: UP 1.3 has no expression for the "
                        "duration an interval leaves open")
    return False


def first_duration_use(node) -> t.Var | None:
    if isinstance(node, t.Var):
        return node if node.name == t.DURATION else None
    if isinstance(node, (tuple, list)):
        return next((use for part in node if (use := first_duration_use(part))), None)
    if hasattr(node, "__dataclass_fields__") and not isinstance(node, (t.Function,
                                                                      t.Predicate)):
        return first_duration_use([getattr(node, f) for f in node.__dataclass_fields__
                                   if f != "at"])  # `at`: where the node came from
    return None


def add_timed_literals(lowerer) -> None:
    """`(at T (p))` as an effect at T after the plan's start (UP's reader keys it by
    StartTiming(T), which prints and plans the same)."""
    for timed in lowerer.task.timed_init:
        value = Fraction(timed.time.text)
        delay = int(value) if value.denominator == 1 else value
        target = lowerer.formula(timed.value.target, {})
        lowerer.out.problem.add_timed_effect(upm.GlobalStartTiming(delay), target,
                                             lowerer.em.Bool(timed.value.value))
