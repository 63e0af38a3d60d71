"""Calling an off-the-shelf UP oneshot planner on the abstract problem.

Object fluents are compiled away (UP's UsertypeFluentsRemover) for planners that lack them,
then, for planners without conditional effects, the conditional effects (which that
compilation makes) by UP's ConditionalEffectsRemover where few enough, and the plan is mapped
back; fluents and actions over a type with no objects are left out
(they have no groundings, and up_tamer's conversion fails on them with a KeyError); the planner's status is kept as it is, so a time-out stays a
time-out and only a proof makes a problem unsolvable.
"""

from __future__ import annotations

import io
import time
from contextlib import contextmanager
from dataclasses import dataclass

import unified_planning.model as upm
from unified_planning.model.metrics import MinimizeActionCosts
from unified_planning.io.pddl_writer import GENERAL_PDDL_KEYWORDS, TEMPORAL_PDDL_KEYWORDS
from unified_planning.engines import CompilationKind, PlanGenerationResultStatus as Status
from unified_planning.plans import SequentialPlan
from unified_planning.shortcuts import Compiler, OneshotPlanner

SOLVED = frozenset({Status.SOLVED_SATISFICING, Status.SOLVED_OPTIMALLY})


@dataclass
class TaskPlanResult:
    status: Status
    plan: SequentialPlan | None
    time: float
    message: str = ""  # why the planner failed, when it says so


@dataclass
class TaskPlanner:
    """One UP engine by name; `solve` is called once per meta-engine iteration."""

    name: str
    engine: object | None = None  # an engine instance (inside a UP meta-engine), else by name
    # plan a grounded problem: for planners that multiply out disjunctive preconditions
    grounded: bool | None = None
    calls: int = 0
    compiled: bool = False  # whether object fluents had to be compiled away

    def __post_init__(self) -> None:
        if self.grounded is None:
            self.grounded = self.name.startswith("fast-downward") or "Fast Downward" in self.name

    def solve(self, problem: upm.Problem, timeout: float | None) -> TaskPlanResult:
        start = time.perf_counter()
        self.calls += 1
        if self.engine is not None:
            result, map_back, rejected = self.run(self.engine, problem, timeout)
        else:
            with OneshotPlanner(name=self.name) as planner:
                result, map_back, rejected = self.run(planner, problem, timeout)
        plan = result.plan
        if plan is not None and map_back is not None:
            plan = plan.replace_action_instances(map_back)
        status = result.status if plan is not None or result.status not in SOLVED \
            else Status.INTERNAL_ERROR
        if rejected:  # never a proof: the planner did not read the problem
            return TaskPlanResult(Status.INTERNAL_ERROR, None, time.perf_counter() - start,
                                  rejected)
        return TaskPlanResult(status, plan, time.perf_counter() - start)

    def run(self, planner, problem: upm.Problem, timeout: float | None):
        """One engine both decides whether it takes the problem as it is and plans it."""
        target, map_back = without_empty_types(problem), None
        if not planner.supports(target.kind):
            target, map_back = self.compile(
                target, planner.supported_kind().has_conditional_effects())
        enhsp = self.name.startswith("enhsp")
        log = io.StringIO() if enhsp else None
        with temporal_words_renamed(enhsp):
            result = planner.solve(target, timeout=timeout, output_stream=log)
        return result, map_back, rejected_input(log)

    def compile(self, problem: upm.Problem, conditional_effects: bool = True):
        """Object fluents compiled away, and without `conditional_effects` the conditional
        effects too when there are few enough; and the map back for the plans."""
        compiled, map_back = compiled_with(problem, CompilationKind.USERTYPE_FLUENTS_REMOVING)
        if not conditional_effects and compiled.kind.has_conditional_effects() \
                and conditional_copies(compiled) <= CONDITIONAL_COPIES_LIMIT:
            compiled, inner = compiled_with(compiled, CompilationKind.CONDITIONAL_EFFECTS_REMOVING)
            map_back = chained(inner, map_back)
        self.compiled = True
        return compiled, map_back


# UP's ConditionalEffectsRemover tries every subset of an action's conditional effects: Doors
# with 2 doors (2 actions with 8 each, 512 subsets) takes 0.3 s, with 4 doors (2^12 + 2^16)
# more than 5 minutes
CONDITIONAL_COPIES_LIMIT = 4096


def conditional_copies(problem: upm.Problem) -> int:
    """How many subsets of conditional effects removing them would try."""
    return sum(2 ** sum(1 for effect in effects_of(action) if effect.is_conditional())
               for action in problem.actions)


def effects_of(action) -> list:
    """An action's effects; a durative action's at every time."""
    if isinstance(action, upm.DurativeAction):
        return [e for group in action.effects.values() for e in group]
    return list(getattr(action, "effects", []))


def compiled_with(problem: upm.Problem, kind: CompilationKind):
    with Compiler(problem_kind=problem.kind, compilation_kind=kind) as compiler:
        result = compiler.compile(problem, kind)
    return result.problem, result.map_back_action_instance


def chained(inner, outer):
    """The map back of two compilations in a row: `inner`'s (the last one) first."""
    def map_back(instance):
        instance = inner(instance)
        return outer(instance) if instance is not None else None
    return map_back


# ENHSP's parser complaining; it then goes on and reports the problem unsolvable
PARSE_ERRORS = ("Grammar is violated", "no viable alternative", "mismatched input")


def rejected_input(log: io.StringIO | None) -> str:
    """The first line of the planner's log that says it could not read its input, or ""."""
    for line in (log.getvalue() if log is not None else "").splitlines():
        if any(sign in line for sign in PARSE_ERRORS):
            return f"the planner could not read the PDDL it was given ({line.strip()})"
    return ""


@contextmanager
def temporal_words_renamed(active: bool):
    """ENHSP's parser reserves PDDL 2.1's temporal words in every problem: an object named
    `start` made it report a solvable problem unsolvable. While active, UP's PDDL writer
    renames such names (`start_`) as it does for temporal problems; plans are read back
    through the writer's own name map, so they name the original objects."""
    added = TEMPORAL_PDDL_KEYWORDS - GENERAL_PDDL_KEYWORDS if active else set()
    GENERAL_PDDL_KEYWORDS.update(added)
    try:
        yield
    finally:
        GENERAL_PDDL_KEYWORDS.difference_update(added)


def without_empty_types(problem: upm.Problem) -> upm.Problem:
    """`problem` without the fluents and actions that have a parameter of a type with no
    objects, when nothing that stays mentions them; else `problem` itself."""
    empty = {kind for kind in problem.user_types if next(problem.objects(kind), None) is None}
    dead_fluents = {f for f in problem.fluents if any(p.type in empty for p in f.signature)}
    dead_actions = [a for a in problem.actions if any(p.type in empty for p in a.parameters)]
    if not dead_fluents and not dead_actions:
        return problem
    kept = [a for a in problem.actions if a not in dead_actions]
    if any(mentions(e, dead_fluents) for e in expressions(problem, kept)):
        return problem
    return rebuilt(problem, dead_fluents, kept)


def expressions(problem: upm.Problem, actions: list) -> list:
    """Every expression of the goals, the kept actions and the metrics."""
    found = list(problem.goals)
    for action in actions:
        if isinstance(action, upm.DurativeAction):  # conditions by time
            found += [c for group in action.conditions.values() for c in group]
        else:
            found += getattr(action, "preconditions", [])
        for effect in effects_of(action):
            found += [effect.fluent, effect.value, effect.condition]
    found += [e.fluent for group in problem.timed_effects.values() for e in group]
    for metric in problem.quality_metrics:
        found += list(getattr(metric, "costs", {}).values())
        found += [e for e in [getattr(metric, "expression", None)] if e is not None]
    return found


def mentions(expression, fluents: set) -> bool:
    todo = [expression]
    while todo:
        node = todo.pop()
        if node.is_fluent_exp() and node.fluent() in fluents:
            return True
        todo.extend(node.args)
    return False


def rebuilt(problem: upm.Problem, dead_fluents: set, actions: list) -> upm.Problem:
    """A copy of `problem` with only the given actions and without `dead_fluents`."""
    copy = upm.Problem(problem.name, problem.environment)
    for kind in problem.user_types:
        copy._add_user_type(kind)
    defaults = problem.fluents_defaults
    for fluent in problem.fluents:
        if fluent not in dead_fluents:
            copy.add_fluent(fluent, default_initial_value=defaults.get(fluent))
    copy.add_objects(problem.all_objects)
    copy.add_actions(actions)
    for fluent_expression, value in problem.explicit_initial_values.items():
        if fluent_expression.fluent() not in dead_fluents:
            copy.set_initial_value(fluent_expression, value)
    for goal in problem.goals:
        copy.add_goal(goal)
    for timing, effects in problem.timed_effects.items():
        for effect in effects:
            copy.add_timed_effect(timing, effect.fluent, effect.value, effect.condition)
    for metric in problem.quality_metrics:
        if isinstance(metric, MinimizeActionCosts):  # its costs name the actions left out too
            metric = MinimizeActionCosts({a: c for a, c in metric.costs.items() if a in actions},
                                         metric.default, problem.environment)
        copy.add_quality_metric(metric)
    return copy
