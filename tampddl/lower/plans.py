"""Plans over a lowered problem: a plan written in names (a plan file, PDDLStream's answer, a
caller's list) checked against the UP problem and turned into UP's `SequentialPlan`. Beside
`UpLowering.task_step` and `up_step`, which map the names of renamed or copied actions."""

from __future__ import annotations

import unified_planning.model as upm
from unified_planning.plans import ActionInstance, SequentialPlan

from tampddl.suggestions import hint


def plan_from_steps(problem: upm.Problem, steps, to_up=None) -> SequentialPlan:
    """Names to UP: `[("move", ("r1", "s", "g")), ...]`; ValueError saying which step is
    wrong for unknown names, a wrong number of arguments or arguments of the wrong type.
    `to_up` maps a step of the task's actions to UP's (`UpLowering.up_step`)."""
    actions = []
    for number, (name, args) in enumerate(steps, 1):
        if to_up is not None:
            try:
                name, args = to_up(name, tuple(args))
            except ValueError as error:
                raise ValueError(f"step {number}: {error}") from None
        if not problem.has_action(name):
            raise ValueError(f"step {number}: no action `{name}`"
                             + hint(name, (a.name for a in problem.actions)))
        action = problem.action(name)
        if len(args) != len(action.parameters):
            raise ValueError(f"step {number}: `{name}` takes {len(action.parameters)} "
                             f"arguments, given {len(args)}")
        unknown = [a for a in args if not problem.has_object(a)]
        if unknown:
            raise ValueError(f"step {number}: no object `{unknown[0]}`"
                             + hint(unknown[0], (o.name for o in problem.all_objects)))
        objects = [problem.object(a) for a in args]
        for parameter, obj in zip(action.parameters, objects):
            if not parameter.type.is_compatible(obj.type):
                raise ValueError(f"step {number}: `{obj.name}` is not a {parameter.type}")
        actions.append(ActionInstance(action, objects))
    return SequentialPlan(actions, problem.environment)

