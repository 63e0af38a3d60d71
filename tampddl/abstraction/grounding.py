"""Grounding the abstract problem: UP 1.3's enumeration and simplification, built faster.

The parameters each lifted action takes are UP's (`GrounderHelper.get_possible_parameters`:
every object of each parameter's type, pruned by the static Boolean preconditions on it), and
so are the ground actions' names, preconditions (simplified with the static fluents' values)
and effects. What differs is how they are built: UP substitutes with a generic walker and
type-checks every argument again (about 2 ms per ground action), and `Problem.add_action`
compares each new name with every action added before (quadratic: most of a minute on the
10-rover Rovers map). Here one memoised substitution rebuilds only the nodes that hold a
parameter, and the actions are added after one check of their names as a set.

UP's pruning by static conditions is also fixed: it removes an object once per condition
that rules it out, so an object ruled out by two conditions (say `(road ?a ?b)` and
`(connected ?a ?b)`) stops it with "list.remove(x): x not in list". The helper class is
created inside UP's compiler, so the fix replaces that one method of it.
"""

from __future__ import annotations

from typing import Callable

import unified_planning.model as upm
from unified_planning.engines import CompilationKind
from unified_planning.engines.compilers.grounder import Grounder, GrounderHelper
from unified_planning.engines.compilers.utils import (check_and_simplify_preconditions,
                                                      get_fresh_name)
from unified_planning.exceptions import UPConflictingEffectsException, UPProblemDefinitionError
from unified_planning.model.metrics import MinimizeActionCosts
from unified_planning.model.operators import OperatorKind as Op
from unified_planning.plans import ActionInstance

# kinds whose nodes bind variables: the fast substitution leaves them to UP's walker
BINDERS = {Op.EXISTS, Op.FORALL}


def purge_items_list(helper: GrounderHelper, items_list, params, conds):
    """UP's pruning, each object removed at most once: it stays where every static
    condition on its parameter allows it."""
    em = helper._problem.environment.expression_manager
    pruned = []
    for param, objects in zip(params, items_list):
        kept = list(objects)
        for condition in conds:
            position = next((i for i, arg in enumerate(condition.args)
                             if arg == em.ParameterExp(param)), None)
            if position is not None:
                valid = helper._bool_static_fluent_valid_parameters(condition, position)
                kept = [o for o in kept if o in valid]
        pruned.append(kept)
    return pruned


GrounderHelper._purge_items_list = purge_items_list

MapBack = Callable[[ActionInstance], ActionInstance]


def ground_problem(problem: upm.Problem) -> tuple[upm.Problem, MapBack]:
    """The grounded problem and the map back from its actions to the lifted ones."""
    if not fast_groundable(problem):
        return up_ground_problem(problem)
    return FastGrounder(problem).run()


def up_ground_problem(problem: upm.Problem) -> tuple[upm.Problem, MapBack]:
    """UP's own grounder (for what `FastGrounder` does not take, and to compare with)."""
    result = Grounder().compile(problem, CompilationKind.GROUNDING)
    return result.problem, result.map_back_action_instance


def fast_groundable(problem: upm.Problem) -> bool:
    """Instantaneous actions without simulated effects, action costs the only metric."""
    return all(isinstance(a, upm.InstantaneousAction) and a.simulated_effect is None
               for a in problem.actions) \
        and all(m.is_minimize_action_costs() for m in problem.quality_metrics)


def add_ground_actions(problem: upm.Problem, actions: list) -> None:
    """`Problem.add_action` for many parameter-free actions whose names are fresh among the
    objects and fluents (`get_fresh_name`): their names checked against the actions once,
    as a set (add_action compares each with every action before it), then appended;
    there are no parameter types for add_action to register."""
    names = {a.name for a in actions} | {a.name for a in problem.actions}
    if len(names) < len(actions) + len(problem.actions):
        raise UPProblemDefinitionError("two ground actions have the same name")
    problem._actions.extend(actions)


class FastGrounder:
    def __init__(self, problem: upm.Problem):
        self.problem = problem
        self.em = problem.environment.expression_manager
        self.helper = GrounderHelper(problem)  # its enumeration and static simplifier
        self.lifted: dict[str, tuple[upm.Action, tuple[upm.FNode, ...]]] = {}

    def run(self) -> tuple[upm.Problem, MapBack]:
        ground = self.problem.clone()
        ground.name = f"grounder_{self.problem.name}"
        ground.clear_actions()
        actions = []
        for action in self.problem.actions:
            for parameters in self.helper.get_possible_parameters(action):
                made = self.ground_action(action, tuple(parameters))
                if made is not None:
                    actions.append(made)
                    self.lifted[made.name] = (action, tuple(parameters))
        add_ground_actions(ground, actions)
        self.ground_metrics(ground, actions)
        return ground, self.map_back

    def map_back(self, instance: ActionInstance) -> ActionInstance:
        lifted, parameters = self.lifted[instance.action.name]
        return ActionInstance(lifted, parameters)

    def ground_action(self, action: upm.InstantaneousAction,
                      parameters: tuple[upm.FNode, ...]) -> upm.InstantaneousAction | None:
        """UP's `create_action_with_given_subs` with the fast substitution; None when the
        preconditions simplify to false or two effects conflict."""
        name = get_fresh_name(self.problem, action.name, [str(p) for p in parameters])
        if not action.parameters:
            return action.clone()
        subs = self.bindings(action, parameters)
        memo: dict[upm.FNode, upm.FNode] = {}
        made = upm.InstantaneousAction(name, _env=self.problem.environment)
        made._set_preconditions([substitute(c, subs, memo, self.em)
                                 for c in action.preconditions])
        for effect in action.effects:
            condition = self.helper.simplifier.simplify(
                substitute(effect.condition, subs, memo, self.em))
            if condition.is_false():
                continue
            try:
                made._add_effect_instance(upm.Effect(
                    substitute(effect.fluent, subs, memo, self.em),
                    substitute(effect.value, subs, memo, self.em),
                    condition, effect.kind, effect.forall))
            except UPConflictingEffectsException:
                return None
        feasible, _ = check_and_simplify_preconditions(self.problem, made,
                                                       self.helper.simplifier)
        return made if feasible else None

    def bindings(self, action: upm.Action,
                 parameters: tuple[upm.FNode, ...]) -> dict[upm.FNode, upm.FNode]:
        """Each of the action's parameters (as an expression) → its object."""
        return {self.em.ParameterExp(p): v for p, v in zip(action.parameters, parameters)}

    def ground_metrics(self, ground: upm.Problem, actions: list) -> None:
        """Action costs on the ground actions (UP's `ground_minimize_action_costs_metric`)."""
        ground.clear_quality_metrics()
        for metric in self.problem.quality_metrics:
            costs = {}
            for made in actions:
                lifted, parameters = self.lifted[made.name]
                cost = metric.get_action_cost(lifted)
                if cost is not None:
                    costs[made] = self.helper.simplifier.simplify(
                        substitute(cost, self.bindings(lifted, parameters), {}, self.em))
            ground.add_quality_metric(MinimizeActionCosts(costs))


def substitute(node: upm.FNode, subs: dict[upm.FNode, upm.FNode],
               memo: dict[upm.FNode, upm.FNode], em) -> upm.FNode:
    """`node` with the parameters in `subs` replaced; nodes without them are shared as
    they are (UP hash-conses expressions, so rebuilding returns the same node)."""
    found = memo.get(node)
    if found is not None:
        return found
    if node in subs:
        found = subs[node]
    elif not node.args:
        found = node
    elif node.node_type in BINDERS:
        found = node.substitute(subs)
    else:
        args = tuple(substitute(a, subs, memo, em) for a in node.args)
        same = all(a is b for a, b in zip(args, node.args))
        found = node if same else em.create_node(node.node_type, args,
                                                 node._content.payload)
    memo[node] = found
    return found


def has_parameters(node: upm.FNode) -> bool:
    return node.is_parameter_exp() or any(has_parameters(a) for a in node.args)
