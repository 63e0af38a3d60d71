"""Pictures of a problem and the initial poses they show."""

from __future__ import annotations

from pathlib import Path

from PIL import Image

from tampddl.cli import main
from tampddl.frontend import load
from tampddl.poses import initial_poses
from tampddl.render import TARGET_WIDTH, render_problem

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
    assert image.width == TARGET_WIDTH and image.height == round(TARGET_WIDTH * 30 / 40)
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


def test_render_rejects_what_it_cannot_draw_yet(tmp_path: Path) -> None:
    domain, problem = EXAMPLES / "doors" / "domain.pddl", EXAMPLES / "doors" / "doors-1.pddl"
    assert main(["render", str(domain), str(problem), str(problem), "-o",
                 str(tmp_path / "p.png")]) == 2
    assert main(["render", str(domain), str(problem), "-o", str(tmp_path / "p.gif")]) == 2
