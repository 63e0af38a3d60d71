"""A Gantt chart of a timed plan: one row per movable, a bar per step from its start to its
end labelled with the action, the time axis in seconds and a line at the makespan; a PNG.

Steps of one row that overlap in time (two motions of one robot at once, which a valid plan
never has) are drawn in lanes of the row, one above the other, so no bar hides another.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

from PIL import Image, ImageDraw

from tampddl.plan_files import TimedStep, TimedSteps, makespan
from tampddl.render import FONT, MOVABLE_COLOURS

WIDTH = 900  # pixels, as wide as render's pictures
ROW_HEIGHT = 34  # pixels per row, split between its lanes
PAD = 12  # pixels around the chart
TITLE_HEIGHT, AXIS_HEIGHT = 24, 34
BAR_GAP = 0.15  # of a lane's height, left free above and below its bars
MAKESPAN = (200, 0, 0)
AXIS = (60, 60, 60)
GRID = (225, 225, 225)
LABEL = (255, 255, 255)


@dataclass(frozen=True)
class GanttBar:
    """A step's bar: `box` is (start, top, end, bottom) in seconds and rows (row i spans
    [i, i + 1], its lanes split it from the top)."""

    step: int  # index in the plan's steps
    row: str
    lane: int
    label: str
    box: tuple[float, float, float, float]


def row_names(steps: TimedSteps, rows: dict[int, str] | None = None) -> list[str]:
    """Each step's row: `rows[i]` where given, else the step's first argument (the movable
    of a motion), else its action's name."""
    rows = rows or {}
    return [rows.get(i, step.args[0] if step.args else step.name) for i, step in enumerate(steps)]


def gantt_bars(steps: TimedSteps, rows: dict[int, str] | None = None) -> list[GanttBar]:
    """The bars of the chart, rows in the order they first act."""
    names = row_names(steps, rows)
    order = sorted(range(len(steps)), key=lambda i: steps[i].start)
    row_index = {name: k for k, name in enumerate(dict.fromkeys(names[i] for i in order))}
    lanes = {i: lane for name in row_index for i, lane in
             _lanes([j for j in order if names[j] == name], steps).items()}
    count = {name: 1 + max(lanes[i] for i in order if names[i] == name) for name in row_index}
    bars = []
    for i in order:
        step, name = steps[i], names[i]
        height = 1.0 / count[name]
        top = row_index[name] + lanes[i] * height
        box = (step.start, top + BAR_GAP * height, step.end, top + (1 - BAR_GAP) * height)
        bars.append(GanttBar(i, name, lanes[i], _label(step, name), box))
    return bars


def _lanes(indices: list[int], steps: TimedSteps) -> dict[int, int]:
    """A lane for each step of one row (given by start): the first lane free by its start."""
    ends: list[float] = []  # when each lane's last bar ends
    lanes = {}
    for i in indices:
        lane = next((k for k, end in enumerate(ends) if end <= steps[i].start), len(ends))
        if lane == len(ends):
            ends.append(0.0)
        ends[lane] = steps[i].end
        lanes[i] = lane
    return lanes


def _label(step: TimedStep, row: str) -> str:
    """The action and its arguments, but for the row's movable."""
    args = step.args[1:] if step.args and step.args[0] == row else step.args
    return " ".join([step.name, *args])


def draw_gantt(steps: TimedSteps, path: Path, title: str,
               rows: dict[int, str] | None = None) -> list[GanttBar]:
    """Draw the chart of `steps` into the PNG at `path`; the bars drawn."""
    bars = gantt_bars(steps, rows)
    row_count = len({bar.row for bar in bars}) or 1
    left = PAD + max((FONT.getlength(bar.row) for bar in bars), default=0) + PAD
    height = TITLE_HEIGHT + row_count * ROW_HEIGHT + AXIS_HEIGHT + 2 * PAD
    image = Image.new("RGB", (WIDTH, int(height)), "white")
    draw = ImageDraw.Draw(image)
    end = makespan(steps)
    chart = _Chart(left, PAD + TITLE_HEIGHT, (WIDTH - PAD - left) / (end or 1.0))
    draw.text((PAD, PAD), title, fill=AXIS, font=FONT)
    _draw_axis(draw, chart, end, row_count)
    _draw_bars(draw, chart, bars)
    _draw_makespan(draw, chart, end, row_count)
    path.parent.mkdir(parents=True, exist_ok=True)
    image.save(path)
    return bars


@dataclass(frozen=True)
class _Chart:
    """Seconds and rows to pixels."""

    left: float
    top: float
    scale: float  # pixels per second

    def x(self, seconds: float) -> float:
        return self.left + seconds * self.scale

    def y(self, rows: float) -> float:
        return self.top + rows * ROW_HEIGHT


def _draw_axis(draw: ImageDraw.ImageDraw, chart: _Chart, end: float, row_count: int) -> None:
    """Ticks in seconds at a round step, a faint line across the rows at each."""
    bottom = chart.y(row_count)
    step = _tick_step(end)
    for k in range(int(end / step + 1e-9) + 1):
        x = chart.x(k * step)
        draw.line([(x, chart.top), (x, bottom)], fill=GRID)
        draw.line([(x, bottom), (x, bottom + 4)], fill=AXIS)
        text = f"{k * step:g}"
        draw.text((x - FONT.getlength(text) / 2, bottom + 6), text, fill=AXIS, font=FONT)
    draw.line([(chart.left, bottom), (chart.x(end), bottom)], fill=AXIS)
    draw.text((chart.left, bottom + 20), "time (s)", fill=AXIS, font=FONT)


def _tick_step(end: float) -> float:
    """1, 2 or 5 times a power of ten, giving at most ten ticks up to `end`."""
    if end <= 0:
        return 1.0
    power = 10.0 ** math.floor(math.log10(end / 10))
    return next(m * power for m in (1, 2, 5, 10) if end / (m * power) <= 10)


def _draw_bars(draw: ImageDraw.ImageDraw, chart: _Chart, bars: list[GanttBar]) -> None:
    colours = {row: MOVABLE_COLOURS[k % len(MOVABLE_COLOURS)]
               for k, row in enumerate(dict.fromkeys(bar.row for bar in bars))}
    for k, row in enumerate(colours):  # rows in the order of `gantt_bars`
        draw.text((PAD, chart.y(k + 0.5) - 5), row, fill=AXIS, font=FONT)
    for bar in bars:
        x0, top, x1, bottom = bar.box
        box = (chart.x(x0), chart.y(top), max(chart.x(x1), chart.x(x0) + 2), chart.y(bottom))
        draw.rectangle(box, fill=colours[bar.row], outline=AXIS)
        text = _fitting(bar.label, box[2] - box[0] - 4)
        if text:
            draw.text((box[0] + 3, (box[1] + box[3]) / 2 - 5), text, fill=LABEL, font=FONT)


def _fitting(label: str, width: float) -> str:
    """The label, or just its action, or nothing: what fits in `width` pixels."""
    for text in (label, label.split(" ", 1)[0]):
        if FONT.getlength(text) <= width:
            return text
    return ""


def _draw_makespan(draw: ImageDraw.ImageDraw, chart: _Chart, end: float, row_count: int) -> None:
    x = chart.x(end)
    for y in range(int(chart.top), int(chart.y(row_count)), 6):  # dashed
        draw.line([(x, y), (x, y + 3)], fill=MAKESPAN, width=2)
    text = f"makespan {end:.3f} s"
    draw.text((max(PAD, x - FONT.getlength(text)), chart.top - 12), text, fill=MAKESPAN,
              font=FONT)
