"""The paper's Doors grid (24 instances); the generator lives in `tampddl.bench.doors`
(`tampddl bench generate doors`). Kept for the scripts that import it by this name.

    from doors_grid import GRID, write_instance
    domain, problem = write_instance(folder, doors=4, reachable=5, unreachable=5)
"""

from __future__ import annotations

from tampddl.bench.doors import GRIDS, write_instance  # noqa: F401

GRID = GRIDS["paper"]
