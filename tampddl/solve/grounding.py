"""UP 1.3's grounder, with its pruning by static conditions fixed.

UP prunes each parameter's objects by the static Boolean preconditions on it, but removes an
object once per condition that rules it out, so an object ruled out by two conditions (say
`(road ?a ?b)` and `(connected ?a ?b)`) stops it with "list.remove(x): x not in list". The
helper class is created inside UP's compiler, so the fix replaces that one method of it.
"""

from __future__ import annotations

import unified_planning.model as upm
from unified_planning.engines import CompilationKind
from unified_planning.engines.compilers.grounder import Grounder, GrounderHelper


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


def ground_problem(problem: upm.Problem):
    """The grounded problem and the map back from its actions to the lifted ones."""
    result = Grounder().compile(problem, CompilationKind.GROUNDING)
    return result.problem, result.map_back_action_instance
