"""TAMPEST's steps over one incremental z3 solver: the SMT solver where a number is not a
counter, or on request (`--tampest-solver z3`)."""

from __future__ import annotations

import unified_planning.model as upm
import z3

from tampddl.solve.tampest.encoding import Encoding

UNLIMITED = 4294967295  # z3's "no limit" for timeout and max_conflicts


class Z3Steps:
    """Steps, lemmas, goals and checks over one incremental z3 solver (`Encoding`'s terms):
    the SMT solver where a number is not a counter, or on request."""

    def __init__(self, encoding: Encoding):
        self.encoding = encoding
        self.solver = z3.SolverFor("QF_FD") if encoding.finite else z3.Solver()
        self.solver.add(*encoding.initial())
        self.goals: dict[int, z3.BoolRef] = {}

    def add_step(self) -> None:
        self.solver.add(*self.encoding.step())

    def lemma(self, conditions: dict[str, upm.FNode]) -> z3.BoolRef:
        return self.encoding.refinement(conditions)

    def add_lemma(self, lemma: z3.BoolRef, t: int) -> None:
        self.solver.add(self.encoding.at_step(lemma, t))

    def add_goal(self, h: int) -> None:
        goal = self.goals[h] = z3.Bool(f"goal_{h}")
        self.solver.add(z3.Implies(goal, self.encoding.goal(h)))

    def check(self, h: int, max_conflicts: int | None, timeout: float | None) -> bool | None:
        self.solver.set("timeout", UNLIMITED if timeout is None
                        else max(1, int(timeout * 1000)))
        self.solver.set("max_conflicts", UNLIMITED if max_conflicts is None else max_conflicts)
        answer = self.solver.check(self.goals[h])
        return None if answer == z3.unknown else answer == z3.sat

    def reason_unknown(self) -> str:
        return self.solver.reason_unknown()

    def conflicts(self) -> int:
        return conflicts(self.solver)

    def plan_names(self, h: int) -> list[list[str]]:
        return self.encoding.plan_names(self.solver.model(), h)

    def close(self) -> None:
        pass  # z3 frees the solver with its last reference


def conflicts(solver: z3.Solver) -> int:
    """The solver's SAT conflicts so far (z3 counts them over all its checks)."""
    statistics = solver.statistics()
    return sum(statistics.get_key_value(key) for key in statistics.keys()
               if key in ("sat conflicts", "conflicts"))
