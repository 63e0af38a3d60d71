"""The proofs that no plan exists (`abstraction/no_plan.py`), as every engine asks them:
once before its search, again when proven refinements arrive (while the checks took at most
`SHARE` of the run), and when a planner that proves nothing ends without a plan."""

from __future__ import annotations

from tampddl.abstraction.no_plan import NoPlanProver
from tampddl.abstraction.problem import Refinements
from tampddl.solve.result import Outcome, SolveResult, Statistics

SHARE = 0.1  # after the first, proofs are tried while they took at most this share of a run
FLOOR = 5.0  # seconds: a short run may spend SHARE of this much (on a loaded machine a first
# proof can take a few tenths of a second, and the second must not depend on the load)


def no_plan_result(prover: NoPlanProver, statistics: Statistics,
                   refinements: Refinements | None = None,
                   elapsed: float = 0.0, last: bool = False) -> SolveResult | None:
    """The unsolvable result when a proof holds, else None; counted in `statistics`. The
    `last` check, before a run ends without a plan, is made whatever the share: otherwise
    the same input would end proven on a fast machine and unproven on a loaded one."""
    if not last and statistics.no_plan_checks and prover.seconds > SHARE * max(elapsed, FLOOR):
        return None
    before = prover.seconds
    proof = prover.prove(refinements)
    statistics.no_plan_checks += 1
    statistics.no_plan_check_time += prover.seconds - before
    if proof is None:
        return None
    return SolveResult(Outcome.UNSOLVABLE, message=proof.message(), proof=proof)
