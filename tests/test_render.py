"""Pictures of a problem and the initial poses they show."""

from __future__ import annotations

import json
from pathlib import Path

from PIL import Image

from tampddl.cli import main
from tampddl.frontend import load
from tampddl.poses import initial_poses
from tampddl.render import TARGET_WIDTH, Labels, overlap, render_problem

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def doors_task():
    return load(EXAMPLES / "doors" / "domain.pddl", [EXAMPLES / "doors" / "doors-2.pddl"]).tasks[0]


def test_initial_poses_come_from_pose_fluents_only() -> None:
    # `button` and `open-pose` also map movables to configurations, but are not poses
    assert initial_poses(doors_task()) == {"r1": "s", "d0": "c0", "d1": "c1"}
    maze = load(EXAMPLES / "maze" / "domain.pddl", [EXAMPLES / "maze" / "problem.pddl"]).tasks[0]
    assert initial_poses(maze) == {"r1": "s", "d0": "d0-closed", "d1": "d1-closed",
                                   "d2": "d2-closed"}


def test_picture_has_the_map_shape_and_the_movables(tmp_path: Path) -> None:
    output = render_problem(doors_task(), tmp_path / "doors.png")
    image = Image.open(output).convert("RGB")
    map_height = round(TARGET_WIDTH * 30 / 40)
    assert image.width == TARGET_WIDTH and map_height < image.height < map_height + 60  # legend
    scale = TARGET_WIDTH / 40  # the doors-2 map is 40 x 30 m
    def pixel(x: float, y: float):
        return image.getpixel((int(x * scale), int((30 - y) * scale)))
    assert pixel(0.05, 15) == (60, 60, 60)  # the border wall
    assert pixel(8, 20) == (255, 255, 255)  # free space
    door = pixel(16.3, 13)  # d0 closed: its footprint is drawn in colour
    assert door not in ((255, 255, 255), (60, 60, 60)) and len(set(door)) > 1


def test_render_command_never_overwrites_without_force(tmp_path: Path, capsys) -> None:
    args = ["render", str(EXAMPLES / "doors" / "domain.pddl"),
            str(EXAMPLES / "doors" / "doors-1.pddl"), "-o", str(tmp_path / "p.png")]
    assert main(args) == 0
    before = (tmp_path / "p.png").read_bytes()
    assert main(args) == 2
    assert "--force" in capsys.readouterr().err
    assert (tmp_path / "p.png").read_bytes() == before
    assert main(args + ["--force"]) == 0


def test_a_plan_is_drawn_where_it_ends_or_step_by_step(tmp_path: Path) -> None:
    domain, problem = EXAMPLES / "doors" / "domain.pddl", EXAMPLES / "doors" / "doors-1.pddl"
    plan = tmp_path / "plan"
    plan.write_text("(move r1 s b0)\n(open r1 d0)\n(move r1 b0 g)\n; cost = 3 (unit cost)\n")
    assert main(["render", str(domain), str(problem), str(plan), "-o", str(tmp_path / "a.gif")]) == 0
    gif = Image.open(tmp_path / "a.gif")
    assert gif.n_frames == 4  # the initial state and one frame per step
    assert main(["render", str(domain), str(problem), str(plan), "-o", str(tmp_path / "e.png")]) == 0
    end = Image.open(tmp_path / "e.png").convert("RGB")
    scale = TARGET_WIDTH / 30  # doors-1 is 30 x 30 m
    # d0 ends open: its closed place (16.3, 13) is free again, its pocket (16.3, 19) coloured
    assert end.getpixel((int(16.3 * scale), int((30 - 13) * scale))) == (255, 255, 255)
    assert len(set(end.getpixel((int(16.3 * scale), int((30 - 19) * scale))))) > 1


def test_render_rejects_what_it_cannot_draw(tmp_path: Path) -> None:
    domain, problem = EXAMPLES / "doors" / "domain.pddl", EXAMPLES / "doors" / "doors-1.pddl"
    assert main(["render", str(domain), str(problem), "-o", str(tmp_path / "p.txt")]) == 2
    bad = tmp_path / "plan"
    bad.write_text("(open r1 d0)\n")  # r1 is not at the button
    assert main(["render", str(domain), str(problem), str(bad), "-o", str(tmp_path / "p.png")]) == 2


def test_a_gif_with_paths_moves_along_them_and_a_png_draws_them(tmp_path: Path) -> None:
    domain, problem = EXAMPLES / "doors" / "domain.pddl", EXAMPLES / "doors" / "doors-1.pddl"
    plan, paths = tmp_path / "plan", tmp_path / "paths.json"
    plan.write_text("(move r1 s b0)\n(open r1 d0)\n(move r1 b0 g)\n")
    # two motions: r1 from s (3, 26) down to b0 and from b0 up to g (26, 26)
    line = lambda a, b: [[a[0] + (b[0] - a[0]) * i / 20, a[1] + (b[1] - a[1]) * i / 20, 0.0]
                         for i in range(21)]
    paths.write_text(json.dumps({
        "1": {"action": "(move r1 s b0)", "paths": [line((3, 26), (7, 10))]},
        "3": {"action": "(move r1 b0 g)", "paths": [line((7, 10), (26, 26))]}}))
    gif = tmp_path / "a.gif"
    assert main(["render", str(domain), str(problem), str(plan), "--paths", str(paths),
                 "-o", str(gif)]) == 0
    assert Image.open(gif).n_frames > 4 + 2 * 5  # the states and frames along both paths
    png = tmp_path / "a.png"
    assert main(["render", str(domain), str(problem), str(plan), "--paths", str(paths),
                 "-o", str(png)]) == 0
    end = Image.open(png).convert("RGB")
    scale = TARGET_WIDTH / 30
    middle = end.getpixel((int(16.5 * scale), int((30 - 18) * scale)))  # on the second path
    assert middle not in ((255, 255, 255), (60, 60, 60), (0, 0, 0))


def test_paths_without_a_plan_or_past_its_end_are_refused(tmp_path: Path, capsys) -> None:
    domain, problem = EXAMPLES / "doors" / "domain.pddl", EXAMPLES / "doors" / "doors-1.pddl"
    plan, paths = tmp_path / "plan", tmp_path / "paths.json"
    plan.write_text("(move r1 s b0)\n")
    paths.write_text(json.dumps({"2": {"action": "(open r1 d0)", "paths": [[[0, 0, 0]]]}}))
    out = str(tmp_path / "p.png")
    assert main(["render", str(domain), str(problem), "--paths", str(paths), "-o", out]) == 2
    assert main(["render", str(domain), str(problem), str(plan), "--paths", str(paths),
                 "-o", out]) == 2
    assert "past the plan's end" in capsys.readouterr().err


def test_labels_of_nearby_points_do_not_overlap() -> None:
    from PIL import ImageDraw

    labels = Labels(ImageDraw.Draw(Image.new("RGB", (200, 200))))
    for point in [(100, 100), (101, 101), (103, 99), (100, 104)]:
        labels.put(point, "conf", (0, 0, 0))
    boxes = labels.boxes
    assert not any(overlap(a, b) for i, a in enumerate(boxes) for b in boxes[i + 1:])
