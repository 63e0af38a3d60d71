"""An independent check of a temporal plan and its timed paths (`validate`, and `solve` before
it reports a timed plan).

The happenings (each step's start and end, the timed initial literals) are replayed in time
order with UP's simulator on the snap problem (`abstraction/temporal.py`): the at-start and
at-end conditions hold where they are due, and the goal at the end. Then, for each step:

- every `over all` condition holds in each state between its start and its end;
- a duration given by `(motion-time)` is at least the time its path takes at the movable's
  speed limits, and a fixed duration too: nothing moves faster than it can;
- each path is checked as `validate` checks a sequential one (start, waypoints, no jumps,
  free of the map and of the obstacles where they stand when the step starts), then against
  every obstacle that comes into its way later in the step, for the part of the path the
  movable covers while the obstacle stands there (each path is timed as the plan says, at
  constant speed along the path's own timing);
- every two motions that overlap in time keep their bodies apart (`motion/spacetime.py`:
  sound, to a margin of 2 cm).

The task part is also checked by UP's own validator of time-triggered plans, on the problem
without its motions and with each ground motion lasting what the plan says.
"""

from __future__ import annotations

from dataclasses import replace

import unified_planning.model as upm
from unified_planning.plans import ActionInstance

from tampddl.abstraction.geometry import configuration, moving_body
from tampddl.abstraction.problem import motion_constraints
from tampddl.abstraction.simulate import PlanInvalid, ground_step
from tampddl.abstraction.problem import Refinements
from tampddl.abstraction.temporal import (Durations, Exclusions, TemporalAbstraction,
                                          TemporalRefusal, key_of, speed_limits)
from tampddl.lower.plans import plan_from_steps
from tampddl.motion.spacetime import TimedBody, contact_with_static, first_contact
from tampddl.motion.timing import TOLERANCE, path_time, pose_times, retime
from tampddl.solve.temporal import Scheduled, Timeline, moved_by, words
from tampddl.validate import Validation, check_motion, describe

DURATION_SLACK = 1e-3  # seconds: plan files round times and durations to milliseconds


def validate_timed(problem: upm.Problem, steps, schedule: list[tuple[float, float]],
                   paths: dict | None, workspace, to_up=None) -> Validation:
    """`steps` in names with their `schedule` of (start, duration); `paths` by step."""
    report = Validation()
    try:
        instances = plan_from_steps(problem, steps, to_up).actions
        timeline = Timeline(problem, TemporalAbstraction(problem).snap_problem())
        scheduled = [Scheduled(start, ActionInstance(i.action, i.actual_parameters), duration)
                     for i, (start, duration) in zip(instances, schedule)]
        order = sorted(range(len(scheduled)), key=lambda k: scheduled[k].start)
        scheduled = [scheduled[k] for k in order]
        states = timeline.run(scheduled)
    except (KeyError, ValueError, PlanInvalid, TemporalRefusal) as error:
        report.problems.append(f"task plan: {error}")
        return report
    back = {new: old for new, old in enumerate(order)}  # sorted position → step in the file
    check_over_all(problem, scheduled, states, timeline, back, report)
    cross_check(problem, scheduled, report)
    if paths is None:
        report.unshown.append("a timed plan is checked with its paths file only")
        return report
    bodies = check_paths(problem, scheduled, states, timeline, paths, workspace, back, report)
    check_bodies_apart(scheduled, bodies, back, report)
    return report


def cross_check(problem: upm.Problem, scheduled: list[Scheduled], report: Validation) -> None:
    """UP's validator of time-triggered plans on the task part."""
    from fractions import Fraction

    from unified_planning.engines import ValidationResultStatus
    from unified_planning.plans import TimeTriggeredPlan
    from unified_planning.shortcuts import PlanValidator

    abstraction = TemporalAbstraction(problem)
    abstraction.bounds = {}  # each motion lasts what the plan says (checked above)
    durations = Durations({key_of(s.instance): s.duration for s in scheduled
                           if getattr(s.instance.action, "motion_time_bound", None)})
    abstract, _ = abstraction.for_planner(Refinements(), durations, Exclusions())
    plan = TimeTriggeredPlan([
        (Fraction(s.start), ActionInstance(abstract.action(s.instance.action.name),
                                           s.instance.actual_parameters), Fraction(s.duration))
        for s in scheduled], problem.environment)
    with PlanValidator(name="up_time_triggered_validator") as validator:
        checked = validator.validate(abstract, plan)
    if checked.status != ValidationResultStatus.VALID:
        reason = getattr(checked, "reason", None) or checked.status.name.lower()
        report.problems.append(f"task plan: UP's validator of timed plans rejects it "
                               f"({reason})")


def check_over_all(problem, scheduled, states, timeline, back, report: Validation) -> None:
    evaluator = timeline.evaluator
    for k, step in enumerate(scheduled):
        action = step.instance.action
        if not isinstance(action, upm.DurativeAction):
            continue
        em = problem.environment.expression_manager
        substitution = {em.ParameterExp(p): v
                        for p, v in zip(action.parameters, step.instance.actual_parameters)}
        lasting = [c for interval, conditions in action.conditions.items()
                   if interval.lower != interval.upper for c in conditions]
        moments = [(step.start, states.before[k])] + \
            [(moment, state) for moment, _, state in states.within(step.start, step.end)]
        for condition in lasting:
            ground = condition.substitute(substitution)
            for moment, state in moments:
                if not evaluator.evaluate(ground, state).bool_constant_value():
                    report.problems.append(
                        f"step {back[k] + 1} {words(step.instance)}: its over-all condition "
                        f"{condition} does not hold at {moment:.3f}")
                    break


def check_paths(problem, scheduled, states, timeline, paths, workspace, back,
                report: Validation) -> dict:
    """Each motion's path, its time against its step's duration, and the obstacles that
    come into its way during the step; the timed bodies, for the space-time check."""
    bodies: dict[tuple[int, int], TimedBody] = {}
    for k, step in enumerate(scheduled):
        if not motion_constraints(step.instance.action):
            continue
        moving = moving_meanwhile(problem, scheduled, k)
        motions = [replace(m, obstacles=tuple(o for o in m.obstacles if o[0].name not in moving))
                   for m in ground_step(k, step.instance.action, step.instance,
                                        states.before[k], timeline.evaluator, problem.object)]
        given = paths.get(back[k], [])
        for index, motion in enumerate(motions):
            where = describe(motion).replace(f"step {k + 1}", f"step {back[k] + 1}", 1)
            if index >= len(given):
                report.problems.append(f"{where}: no path for motion {index + 1}")
                continue
            path = given[index]
            report.motions_checked += 1
            found = len(report.problems)
            check_motion(motion, path, workspace, report)
            if len(report.problems) > found:
                continue
            body = timed_body(motion, path, step, where, report)
            if body is None:
                continue
            bodies[(k, index)] = body
            check_moving_in(problem, scheduled, k, index, motion, body, states, timeline,
                            where, report)
    return bodies


def timed_body(motion, path, step: Scheduled, where: str, report) -> TimedBody | None:
    limits = speed_limits(motion.movable)
    if limits is None:
        report.problems.append(f"{where}: `{motion.movable.name}` has no max_speed, so its "
                               "motion's time is unknown")
        return None
    needed = path_time(path, limits)
    if needed > step.duration + DURATION_SLACK + TOLERANCE:
        report.problems.append(f"{where}: its path takes {needed:.3f} s at "
                               f"{motion.movable.name}'s speed limits, longer than the step's "
                               f"duration {step.duration:.3f} s")
        return None
    own = pose_times(path, limits)
    times = retime(path, own, max(step.duration, own[-1]))
    return TimedBody(motion.movable.name, moving_body(motion.movable, motion.carried).footprint,
                     [tuple(p) for p in path], [step.start + t for t in times])


def check_moving_in(problem, scheduled, k, index, motion, body, states, timeline, where,
                    report) -> None:
    """Obstacles that stand in the path's way at some moment after the step started."""
    step = scheduled[k]
    moving = moving_meanwhile(problem, scheduled, k)
    for moment, until, state in states.within(step.start, step.end):
        later = ground_step(k, step.instance.action, step.instance, state,
                            timeline.evaluator, problem.object)[index]
        for obstacle, conf in set(later.obstacles) - set(motion.obstacles):
            if obstacle.name in moving:
                continue
            hit = contact_with_static(body, moving_body(obstacle).footprint,
                                      configuration(conf), moment, until)
            if hit is not None:
                report.problems.append(f"{where}: at {hit:.3f} it meets {obstacle.name}, "
                                       f"which stands at {conf.name} from {moment:.3f}")
                return


def moving_meanwhile(problem, scheduled: list[Scheduled], k: int) -> set[str]:
    """The movables other steps move while step k runs: where they are is their own path's
    business, checked in space-time, not an obstacle where the state says they stand."""
    return {name for j, other in enumerate(scheduled) if j != k and other.overlaps(scheduled[k])
            for name in moved_by(problem, other)}


def check_bodies_apart(scheduled, bodies: dict, back, report: Validation) -> None:
    keys = sorted(bodies)
    for i, first in enumerate(keys):
        for second in keys[i + 1:]:
            a, b = scheduled[first[0]], scheduled[second[0]]
            if first[0] == second[0] or not a.overlaps(b):
                continue
            hit = first_contact(bodies[first], bodies[second])
            if hit is not None:
                report.problems.append(
                    f"steps {back[first[0]] + 1} and {back[second[0]] + 1}: "
                    f"{bodies[first].name} and {bodies[second].name} meet at {hit:.3f}")
