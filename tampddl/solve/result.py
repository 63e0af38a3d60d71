"""What one solve run returns, in names only (no UP objects), so that it can cross a
process boundary: the meta-engine and TAMPEST in a forked child, PDDLStream in a process of
its own."""

from __future__ import annotations

from dataclasses import dataclass, field

from tampddl.solve.meta import Outcome, Statistics


@dataclass
class RunReport:
    """What crosses the process boundary: names only, no UP objects."""

    outcome: Outcome
    steps: list[tuple[str, tuple[str, ...]]] = field(default_factory=list)
    paths: dict[int, list[list[tuple[float, ...]]]] = field(default_factory=dict)
    statistics: Statistics = field(default_factory=Statistics)
    message: str = ""
    solver_pid: int | None = None  # the child, whose process group was killed at the end
    metric: float | None = None  # the plan's value of the problem's metric, if it has one
