"""The value of a problem's metric on a plan, as Fast Downward prints it next to the steps."""

from __future__ import annotations

from fractions import Fraction

import unified_planning.model as upm
from unified_planning.engines.sequential_simulator import (
    evaluate_quality_metric, evaluate_quality_metric_in_initial_state)
from unified_planning.model.walkers import StateEvaluator
from unified_planning.shortcuts import SequentialSimulator

from tampddl.abstraction.problem import Refinements, abstract_problem
from tampddl.lower.plans import plan_from_steps


def plan_metric(problem: upm.Problem, steps) -> int | float | None:
    """The first quality metric's value after `steps`; None when the problem has none.
    Action costs are looked up by action name: the simulator runs on the abstract problem,
    whose actions are copies."""
    if not problem.quality_metrics:
        return None
    metric = problem.quality_metrics[0]
    if metric.is_minimize_makespan():  # `total-time`: one time step per action here
        return len(steps)
    abstract = abstract_problem(problem, Refinements())
    evaluator = StateEvaluator(abstract)
    with SequentialSimulator(problem=abstract) as simulator:
        state = simulator.get_initial_state()
        value = evaluate_quality_metric_in_initial_state(simulator, metric)
        for instance in plan_from_steps(abstract, steps).actions:
            following = simulator.apply(state, instance)
            if metric.is_minimize_action_costs():
                value += action_cost(problem, metric, instance, state, evaluator)
            else:
                value = evaluate_quality_metric(simulator, metric, value, state,
                                                instance.action, instance.actual_parameters,
                                                following)
            state = following
    return number(value)


def action_cost(problem: upm.Problem, metric, instance, state, evaluator) -> Fraction:
    original = problem.action(instance.action.name)
    cost = metric.get_action_cost(original)
    if cost is None:
        return Fraction(0)
    em = problem.environment.expression_manager
    binding = {em.ParameterExp(p): v for p, v in zip(original.parameters,
                                                      instance.actual_parameters)}
    return Fraction(evaluator.evaluate(cost.substitute(binding), state).constant_value())


def number(value) -> int | float:
    value = Fraction(value)
    return int(value) if value.denominator == 1 else float(value)
