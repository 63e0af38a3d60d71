"""Run a task plan through UP's simulator and ground each motion constraint in the state
where its action starts (the paper's semantics: expressions are evaluated there)."""

from __future__ import annotations

from dataclasses import dataclass

import unified_planning.model as upm
from unified_planning.model.walkers import StateEvaluator
from unified_planning.plans import ActionInstance, SequentialPlan
from unified_planning.shortcuts import SequentialSimulator

from tampddl.abstraction.carried import carried_of
from tampddl.abstraction.obstacle_conditions import present
from tampddl.abstraction.problem import motion_constraints


class PlanInvalid(Exception):
    """The task plan does not apply to the problem (a planner or mapping bug)."""


@dataclass(frozen=True)
class GroundMotion:
    """One motion constraint of one plan step, with every expression evaluated."""

    step: int  # 0-based index in the plan
    action: str
    index: int  # which of the action's motion constraints
    movable: upm.Object
    start: upm.Object
    waypoints: tuple[upm.Object, ...]
    obstacles: tuple[tuple[upm.Object, upm.Object], ...]  # (movable, configuration)
    carried: tuple[upm.Object, ...] = ()  # ride with `movable` at their grasps (carried.py)


def ground_motions(problem: upm.Problem, abstract: upm.Problem,
                   plan: SequentialPlan) -> list[GroundMotion]:
    """Every motion of `plan` (for `abstract`, whose actions share names with `problem`)."""
    motions: list[GroundMotion] = []
    evaluator = StateEvaluator(abstract)
    with SequentialSimulator(problem=abstract) as simulator:
        state = simulator.get_initial_state()
        for step, instance in enumerate(plan.actions):
            instance = ActionInstance(abstract.action(instance.action.name),
                                      instance.actual_parameters)
            if not simulator.is_applicable(state, instance):
                raise PlanInvalid(f"step {step + 1} ({instance}) is not applicable")
            original = problem.action(instance.action.name)
            motions += ground_step(step, original, instance, state, evaluator, problem.object)
            state = simulator.apply(state, instance)
        if not simulator.is_goal(state):
            raise PlanInvalid("the plan does not reach the goal")
    return motions


def ground_step(step: int, action, instance: ActionInstance, state,
                evaluator: StateEvaluator, own) -> list[GroundMotion]:
    """`own` finds the problem's object by name: UP's expression manager shares one object
    expression among equal objects (same name and type) of every problem of an environment,
    so an expression's object may come from an earlier problem, with its footprint."""
    em = action.environment.expression_manager
    binding = {em.ParameterExp(p): value
               for p, value in zip(action.parameters, instance.actual_parameters)}

    def value(expression) -> upm.Object:
        return own(evaluator.evaluate(expression.substitute(binding), state).object().name)

    def holds(condition) -> bool:
        return evaluator.evaluate(condition.substitute(binding), state).bool_constant_value()

    result = []
    for index, constraint in enumerate(motion_constraints(action)):
        movable = value(constraint.movable)
        carried = tuple(dict.fromkeys(c for c in map(value, carried_of(constraint))
                                      if c.name != movable.name))
        moving = {movable.name, *(c.name for c in carried)}
        obstacles = tuple((own(obstacle.name), value(pose))
                          for obstacle, pose in present(constraint, holds).items()
                          if obstacle.name not in moving)  # never an obstacle to itself
        result.append(GroundMotion(step, action.name, index, movable, value(constraint.starting),
                                   tuple(value(w) for w in constraint.waypoints), obstacles,
                                   carried))
    return result
