"""TAMPEST (the paper's Algorithm 3): an incremental SAT/SMT planner whose refinements are
lemmas. `search` is the loop over horizons and motion time limits; `encoding` the planning
encoding over z3 terms (and the structure analysis both solvers share); `cnf` the same
encoding as CNF for Glucose; `smt` the steps over z3's incremental solver.

This module is what a planner choice needs (`--planner tampest`) and imports no solver."""

from __future__ import annotations

from dataclasses import dataclass

# steps: ten doors with ten extra places need 31, eight Delivery parcels 32; with the SAT
# solver, horizons past what a plan needs cost little (steps may be empty)
DEFAULT_HORIZON = 100


@dataclass(frozen=True)
class TampestPlanner:
    """`--planner tampest`: tells `solve_in_child` to run TAMPEST, not the meta-engine."""

    horizon: int = DEFAULT_HORIZON
    solver: str = "auto"
    name: str = "tampest"
