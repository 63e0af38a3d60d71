"""What the command line defers to start quickly (`tampddl/commands/startup.py`): networkx.

Each check runs in a fresh process, as the stand-in only acts before UP's modules are imported.
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
DOORS = ROOT / "examples" / "doors"

# Runs a command as `tampddl.cli.main` does (without its final `os._exit`), then says whether
# networkx was imported.
COMMAND = """
import sys, time
from tampddl.cli import run_command
status = run_command(sys.argv[1:], time.monotonic())
print("networkx" in sys.modules, status)
"""

# Uses networkx through UP: the causal graph of a two-action problem, and its plan made a
# partial-order plan (SequentialPlan.convert_to builds the graph with networkx).
REAL_USE = """
import json, sys
if sys.argv[1] == "deferred":
    from tampddl.commands.startup import defer_networkx
    defer_networkx()
from unified_planning.shortcuts import *
from unified_planning.model.problem import generate_causal_graph
from unified_planning.plans import ActionInstance, PlanKind, SequentialPlan
imported_with_up = "networkx" in sys.modules
a, b = Fluent("a"), Fluent("b")
first, second = InstantaneousAction("first"), InstantaneousAction("second")
first.add_effect(a, True)
second.add_precondition(a)
second.add_effect(b, True)
problem = Problem("two")
for fluent in (a, b):
    problem.add_fluent(fluent, default_initial_value=False)
problem.add_actions([first, second])
problem.add_goal(b)
plan = SequentialPlan([ActionInstance(first), ActionInstance(second)])
graph, _ = generate_causal_graph(problem)
order = plan.convert_to(PlanKind.PARTIAL_ORDER_PLAN, problem)
import networkx
import unified_planning.model.problem as problem_module
print(json.dumps({
    "imported_with_up": imported_with_up,
    "graph": sorted(map(str, graph.edges)),
    "order": sorted(str(edge) for edge in order._graph.edges),
    "real_classes": [isinstance(graph, networkx.DiGraph), type(order._graph) is networkx.DiGraph],
    "up_holds_real": problem_module.nx is networkx,
    "networkx_complete": hasattr(networkx.algorithms, "topological_sort"),
}))
"""


def python(*argv: str) -> str:
    done = subprocess.run([sys.executable, *argv], capture_output=True, text=True, cwd=ROOT,
                          timeout=120)
    assert done.returncode == 0, done.stderr
    return done.stdout.strip().splitlines()[-1]


@pytest.mark.parametrize("command, problem", [("lint", "doors-2.pddl"), ("solve", "doors-1.pddl")])
def test_the_command_line_does_not_import_networkx(command, problem):
    imported, status = python("-c", COMMAND, command, str(DOORS / "domain.pddl"),
                              str(DOORS / problem)).split()
    assert (imported, status) == ("False", "0")


def test_networkx_used_through_up_after_the_stand_in_is_the_real_one():
    deferred = json.loads(python("-c", REAL_USE, "deferred"))
    plain = json.loads(python("-c", REAL_USE, "plain"))
    assert deferred["imported_with_up"] is False and plain["imported_with_up"] is True
    assert deferred["graph"] == plain["graph"] and deferred["graph"]
    assert deferred["order"] == plain["order"] and deferred["order"]
    assert deferred["real_classes"] == plain["real_classes"] == [True, True]
    assert deferred["up_holds_real"] is True and deferred["networkx_complete"] is True
