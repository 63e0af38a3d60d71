"""Timed plans drawn: the GIF on the plan's clock (robots moving at once, a door drawn open
while it is held), the PNG of the plan's end, the Gantt chart, from `render` and `solve`."""

from __future__ import annotations

import math
from pathlib import Path

import pytest
from PIL import Image

from tampddl.cli import main
from tampddl.frontend import load
from tampddl.gantt import WIDTH
from tampddl.plan_files import makespan, read_timed_paths, read_timed_plan
from tampddl.render import grid_frame
from tampddl.render_timed import (along, draw_plan_gantt, frame_moments, poses_at, state_at,
                                  timed_frame, timed_plan)

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
DOMAIN, PROBLEM = EXAMPLES / "timed" / "domain.pddl", EXAMPLES / "timed" / "hold-door.pddl"


@pytest.fixture(scope="module")
def solved(tmp_path_factory) -> dict[str, Path]:
    """hold-door solved once: r1 drives to the button and holds d0 open, r2 drives through."""
    folder = tmp_path_factory.mktemp("hold-door")
    files = {name: folder / name for name in ("plan.txt", "paths.json", "run.gif", "gantt.png")}
    assert main(["solve", str(DOMAIN), str(PROBLEM), "--plan-file", str(files["plan.txt"]),
                 "--paths-file", str(files["paths.json"]), "--render", str(files["run.gif"]),
                 "--gantt", str(files["gantt.png"])]) == 0
    return files


@pytest.fixture(scope="module")
def task():
    return load(DOMAIN, [PROBLEM]).tasks[0]


def read(files: dict[str, Path], plan: str = "plan.txt"):
    paths, times = read_timed_paths(files["paths.json"])
    return read_timed_plan(files[plan] if plan in files else Path(plan)), paths, times


@pytest.mark.slow
def test_solve_render_writes_a_gif_with_a_frame_every_half_second(solved) -> None:
    steps, _, _ = read(solved)
    with Image.open(solved["run.gif"]) as gif:
        size = gif.size
        count = gif.n_frames
        sizes = set()
        for k in range(count):
            gif.seek(k)
            sizes.add(gif.size)
    assert count == len(frame_moments(makespan(steps))) > 1
    assert sizes == {size} and size[0] == 900


@pytest.mark.slow
def test_r2_moves_only_while_the_door_is_drawn_open(solved, task) -> None:
    steps, paths, times = read(solved)
    plan = timed_plan(task, steps, paths, times)
    moments = frame_moments(makespan(steps))
    poses = [poses_at(task, plan, moment) for moment in moments]
    moving = [k for k in range(1, len(moments)) if poses[k]["r2"] != poses[k - 1]["r2"]]
    assert len(moving) > 10
    assert all("d0" in plan.clear[state_at(plan, moments[k])] for k in moving)
    assert "d0" not in plan.clear[state_at(plan, 0.0)]  # closed until r1 holds it
    assert poses[-1]["r2"][:2] == pytest.approx((9.0, 4.5))  # at g2 in the end
    # the pictures agree: the door's body is filled while closed, clear while open
    legend = []
    closed = timed_frame(task, plan, steps, paths, 0.0, legend)
    opened = timed_frame(task, plan, steps, paths, moments[moving[5]], legend)
    x, y = grid_frame(task.manifest.workspace.grid).point(6.0, 3.3)  # inside d0, off its label
    assert sum(opened.getpixel((round(x), round(y)))) > sum(closed.getpixel((round(x),
                                                                              round(y)))) + 100


@pytest.mark.slow
def test_two_robots_moving_at_once_both_move_in_the_same_frames(solved, task,
                                                               tmp_path: Path) -> None:
    """The solved plan with r2's move started at 2 s, while r1 still drives."""
    lines = solved["plan.txt"].read_text().splitlines()
    shifted = tmp_path / "at-once.txt"
    shifted.write_text("\n".join("2.000:" + line.split(":", 1)[1] if "(move r2" in line
                                 else line for line in lines) + "\n")
    steps, paths, times = read(solved, str(shifted))
    plan = timed_plan(task, steps, paths, times)
    before, after = poses_at(task, plan, 2.5), poses_at(task, plan, 3.0)
    assert before["r1"] != after["r1"] and before["r2"] != after["r2"]
    output = tmp_path / "at-once.gif"
    assert main(["render", str(DOMAIN), str(PROBLEM), str(shifted), "--paths",
                 str(solved["paths.json"]), "-o", str(output)]) == 0
    with Image.open(output) as gif:
        assert gif.n_frames == len(frame_moments(makespan(steps)))


@pytest.mark.slow
def test_the_gantt_chart_has_a_row_per_robot_and_no_overlapping_bars(solved, task,
                                                                    tmp_path: Path) -> None:
    steps, _, _ = read(solved)
    with Image.open(solved["gantt.png"]) as chart:
        assert chart.width == WIDTH
    bars = draw_plan_gantt(task, steps, tmp_path / "chart.png")
    assert {bar.row for bar in bars if bar.label.startswith("move")} == {"r1", "r2"}
    assert {bar.row for bar in bars if bar.label.startswith("hold")} == {"hold"}
    for bar in bars:
        for other in bars:
            if bar is not other and bar.row == other.row:
                assert bar.box[2] <= other.box[0] or other.box[2] <= bar.box[0]


@pytest.mark.slow
def test_render_draws_a_timed_plan_and_never_overwrites(solved, tmp_path: Path) -> None:
    picture, chart = tmp_path / "end.png", tmp_path / "chart.png"
    args = ["render", str(DOMAIN), str(PROBLEM), str(solved["plan.txt"]), "--paths",
            str(solved["paths.json"]), "-o", str(picture), "--gantt", str(chart)]
    assert main(args) == 0
    assert Image.open(picture).format == "PNG" and Image.open(chart).format == "PNG"
    written = chart.read_bytes()
    chart.write_bytes(b"mine")
    assert main(args) == 2 and chart.read_bytes() == b"mine"
    assert main(args + ["--force"]) == 0 and chart.read_bytes() == written


def test_gantt_of_a_sequential_plan_is_refused_in_one_line(tmp_path: Path, capsys) -> None:
    plan, chart = tmp_path / "plan.txt", tmp_path / "chart.png"
    plan.write_text("(move r1 s b0)\n(open r1 d0)\n")
    doors = EXAMPLES / "doors"
    code = main(["render", str(doors / "domain.pddl"), str(doors / "doors-2.pddl"), str(plan),
                 "-o", str(tmp_path / "p.png"), "--gantt", str(chart)])
    error = capsys.readouterr().err
    assert code == 2 and not chart.exists()
    assert len(error.strip().splitlines()) == 1 and "sequential plan" in error
    assert main(["solve", str(doors / "domain.pddl"), str(doors / "doors-1.pddl"),
                 "--gantt", str(chart)]) == 2
    assert "not a temporal problem" in capsys.readouterr().err and not chart.exists()


def test_a_pose_between_two_timed_poses_is_interpolated_the_short_way_round() -> None:
    path = [(0.0, 0.0, 3.0), (2.0, 4.0, -3.0)]  # yaw 3 → -3 is 0.28 rad through ±pi
    x, y, yaw = along(path, [0.0, 2.0], 1.0)
    assert (x, y) == pytest.approx((1.0, 2.0))
    assert math.cos(yaw) == pytest.approx(-1.0, abs=1e-2)
    assert along(path, [0.0, 2.0], 5.0) == path[-1] and along(path, [0.0, 2.0], 0.0) == path[0]
