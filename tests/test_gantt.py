"""The Gantt chart of a timed plan: a PNG, a row per movable, bars that never overlap."""

from __future__ import annotations

from pathlib import Path

from PIL import Image

from tampddl.gantt import MAKESPAN, WIDTH, draw_gantt, gantt_bars
from tampddl.plan_files import TimedStep

PLAN = [TimedStep(0.0, "move", ("r1", "s", "b0"), 12.5),
        TimedStep(12.5, "open", ("r1", "d0"), 2.0),
        TimedStep(14.5, "move", ("r1", "b0", "g"), 2.75),
        TimedStep(3.0, "move", ("r2", "a", "b"), 10.0)]


def overlap(p: tuple[float, ...], q: tuple[float, ...]) -> bool:
    """Rectangles (x0, y0, x1, y1) that share area, not just an edge."""
    return p[0] < q[2] and q[0] < p[2] and p[1] < q[3] and q[1] < p[3]


def assert_no_bars_overlap(bars) -> None:
    for k, bar in enumerate(bars):
        for other in bars[k + 1:]:
            assert not overlap(bar.box, other.box), (bar, other)


def test_the_chart_is_a_png_of_one_row_per_movable_with_the_makespan(tmp_path: Path) -> None:
    output = tmp_path / "charts" / "plan.png"
    bars = draw_gantt(PLAN, output, "doors-2")
    image = Image.open(output)
    assert image.format == "PNG" and image.width == WIDTH and 100 < image.height < 250
    assert [bar.row for bar in bars] == ["r1", "r2", "r1", "r1"]  # by start
    assert {bar.row: int(bar.box[1]) for bar in bars} == {"r1": 0, "r2": 1}
    assert [bar.label for bar in bars if bar.row == "r1"] == ["move s b0", "open d0", "move b0 g"]
    assert bars[-1].box[2] == 17.25
    right_edge = [image.convert("RGB").getpixel((x, y)) for x in range(WIDTH - 20, WIDTH)
                  for y in range(image.height)]
    assert MAKESPAN in right_edge  # the makespan line ends the time axis


def test_steps_of_one_row_one_after_another_share_its_lane_without_overlap() -> None:
    bars = gantt_bars(PLAN)
    assert all(bar.lane == 0 for bar in bars)
    assert_no_bars_overlap(bars)


def test_steps_of_one_row_at_once_are_drawn_in_lanes(tmp_path: Path) -> None:
    clash = PLAN + [TimedStep(13.0, "move", ("r1", "x", "y"), 3.0),
                    TimedStep(13.5, "wave", ("r1",), 1.0)]
    bars = draw_gantt(clash, tmp_path / "clash.png", "two motions of r1 at once")
    assert sorted(bar.lane for bar in bars if bar.row == "r1") == [0, 0, 0, 1, 2]
    assert_no_bars_overlap(bars)


def test_rows_can_be_given_per_step_and_an_empty_plan_draws(tmp_path: Path) -> None:
    bars = gantt_bars(PLAN, rows={1: "d0"})
    assert [bar.row for bar in bars] == ["r1", "r2", "d0", "r1"]
    assert gantt_bars([TimedStep(0.0, "tick", (), 1.0)])[0].row == "tick"
    draw_gantt([], tmp_path / "empty.png", "no steps")
    assert Image.open(tmp_path / "empty.png").width == WIDTH
