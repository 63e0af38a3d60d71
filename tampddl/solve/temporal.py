"""The temporal meta-engine: Algorithms 1 and 2 over a temporal task planner, for durative
actions whose motions take time and robots that move at once.

    loop: plan the temporal abstraction (abstraction/temporal.py) with each ground motion's
          duration as known (a lower bound until its path is planned);
          ground the plan's motions in the states where their actions start and check
          them (Algorithm 2, motion_check.py); a motion without a path → a refinement;
          a path that takes longer than its action's duration → learn its duration, replan;
          a path that meets an obstacle which moves into it during the motion → a
          refinement that keeps the obstacle away for the whole motion;
          two motions at once whose bodies meet (space-time check) → the two ground
          actions may not overlap in time;
          nothing new to learn → double the motion time limit and drop what was sampled.

Sound: a plan is returned only when every motion has a path that fits its action's
duration, is clear of every obstacle as it stands at each moment, and keeps clear of every
other body moving at the same time. A movable that another action moves during a motion is
left out of that motion's obstacles and checked in space-time instead.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, replace
from fractions import Fraction

import unified_planning.model as upm
from unified_planning.engines import PlanGenerationResultStatus as Status
from unified_planning.model.walkers import StateEvaluator
from unified_planning.plans import ActionInstance, SequentialPlan
from unified_planning.shortcuts import SequentialSimulator

from tampddl.abstraction.carried import carried_of
from tampddl.abstraction.geometry import configuration, moving_body
from tampddl.abstraction.problem import Refinements, motion_constraints
from tampddl.abstraction.refinements import GroundExplanation
from tampddl.abstraction.simulate import GroundMotion, PlanInvalid, ground_step
from tampddl.abstraction.temporal import (Durations, Exclusions, TemporalAbstraction,
                                          TemporalRefusal, key_of, speed_limits)
from tampddl.motion.spacetime import TimedBody, contact_with_static, first_contact
from tampddl.motion.timing import path_time, pose_times, retime
from tampddl.solve.meta import planner_failure
from tampddl.solve.motion_check import MotionChecker
from tampddl.solve.result import (TIME_RAN_OUT, Budget, MotionOracle, Outcome, SolveResult,
                                  Statistics)
from tampddl.solve.task_planner import SOLVED, TaskPlanner


REPAIRS = 8  # re-timings tried on one task plan before its meeting motions are excluded
DELAYS = 16  # delays tried per re-timing, evenly up to the other motion's end
SEPARATION = 0.01  # seconds between an end and a start (the planner's ε)


@dataclass
class Scheduled:
    """One step of a temporal plan, over the problem's own actions."""

    start: float
    instance: ActionInstance
    duration: float

    @property
    def end(self) -> float:
        return self.start + self.duration

    def overlaps(self, other: "Scheduled") -> bool:
        return self.start < other.end and other.start < self.end


def temporal_meta_solve(problem: upm.Problem, planner: TaskPlanner, motion: MotionOracle,
                        timeout: float | None = None, motion_timeout: float = 1.0,
                        statistics: Statistics | None = None) -> SolveResult:
    started = time.monotonic()
    stats = statistics if statistics is not None else Statistics()
    try:
        solver = TemporalMetaSolver(problem, planner, motion, Budget(timeout), motion_timeout,
                                    stats)
        result = solver.run()
    except TemporalRefusal as refusal:
        result = SolveResult(Outcome.UNSUPPORTED, message=str(refusal))
    except PlanInvalid as error:
        result = SolveResult(Outcome.ERROR, message=f"{planner.name}'s plan does not apply: "
                             f"{error}")
    result.statistics = stats
    stats.total_time = time.monotonic() - started
    return result


class TemporalMetaSolver:
    def __init__(self, problem: upm.Problem, planner: TaskPlanner, motion: MotionOracle,
                 budget: Budget, motion_timeout: float, stats: Statistics):
        self.problem, self.planner, self.oracle = problem, planner, motion
        self.budget, self.stats = budget, stats
        began = time.monotonic()
        self.abstraction = TemporalAbstraction(problem)
        self.timeline = Timeline(problem, self.abstraction.snap_problem())
        stats.grounding_time = time.monotonic() - began
        self.motions = MotionChecker(problem, motion, budget, stats, motion_timeout)
        self.refinements, self.durations = Refinements(), Durations()
        self.exclusions = Exclusions()

    def run(self) -> SolveResult:
        while not self.budget.expired:
            self.stats.iterations += 1
            abstract, back = self.abstraction.for_planner(self.refinements, self.durations,
                                                          self.exclusions)
            planned = self.planner.solve(abstract, self.budget.left())
            self.stats.task_planner_calls += 1
            self.stats.task_planning_time += planned.time
            if planned.status in SOLVED and planned.plan is not None:
                done = self.check(self.schedule(planned.plan, back))
                if done is not None:
                    return done
            elif planned.status == Status.UNSOLVABLE_PROVEN and self.nothing_sampled():
                return SolveResult(Outcome.UNSOLVABLE, message=(
                    f"{self.planner.name} proved that no temporal plan exists"
                    + (" under the motion refinements proven from the map"
                       if self.refinements.explanations else "")))
            elif planned.status == Status.TIMEOUT:
                break
            elif (failed := planner_failure(self.planner.name, planned)) is not None:
                return failed
            else:
                self.restart()
        return SolveResult(Outcome.TIMEOUT, message=TIME_RAN_OUT)

    def nothing_sampled(self) -> bool:
        """Only proven refinements and lower-bound durations in force: a planner's proof
        that no plan exists then holds for the problem."""
        return self.refinements.all_proven and not self.exclusions.pairs \
            and not self.durations.known

    def restart(self) -> None:
        """No plan under what was learned: perhaps a motion needed more time, or what was
        sampled (paths' durations, refinements, exclusions) ruled out every plan."""
        self.motions.double_time_limit()
        self.refinements.clear()
        self.durations.known.clear()
        self.exclusions.pairs.clear()

    def schedule(self, plan, back) -> list[Scheduled]:
        """The planner's time-triggered plan over the problem's own actions."""
        steps = []
        for start, instance, duration in plan.timed_actions:
            instance = back(instance)
            action = self.problem.action(instance.action.name)
            steps.append(Scheduled(float(start), ActionInstance(action, instance.actual_parameters),
                                   float(duration or 0)))
        steps.sort(key=lambda s: s.start)
        return steps

    # ------------------------------------------------------------ Algorithm 2, timed

    def check(self, steps: list[Scheduled], repairs: int = REPAIRS,
              trial: bool = False) -> SolveResult | None:
        """The plan checked; None after learning (or, in a `trial`, when it fails)."""
        began = time.monotonic()
        states = self.timeline.run(steps)
        self.stats.simulation_time += time.monotonic() - began
        self.stats.last_plan = [f"{s.start:.3f}: {words(s.instance)} [{s.duration:.3f}]"
                                for s in steps]
        motions = [m for k in range(len(steps)) for m in self.ground(steps, k, states.before[k])]
        checked = self.motions.check_motions(motions, self.refinements)
        if checked.result is not None and checked.result.outcome is not Outcome.SOLVED:
            return checked.result
        if checked.result is None:
            if not checked.new and not trial:
                self.restart()
            return None
        paths = checked.result.paths
        if self.learn_durations(steps, paths):
            return None  # the schedule was made with durations now known to be too short
        bodies = self.timed_bodies(steps, motions, paths)
        began = time.monotonic()
        moved_in = self.obstacles_that_move_in(steps, motions, bodies, states)
        meeting = self.meeting(steps, bodies)
        delayed = self.delayed(steps, bodies, meeting[0]) if meeting and not moved_in \
            and repairs > 0 else []
        self.stats.spacetime_time += time.monotonic() - began
        for schedule in delayed:
            repaired = self.try_schedule(schedule, repairs - 1)
            if repaired is not None:
                return repaired
        if moved_in or meeting:
            self.exclude(steps, bodies, meeting)
            return None
        solved = self.solved(steps, paths, bodies, motions)
        return solved if trial else self.compressed(solved)

    def compressed(self, solved: SolveResult) -> SolveResult:
        """The plan with each step, in start order, moved to the earliest happening before
        it at which the whole plan still checks (the task planner orders what only its
        refinements' conservative view kept apart); a move that then meets another is
        delayed just enough (`delayed`)."""
        best = solved
        k = 0
        while k < len(best.schedule) and not self.budget.expired:
            steps = scheduled_of(best)
            step = steps[k]
            others = [t for s in steps if s is not step for t in (s.start, s.end)]
            for moment in sorted({0.0} | {s.end + SEPARATION for s in steps}
                                 | {s.start + SEPARATION for s in steps}):
                if moment >= step.start - SEPARATION / 2:
                    break
                if any(abs(moment - t) < SEPARATION / 2 for t in others):
                    continue  # happenings at one instant: PDDL 2.1 separates them by ε
                trial = sorted([replace(step, start=moment) if s is step else s
                                for s in steps], key=lambda s: s.start)
                found = self.try_schedule(trial, REPAIRS)
                if found is not None and makespan(found) <= makespan(best) + 1e-9:
                    best = found
                    break
            k += 1
        self.stats.makespan = makespan(best)
        return best

    def try_schedule(self, steps: list[Scheduled], repairs: int) -> SolveResult | None:
        """The solved result of a re-timed plan, or None when it does not hold."""
        try:
            result = self.check(steps, repairs, trial=True)
        except PlanInvalid:
            return None
        if result is not None and result.outcome is Outcome.SOLVED:
            self.stats.schedule_repairs += 1
            return result
        return None

    def ground(self, steps: list[Scheduled], k: int, state) -> list[GroundMotion]:
        """Step k's motions in the state where it starts, without the movables that other
        steps move meanwhile (checked in space-time instead)."""
        step = steps[k]
        action = step.instance.action
        if not motion_constraints(action):
            return []
        moving = {name for j, other in enumerate(steps) if j != k and other.overlaps(step)
                  for name in moved_by(self.problem, other)}
        found = ground_step(k, action, step.instance, state, self.timeline.evaluator,
                            self.problem.object)
        return [replace(m, obstacles=tuple(o for o in m.obstacles if o[0].name not in moving))
                for m in found]

    def learn_durations(self, steps: list[Scheduled], paths: dict) -> bool:
        """Each timed step's duration from its paths; True when one grew."""
        grew = False
        for k, step in enumerate(steps):
            if k not in paths or not getattr(step.instance.action, "motion_time_bound", None):
                continue
            seconds = max(path_time(path, self.limits(motion)) for path, motion in
                          zip(paths[k], self.step_movables(step)))
            if self.durations.learn(key_of(step.instance), seconds) and \
                    seconds > step.duration + 1e-6:
                self.stats.durations_learned += 1
                grew = True
        return grew

    def step_movables(self, step: Scheduled) -> list[upm.Object]:
        binding = {p.name: a for p, a in zip(step.instance.action.parameters,
                                             step.instance.actual_parameters)}
        found = []
        for constraint in motion_constraints(step.instance.action):
            promoted = self.problem.environment.expression_manager.auto_promote(
                constraint.movable)[0]
            value = binding[promoted.parameter().name] if promoted.is_parameter_exp() \
                else promoted.object()
            found.append(self.problem.object(str(value)))
        return found

    def limits(self, movable: upm.Object):
        limits = speed_limits(movable)
        if limits is None:
            raise TemporalRefusal(f"`{movable.name}` has no max_speed: its motions take no "
                                  "known time")
        return limits

    def timed_bodies(self, steps: list[Scheduled], motions: list[GroundMotion],
                     paths: dict) -> dict[tuple[int, int], TimedBody]:
        """(step, motion index) → the moving body along its path, on the plan's clock (a
        step longer than its motion moves slower, never faster)."""
        bodies = {}
        count: dict[int, int] = {}
        for motion in motions:
            index = count.get(motion.step, 0)
            count[motion.step] = index + 1
            path = paths[motion.step][index]
            step = steps[motion.step]
            own = pose_times(path, self.limits(motion.movable))
            times = retime(path, own, step.duration) if step.duration > own[-1] else own
            body = moving_body(motion.movable, motion.carried)
            bodies[(motion.step, index)] = TimedBody(
                motion.movable.name, body.footprint, [tuple(p) for p in path],
                [step.start + t for t in times])
        return bodies

    def obstacles_that_move_in(self, steps, motions, bodies, states) -> list:
        """Obstacles that come into a motion's way after it started: each found is the
        refinement "while it stands there, this motion is impossible" (sampled)."""
        new = []
        count: dict[int, int] = {}
        for motion in motions:
            index = count.get(motion.step, 0)
            count[motion.step] = index + 1
            step = steps[motion.step]
            body = bodies[(motion.step, index)]
            for moment, until, state in states.within(step.start, step.end):
                later = self.ground(steps, motion.step, state)[index]
                for obstacle, conf in set(later.obstacles) - set(motion.obstacles):
                    self.stats.spacetime_checks += 1
                    if contact_with_static(body, moving_body(obstacle).footprint,
                                           configuration(conf), moment, until) is None:
                        continue
                    explanation = GroundExplanation(
                        motion.movable, motion.start, (), frozenset({motion.waypoints[-1]}),
                        frozenset({(obstacle, conf)}), None, frozenset(motion.carried))
                    if self.refinements.add(explanation):
                        new.append(explanation)
                        self.stats.refinements_learned += 1
                        self.stats.learned.append(explanation.words() + ", during the motion")
        return new

    def meeting(self, steps, bodies) -> list[tuple[tuple[int, int], tuple[int, int]]]:
        """Pairs of motions at once whose bodies meet."""
        found = []
        keys = sorted(bodies)
        for i, first in enumerate(keys):
            for second in keys[i + 1:]:
                if first[0] == second[0] or not steps[first[0]].overlaps(steps[second[0]]):
                    continue
                self.stats.spacetime_checks += 1
                if first_contact(bodies[first], bodies[second]) is not None:
                    found.append((first, second))
        return found

    def delayed(self, steps: list[Scheduled], bodies, pair) -> list[list[Scheduled]]:
        """The plan re-timed so that the later of two meeting motions starts late enough
        not to meet the other, by the least of DELAYS fractions of the other's remaining
        time that clears them: that step alone, and then with every step after it."""
        first, second = sorted(pair, key=lambda key: steps[key[0]].start)
        early, late = steps[first[0]], steps[second[0]]
        span = early.end - late.start + SEPARATION
        for k in range(1, DELAYS + 1):
            delay = span * k / DELAYS
            moved = bodies[second]
            later = TimedBody(moved.name, moved.footprint, moved.poses,
                              [t + delay for t in moved.times])
            self.stats.spacetime_checks += 1
            if first_contact(bodies[first], later) is None:
                alone = [replace(s, start=s.start + delay) if s is late else s for s in steps]
                after = [replace(s, start=s.start + delay)
                         if s is late or s.start > late.start else s for s in steps]
                return [sorted(alone, key=lambda s: s.start),
                        sorted(after, key=lambda s: s.start)]
        return []

    def exclude(self, steps, bodies, meeting) -> None:
        """Each meeting pair's ground actions may not overlap in time from now on."""
        for first, second in meeting:
            a, b = steps[first[0]], steps[second[0]]
            if self.exclusions.add(key_of(a.instance), key_of(b.instance)):
                self.stats.exclusions_learned += 1
                self.stats.learned.append(
                    f"{words(a.instance)} and {words(b.instance)} may not overlap in time "
                    f"({bodies[first].name} and {bodies[second].name} would meet)")

    def solved(self, steps, paths, bodies, motions) -> SolveResult:
        times: dict[int, list[list[float]]] = {}
        for (k, index), body in sorted(bodies.items()):
            times.setdefault(k, []).append([t - steps[k].start for t in body.times])
        self.stats.makespan = max((s.end for s in steps), default=0.0)
        plan = SequentialPlan([s.instance for s in steps], self.problem.environment)
        return SolveResult(Outcome.SOLVED, plan, paths,
                           schedule=[(s.start, s.duration) for s in steps], times=times)


def scheduled_of(result: SolveResult) -> list[Scheduled]:
    return [Scheduled(start, instance, duration) for instance, (start, duration)
            in zip(result.plan.actions, result.schedule)]


def makespan(result: SolveResult) -> float:
    return max((start + duration for start, duration in result.schedule), default=0.0)


def moved_by(problem: upm.Problem, step: Scheduled) -> set[str]:
    """The movables a step's motions move (the movable and what it carries), by name, as
    far as its arguments say."""
    names = set()
    binding = dict(zip((p.name for p in step.instance.action.parameters),
                       step.instance.actual_parameters))
    em = problem.environment.expression_manager
    for constraint in motion_constraints(step.instance.action):
        for expression in (constraint.movable, *carried_of(constraint)):
            promoted = em.auto_promote(expression)[0]
            if promoted.is_parameter_exp():
                names.add(str(binding[promoted.parameter().name]))
            elif promoted.is_object_exp():
                names.add(promoted.object().name)
    return names


def words(instance: ActionInstance) -> str:
    return "(" + " ".join([instance.action.name, *map(str, instance.actual_parameters)]) + ")"


@dataclass
class States:
    """The states of one timeline: before each step starts, and after each happening."""

    before: dict[int, object]
    after: list[tuple[float, object]]  # (time of the happening, state after it), in order

    def within(self, start: float, end: float):
        """(moment, until, state) for each state that holds during (start, end) after a
        happening inside it."""
        inside = [(t, s) for t, s in self.after if start < t < end]
        for i, (moment, state) in enumerate(inside):
            until = inside[i + 1][0] if i + 1 < len(inside) else end
            yield moment, until, state


class Timeline:
    """Runs a temporal plan's happenings (each step's start and end, the timed initial
    literals) in time order through UP's sequential simulator on the snap problem."""

    def __init__(self, problem: upm.Problem, snaps: upm.Problem):
        self.problem = problem
        self.literals = sorted(problem.timed_effects.items(), key=lambda item: item[0].delay)
        self.snaps = without_timed_effects(snaps)
        self.evaluator = StateEvaluator(self.snaps)

    def happenings(self, steps: list[Scheduled]) -> list[tuple[float, int, object]]:
        """(time, order, what): an end before a start at the same time, literals first."""
        found: list = [(float(Fraction(timing.delay)), 0, effects)
                       for timing, effects in self.literals]
        for k, step in enumerate(steps):
            if isinstance(step.instance.action, upm.DurativeAction):
                found.append((step.start, 2, (k, "start")))
                found.append((step.end, 1, (k, "end")))
            else:
                found.append((step.start, 2, (k, None)))
        return sorted(found, key=lambda h: (h[0], h[1]))

    def run(self, steps: list[Scheduled]) -> States:
        before: dict[int, object] = {}
        after: list[tuple[float, object]] = []
        with SequentialSimulator(problem=self.snaps) as simulator:
            state = simulator.get_initial_state()
            for moment, order, what in self.happenings(steps):
                if order == 0:
                    state = apply_literals(state, what, self.evaluator)
                else:
                    k, part = what
                    if part != "end":
                        before[k] = state
                    instance = self.snap_instance(steps[k], part)
                    if not simulator.is_applicable(state, instance):
                        raise PlanInvalid(f"{words(steps[k].instance)} cannot "
                                          f"{part or 'happen'} at {moment:.3f}")
                    state = simulator.apply(state, instance)
                after.append((moment, state))
            if not simulator.is_goal(state):
                raise PlanInvalid("the plan does not reach the goal")
        return States(before, after)

    def snap_instance(self, step: Scheduled, part: str | None) -> ActionInstance:
        name = step.instance.action.name if part is None else \
            f"{step.instance.action.name}__{part}"
        return ActionInstance(self.snaps.action(name), step.instance.actual_parameters)


def without_timed_effects(problem: upm.Problem) -> upm.Problem:
    """The snap problem for the sequential simulator, which takes no timed effects (the
    timeline applies them itself)."""
    copy = problem.clone()
    copy._timed_effects = {}
    return copy


def apply_literals(state, effects, evaluator: StateEvaluator):
    """A state with the timed initial literals of one moment applied."""
    updates = {effect.fluent: evaluator.evaluate(effect.value, state) for effect in effects}
    return state.make_child(updates)
