"""Pictures of a timed plan: the map at the plan's end with every path (PNG), an animated GIF
on one clock for every movable (frames at a fixed step of plan time, each movable where it
is at that moment: along its timed path while it moves, else where the state then puts it),
and the plan's Gantt chart with a row per movable moved.

The states come from replaying the plan's happenings (`solve/temporal.py`'s `Timeline`, as
the timed validator does); a movable in a conditional obstacle whose condition is false at
that moment (a door while it is open) is drawn in outline."""

from __future__ import annotations

import bisect
import math
from dataclasses import dataclass
from pathlib import Path

import unified_planning.model as upm
from PIL import Image
from unified_planning.plans import ActionInstance

from tampddl.check import task as t
from tampddl.gantt import GanttBar, draw_gantt
from tampddl.plan_files import Paths, TimedSteps, Times, action_text, makespan
from tampddl.render import (CLEAR_MARK, MOVABLE_COLOURS, STATE_FRAME_MS, RenderError,
                            configuration_poses, draw_frame, poses_in, ride, riders)

TIME_STEP = 0.5  # seconds of plan time per GIF frame: smooth at a robot's speed
MAX_FRAMES = 300  # a longer plan gets a longer time step, so files stay small
FRAME_MS = 100  # 0.5 s of plan time in 0.1 s: five times as fast as the plan


@dataclass(frozen=True)
class TimedMotion:
    """A motion of a step: `movable` (with what it `carries`) along `path`, at `times` from
    the step's start, which is at `start` and ends at `end`."""

    step: int  # index in the plan's steps, in the plan file's order
    movable: str
    carries: tuple[str, ...]
    start: float
    end: float
    path: list[tuple[float, ...]]
    times: list[float]


@dataclass(frozen=True)
class TimedPlan:
    """The states of a timed plan at each moment something happens (the initial state at 0
    first), what each moves, and the steps' motions."""

    moments: list[float]
    poses: list[dict[str, str]]  # movable → configuration, per state
    clear: list[frozenset[str]]  # movables in no motion's way, per state
    riding: list[dict[str, str]]  # carried movable → its carrier, per state
    motions: list[TimedMotion]


def timed_plan(task: t.Task, steps: TimedSteps, paths: Paths | None,
               times: Times | None) -> TimedPlan:
    """Replay `steps` (the task's action names) on the lowered problem; RenderError when
    the plan does not apply."""
    from tampddl.abstraction.simulate import PlanInvalid
    from tampddl.abstraction.temporal import TemporalAbstraction, TemporalRefusal
    from tampddl.lower.plans import plan_from_steps
    from tampddl.lower.up import lower_to_up
    from tampddl.poses import pose_fluents
    from tampddl.solve.temporal import Scheduled, Timeline

    lowered = lower_to_up(task)
    problem = lowered.problem
    try:
        instances = plan_from_steps(problem, [(s.name, s.args) for s in steps],
                                    lowered.up_step).actions
        timeline = Timeline(problem, TemporalAbstraction(problem).snap_problem())
        order = sorted(range(len(steps)), key=lambda k: steps[k].start)
        scheduled = [Scheduled(steps[k].start, ActionInstance(instances[k].action,
                                                              instances[k].actual_parameters),
                               steps[k].duration) for k in order]
        states = timeline.run(scheduled)
    except (ValueError, KeyError, PlanInvalid, TemporalRefusal) as error:
        raise RenderError(f"the plan cannot be replayed: {error}") from None
    fluents = [problem.fluent(lowered.fluents[name].name) for name in pose_fluents(task)]
    em = problem.environment.expression_manager
    all_states = [initial_state(timeline)] + [state for _, state in states.after]
    motions = step_motions(problem, scheduled, order, states, timeline, paths or {},
                           times or {})
    poses = [poses_in(state, fluents, problem, em) for state in all_states]
    return TimedPlan([0.0] + [moment for moment, _ in states.after], poses,
                     [clear_in(problem, state, timeline.evaluator) for state in all_states],
                     riders(poses, carries_by_state(timeline, scheduled, motions, order)),
                     motions)


def initial_state(timeline):
    """The plan's initial state on the timeline's snap problem (`States` holds only the
    states after happenings)."""
    from unified_planning.shortcuts import SequentialSimulator

    with SequentialSimulator(problem=timeline.snaps) as simulator:
        return simulator.get_initial_state()


def step_motions(problem: upm.Problem, scheduled, order: list[int], states, timeline,
                 paths: Paths, times: Times) -> list[TimedMotion]:
    """Each motion that has a path, grounded where its step starts (which movable it moves
    and carries), with its path's times."""
    from tampddl.abstraction.problem import motion_constraints
    from tampddl.abstraction.simulate import ground_step

    motions = []
    for k, step in enumerate(scheduled):
        if not motion_constraints(step.instance.action):
            continue
        grounded = ground_step(k, step.instance.action, step.instance, states.before[k],
                               timeline.evaluator, problem.object)
        given, timing = paths.get(order[k], []), times.get(order[k], [])
        for motion, path, path_times in zip(grounded, given, timing):
            if path:
                motions.append(TimedMotion(order[k], motion.movable.name,
                                           tuple(c.name for c in motion.carried), step.start,
                                           step.end, [tuple(p) for p in path],
                                           list(path_times)))
    return motions


def carries_by_state(timeline, scheduled, motions: list[TimedMotion],
                     order: list[int]) -> dict[int, dict[str, str]]:
    """`render.riders`' carries, keyed by the happening that starts each carrying step
    (state k + 1 follows happening k)."""
    starts = {what[0]: i for i, (_, kind, what) in
              enumerate(timeline.happenings(scheduled)) if kind == 2}
    position = {step: k for k, step in enumerate(order)}  # file order → sorted position
    carries: dict[int, dict[str, str]] = {}
    for motion in motions:
        for carried in motion.carries:
            carries.setdefault(starts[position[motion.step]], {})[carried] = motion.movable
    return carries


def clear_in(problem: upm.Problem, state, evaluator) -> frozenset[str]:
    """Movables that every motion constraint names only as a conditional obstacle, under a
    condition that does not hold in `state` and depends on no action parameter (so it is
    the same for every motion): they stand where they are, but nothing has to avoid them."""
    from tampddl.abstraction.obstacle_conditions import conditions_of
    from tampddl.abstraction.problem import motion_constraints

    blocking, passable = set(), set()
    for action in problem.actions:
        for constraint in motion_constraints(action):
            conditions = conditions_of(constraint)
            for obstacle in constraint.obstacles or {}:
                condition = conditions.get(obstacle)
                if condition is None or has_parameters(condition) or \
                        evaluator.evaluate(condition, state).bool_constant_value():
                    blocking.add(obstacle.name)
                else:
                    passable.add(obstacle.name)
    return frozenset(passable - blocking)


def has_parameters(node: upm.FNode) -> bool:
    return node.is_parameter_exp() or any(has_parameters(arg) for arg in node.args)


def poses_at(task: t.Task, plan: TimedPlan, moment: float) -> dict[str, tuple]:
    """Each movable's pose at `moment`: a moving one along its timed path, what it carries at
    its grasp, every other one where the state at that moment puts it."""
    k = state_at(plan, moment)
    placed = configuration_poses(task, plan.poses[k])
    for motion in plan.motions:
        if motion.start <= moment < motion.end:
            placed[motion.movable] = along(motion.path, motion.times, moment - motion.start)
    return ride(task, placed, plan.riding[k])


def state_at(plan: TimedPlan, moment: float) -> int:
    """The state that holds at `moment`: after every happening up to it."""
    return max(0, bisect.bisect_right(plan.moments, moment) - 1)


def along(path: list[tuple[float, ...]], times: list[float], elapsed: float) -> tuple:
    """The pose `elapsed` seconds into a timed path: 2D poses interpolated (the shorter way
    round in yaw), 3D ones the pose last reached."""
    i = bisect.bisect_right(times, elapsed)
    if i == 0:
        return path[0]
    if i >= len(path):
        return path[-1]
    before, after = path[i - 1], path[i]
    span = times[i] - times[i - 1]
    if len(before) != 3 or span <= 0:
        return before
    f = (elapsed - times[i - 1]) / span
    turn = math.remainder(after[2] - before[2], 2 * math.pi)
    return (before[0] + f * (after[0] - before[0]), before[1] + f * (after[1] - before[1]),
            before[2] + f * turn)


def frame_moments(end: float) -> list[float]:
    """Every TIME_STEP seconds from 0 to the plan's end (a longer step past MAX_FRAMES)."""
    step = max(TIME_STEP, end / (MAX_FRAMES - 1))
    moments = [i * step for i in range(int(end / step + 1e-9) + 1)]
    return moments + ([end] if moments[-1] < end - 1e-9 else [])


def running(steps: TimedSteps, moment: float) -> list[str]:
    """The steps under way at `moment`, by start."""
    return [action_text(s.name, s.args) for s in sorted(steps, key=lambda s: s.start)
            if s.start <= moment < s.end]


def step_legend(steps: TimedSteps, paths: Paths) -> list[tuple[str, str, tuple]]:
    """A legend entry per step with paths: its colour, start time and action."""
    return [("arrow", f"{steps[k].start:.1f} s: {action_text(steps[k].name, steps[k].args)}",
             MOVABLE_COLOURS[k % len(MOVABLE_COLOURS)]) for k in sorted(paths)]


def render_timed(task: t.Task, output: Path, steps: TimedSteps, paths: Paths | None = None,
                 times: Times | None = None) -> Path:
    """FILE.gif: frames on the plan's clock; FILE.png: the plan's end with every path."""
    plan = timed_plan(task, steps, paths, times)
    output.parent.mkdir(parents=True, exist_ok=True)
    legend = step_legend(steps, paths or {}) + ([CLEAR_MARK] if any(plan.clear) else [])
    end = makespan(steps)
    if output.suffix.lower() != ".gif":
        caption = f"t = {end:.1f} s: the plan's end"
        draw_frame(task, poses_at(task, plan, end), paths, caption, plan.clear[-1],
                   legend).save(output)
        return output
    frames = [timed_frame(task, plan, steps, paths or {}, moment, legend)
              for moment in frame_moments(end)]
    durations = [STATE_FRAME_MS] + [FRAME_MS] * (len(frames) - 2) + [STATE_FRAME_MS]
    frames = on_one_palette(frames)
    frames[0].save(output, save_all=True, append_images=frames[1:],
                   duration=durations[-len(frames):], loop=0)
    return output


def on_one_palette(frames: list[Image.Image]) -> list[Image.Image]:
    """The frames in one palette, made from the first, middle and last frames together:
    Pillow's own quantizing of each RGB frame takes 20 times as long, for a larger file."""
    samples = [frames[0], frames[len(frames) // 2], frames[-1]]
    sheet = Image.new("RGB", (frames[0].width, sum(f.height for f in samples)))
    for i, sample in enumerate(samples):
        sheet.paste(sample, (0, sum(f.height for f in samples[:i])))
    palette = sheet.quantize(colors=255, dither=Image.Dither.NONE)
    return [frame.quantize(palette=palette, dither=Image.Dither.NONE) for frame in frames]


def timed_frame(task: t.Task, plan: TimedPlan, steps: TimedSteps, paths: Paths,
                moment: float, legend):
    """The frame at `moment`: the clock and the steps under way, the paths of the steps
    started by then."""
    caption = "  ".join([f"t = {moment:.1f} s", *running(steps, moment)])
    started = {k: p for k, p in paths.items() if steps[k].start <= moment}
    return draw_frame(task, poses_at(task, plan, moment), started, caption,
                      plan.clear[state_at(plan, moment)], legend)


def gantt_rows(task: t.Task, steps: TimedSteps) -> dict[int, str]:
    """Each step's Gantt row: the movable it moves (its first argument) for an action with
    motions, else the action's own name."""
    rows = {}
    for i, step in enumerate(steps):
        action = task.actions.get(step.name)
        moves = action is not None and bool(action.motion) and bool(step.args)
        rows[i] = step.args[0] if moves else step.name
    return rows


def draw_plan_gantt(task: t.Task, steps: TimedSteps, output: Path) -> list[GanttBar]:
    """The Gantt chart of a timed plan of `task`, into the PNG at `output`."""
    title = f"{task.problem_name or 'plan'}: {len(steps)} steps"
    return draw_gantt(steps, output, title, gantt_rows(task, steps))
