"""Drawing more configurations when a solve is stuck: PDDLStream's incremental idea at the
command level. A solve of a problem whose manifest has regions that ends without a plan,
for a reason more draws could change, loads the problem again with every region's count
doubled (the earlier draws stay, `motion/regions.py`) and solves again, within what is
left of the same `--timeout`, up to `--max-draws` per region."""

from __future__ import annotations

from dataclasses import dataclass, field

from tampddl.solve.result import Outcome, RunReport

DEFAULT_DRAW_FACTOR = 4  # --max-draws by default: 4 times each region's count
MORE_DRAWS_CAN_CHANGE = (Outcome.UNSOLVABLE, Outcome.UNSOLVED)  # not errors, not time-outs


@dataclass
class DrawRounds:
    """The rounds of a solve so far: how many, and what each region asked for and drew."""

    limits: dict[str, int]  # region → the most draws it may give
    asked: dict[str, int]  # region → the draws asked for in the last round
    drawn: dict[str, int] = field(default_factory=dict)  # region → the draws it gave
    rounds: int = 1

    def can_draw_more(self) -> bool:
        """Whether another round would draw something new: a region gave all it was asked
        for (a region that gave fewer is full) and may give more."""
        return any(self.drawn.get(name, 0) >= asked and asked < self.limits[name]
                   for name, asked in self.asked.items())

    def more(self) -> dict[str, int]:
        """The next round's draws per region: twice as many, up to the limit."""
        return {name: min(2 * asked, self.limits[name]) for name, asked in self.asked.items()}

    def advance(self, asked: dict[str, int], manifest) -> None:
        """The next round loaded: what was asked for and what each region gave."""
        self.asked, self.drawn = asked, drawn_per_region(manifest)
        self.rounds += 1

    def record(self) -> dict:
        """The statistics file's keys."""
        return {"draw_rounds": self.rounds, "draws": dict(self.drawn)}


def draw_rounds(manifest, max_draws: int | None) -> DrawRounds | None:
    """The first round of a manifest with regions, or None without."""
    if manifest is None or not manifest.regions:
        return None
    counts = {name: region.count for name, region in manifest.regions.items()}
    limits = {name: max(count, max_draws if max_draws is not None
                        else DEFAULT_DRAW_FACTOR * count)
              for name, count in counts.items()}
    rounds = DrawRounds(limits, counts)
    rounds.drawn = drawn_per_region(manifest)
    return rounds


def drawn_per_region(manifest) -> dict[str, int]:
    drawn = {name: 0 for name in manifest.regions}
    for region in manifest.drawn.values():
        drawn[region] += 1
    return drawn


def draws_phrase(per_region: dict[str, int]) -> str:
    """"3 draws per region", or "draws dock 3, shelf 6" when the regions differ."""
    counts = set(per_region.values())
    if len(counts) == 1:
        (count,) = counts
        return f"{count} draw{'' if count == 1 else 's'} per region"
    return "draws " + counts_phrase(per_region)


def counts_phrase(per_region: dict[str, int]) -> str:
    """"6", or "dock 3, shelf 6" when the regions differ."""
    counts = set(per_region.values())
    if len(counts) == 1:
        return str(counts.pop())
    return ", ".join(f"{name} {count}" for name, count in per_region.items())


def stuck(report: RunReport) -> bool:
    return report.outcome in MORE_DRAWS_CAN_CHANGE


def honest_ending(report: RunReport, rounds: DrawRounds) -> RunReport:
    """No plan after the last round: a proof that no plan exists holds for these draws only,
    so the run ends unsolved (exit code 12), not unsolvable."""
    if report.outcome is not Outcome.UNSOLVABLE:
        return report
    message = (f"unsolvable with {draws_phrase(rounds.drawn)}: the proof holds for these "
               "draws only, more may give a plan (--max-draws)")
    if report.message:
        message += f"; {report.message}"
    return RunReport(Outcome.UNSOLVED, statistics=report.statistics, message=message,
                     proof=report.proof)

