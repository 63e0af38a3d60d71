"""Lower a TAMP problem to plain PDDL that any IPC-style planner reads.

Motion constraints are removed, learned refinements become preconditions, and object
fluents are compiled away (UP's UsertypeFluentsRemover). UP's PDDLWriter may rename things
to keep PDDL names legal, so the result keeps what is needed to read a plan back: the
writer's name lookup and the compilation's map from compiled actions to the original ones.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

import unified_planning.model as upm
from unified_planning.engines import CompilationKind
from unified_planning.io import PDDLReader, PDDLWriter
from unified_planning.plans import SequentialPlan
from unified_planning.shortcuts import Compiler

from tampddl.abstraction.problem import Refinements, abstract_problem

OBJECT_FLUENT_FEATURES = {"OBJECT_FLUENTS", "FLUENTS_IN_OBJECT_ASSIGNMENTS"}


@dataclass
class PlainPddl:
    domain: str
    problem: str
    compiled: upm.Problem
    writer: PDDLWriter
    map_back: Callable | None  # compiled action instance → original one

    def read_plan(self, text: str) -> SequentialPlan:
        """An IPC plan over the written names, as a plan of the original problem."""
        plan = PDDLReader().parse_plan_string(self.compiled, text, self.writer.get_item_named)
        return plan.replace_action_instances(self.map_back) if self.map_back else plan

    def name_map(self) -> dict[str, str]:
        """Written PDDL name → the model's name, for every name the writer changed."""
        names: dict[str, str] = {}
        problem = self.compiled
        items = [*problem.all_objects, *problem.fluents, *problem.actions, *problem.user_types]
        for item in items:
            written = self.writer._get_mangled_name(item)  # the writer's own choice
            if written != item.name:
                names[written] = item.name
        return names

    def write(self, folder: Path, force: bool = False) -> list[Path]:
        folder.mkdir(parents=True, exist_ok=True)
        files = {"domain.pddl": self.domain, "problem.pddl": self.problem,
                 "names.json": json.dumps(self.name_map(), indent=2, sort_keys=True) + "\n"}
        targets = [folder / name for name in files]
        existing = [t for t in targets if t.exists()]
        if existing and not force:
            raise FileExistsError(existing[0])
        for target, text in zip(targets, files.values()):
            target.write_text(text, encoding="utf-8")
        return targets


def lower_to_pddl(problem: upm.Problem, refinements: Refinements | None = None) -> PlainPddl:
    if problem.kind.has_continuous_time():  # durative actions have no motion to abstract
        return plain_pddl(problem)
    return plain_pddl(abstract_problem(problem, refinements or Refinements()))


def plain_pddl(abstract: upm.Problem) -> PlainPddl:
    """PDDL text for a problem without motion constraints (an abstract problem)."""
    compiled, map_back = abstract, None
    if OBJECT_FLUENT_FEATURES & set(abstract.kind.features):
        kind = CompilationKind.USERTYPE_FLUENTS_REMOVING
        with Compiler(problem_kind=abstract.kind, compilation_kind=kind) as compiler:
            result = compiler.compile(abstract, kind)
        compiled, map_back = result.problem, result.map_back_action_instance
    writer = PDDLWriter(compiled)
    return PlainPddl(writer.get_domain(), writer.get_problem(), compiled, writer, map_back)
