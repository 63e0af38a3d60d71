"""Pictures of a problem: the map, every movable where it stands, every configuration with
its name, and a plan's paths; PNG, or an animated GIF with one frame per state of the plan.
World coordinates go in; the flip to image rows happens only here."""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from PIL import Image, ImageDraw, ImageFont

from tampddl.check import task as t
from tampddl.check.binding import place
from tampddl.check.types import TypeHierarchy
from tampddl.manifest.meshes import load_mesh, workspace_mesh
from tampddl.manifest.model import MapWorkspace, MeshWorkspace
from tampddl.poses import initial_poses

TARGET_WIDTH = 900  # pixels: enough to read names on the paper's maps
MOVABLE_COLOURS = [(31, 119, 180), (214, 39, 40), (44, 160, 44), (148, 103, 189),
                   (255, 127, 14), (23, 190, 207)]


class RenderError(Exception):
    """The problem has nothing to draw (no map or mesh workspace loaded)."""


@dataclass(frozen=True)
class Frame:
    """World (metres, y up) to image (pixels, y down)."""

    xmin: float
    ymax: float
    scale: float  # pixels per metre

    def point(self, x: float, y: float) -> tuple[float, float]:
        return ((x - self.xmin) * self.scale, (self.ymax - y) * self.scale)


def render_problem(task: t.Task, output: Path, steps=None, paths=None) -> Path:
    """A PNG of the problem, or with a plan (`steps` as names) a PNG of where it ends, with
    the paths (step → list of paths of poses) when given, or a GIF with one frame per state."""
    states = plan_states(task, steps) if steps is not None else [initial_poses(task)]
    output.parent.mkdir(parents=True, exist_ok=True)
    if output.suffix.lower() == ".gif":
        frames = [draw_frame(task, state, visible_paths(paths, k), caption(steps, k))
                  for k, state in enumerate(states)]
        frames[0].save(output, save_all=True, append_images=frames[1:], duration=900, loop=0)
    else:
        draw_frame(task, states[-1], paths, caption(steps, len(states) - 1)).save(output)
    return output


def draw_frame(task: t.Task, poses: dict[str, str], paths, text: str) -> Image.Image:
    workspace = getattr(task.manifest, "workspace", None)
    if isinstance(workspace, MeshWorkspace):
        frame, image = mesh_background(workspace)
    elif isinstance(workspace, MapWorkspace) and workspace.grid is not None:
        grid = workspace.grid
        (xmin, ymin), (xmax, ymax) = grid.bounds
        scale = TARGET_WIDTH / (xmax - xmin)
        frame = Frame(xmin, ymax, scale)
        image = map_image(grid.occupied, scale * grid.resolution)
    else:
        raise RenderError("only problems with a loaded 2D map or 3D mesh workspace can be drawn")
    draw = ImageDraw.Draw(image, "RGBA")
    draw_movables(draw, frame, task, poses)
    draw_configurations(draw, frame, task)
    if paths:
        draw_paths(draw, frame, paths)
    if text:
        font = ImageFont.load_default()
        left, top, right, bottom = draw.textbbox((12, 12), text, font=font)
        draw.rectangle([left - 4, top - 3, right + 4, bottom + 3], fill=(255, 255, 255, 230))
        draw.text((12, 12), text, fill=(200, 0, 0, 255), font=font)
    return image


def visible_paths(paths, state: int):
    """In frame k, the paths of the first k steps."""
    return {step: p for step, p in (paths or {}).items() if step < state}


def caption(steps, state: int) -> str:
    if not steps:
        return ""
    if state == 0:
        return "initial state"
    name, args = steps[state - 1]
    return f"after step {state}: ({' '.join([name, *args])})"


def plan_states(task: t.Task, steps) -> list[dict[str, str]]:
    """Where every movable stands in each state of the plan (initial state first)."""
    from tampddl.lower.up import lower_to_up
    from tampddl.poses import pose_fluents
    from tampddl.abstraction.problem import Refinements, abstract_problem
    from tampddl.lower.plans import plan_from_steps
    from unified_planning.shortcuts import SequentialSimulator

    lowered = lower_to_up(task)
    abstract = abstract_problem(lowered.problem, Refinements())
    plan = plan_from_steps(abstract, steps, lowered.up_step)  # steps name the task's actions
    fluents = [abstract.fluent(lowered.fluents[name].name) for name in pose_fluents(task)]
    em = abstract.environment.expression_manager
    with SequentialSimulator(problem=abstract) as simulator:
        state = simulator.get_initial_state()
        states = [poses_in(state, fluents, abstract, em)]
        for instance in plan.actions:
            state = simulator.apply(state, instance)
            if state is None:
                raise RenderError(f"the plan cannot be applied at `{instance}`")
            states.append(poses_in(state, fluents, abstract, em))
    return states


def poses_in(state, fluents, problem, em) -> dict[str, str]:
    poses: dict[str, str] = {}
    for fluent in fluents:
        (parameter,) = fluent.signature
        for obj in problem.objects(parameter.type):
            value = state.get_value(em.FluentExp(fluent, [em.ObjectExp(obj)]))
            poses[obj.name] = value.object().name
    return poses


def mesh_background(workspace: MeshWorkspace) -> tuple[Frame, Image.Image]:
    """A 3D workspace seen from above: the bounds' (x, y) box, every triangle of the mesh
    projected onto it in dark grey."""
    (xmin, ymin, _), (xmax, ymax, _) = workspace.bounds
    scale = TARGET_WIDTH / (xmax - xmin)
    frame = Frame(xmin, ymax, scale)
    image = Image.new("RGB", (TARGET_WIDTH, max(1, round((ymax - ymin) * scale))), (255,) * 3)
    mesh = workspace_mesh(workspace)
    draw = ImageDraw.Draw(image)
    for triangle in np.asarray(mesh.triangles):
        draw.polygon([frame.point(x, y) for x, y, _ in triangle], fill=(60,) * 3)
    return frame, image


def top_view(mesh_path, pose) -> list[tuple[float, float]]:
    """The outline (convex hull) of a mesh at a 3D pose seen from above."""
    from scipy.spatial import ConvexHull
    from scipy.spatial.transform import Rotation

    vertices = Rotation.from_quat(pose[3:7]).apply(np.asarray(load_mesh(mesh_path).vertices))
    points = vertices[:, :2] + np.asarray(pose[:2])
    hull = ConvexHull(points)
    return [tuple(points[i]) for i in hull.vertices]


def planar(pose) -> tuple[float, float, float]:
    """(x, y, yaw) of a 2D pose, or of a 3D pose's position and its heading about z."""
    if len(pose) == 3:
        return tuple(pose)
    x, y, _, qx, qy, qz, qw = pose
    return (x, y, math.atan2(2 * (qw * qz + qx * qy), 1 - 2 * (qy * qy + qz * qz)))


def map_image(occupied: np.ndarray, pixels_per_cell: float) -> Image.Image:
    """Occupied cells dark grey, free white; rows flipped so that north is up."""
    pixels = np.where(occupied[::-1], 60, 255).astype(np.uint8)
    image = Image.fromarray(pixels, mode="L").convert("RGB")
    size = (round(occupied.shape[1] * pixels_per_cell), round(occupied.shape[0] * pixels_per_cell))
    return image.resize(size, Image.NEAREST)


def draw_movables(draw: ImageDraw.ImageDraw, frame: Frame, task: t.Task,
                  poses: dict[str, str]) -> None:
    hierarchy = TypeHierarchy(task.types)
    manifest = task.manifest
    for index, (movable, conf) in enumerate(sorted(poses.items())):
        decl = task.all_objects[movable]
        geometry = manifest.geometry_for(movable, hierarchy.most_specific_first(decl.type[0]))
        pose = manifest.configurations.get(conf)
        if geometry is None or pose is None:
            continue
        if len(pose) == 7 and geometry.mesh is not None:
            outline = top_view(geometry.mesh, pose)
        elif len(pose) == 3 and geometry.footprint is not None:
            outline = place(geometry.footprint, pose)
        else:
            continue
        colour = MOVABLE_COLOURS[index % len(MOVABLE_COLOURS)]
        polygon = [frame.point(x, y) for x, y in outline]
        draw.polygon(polygon, fill=colour + (150,), outline=colour + (255,))
        pose = planar(pose)
        heading_mark(draw, frame, pose, colour)
        cx, cy = frame.point(pose[0], pose[1])
        draw.text((cx + 4, cy - 14), movable, fill=colour + (255,), font=ImageFont.load_default())


def heading_mark(draw: ImageDraw.ImageDraw, frame: Frame, pose, colour) -> None:
    x, y, yaw = pose[:3]
    start, end = frame.point(x, y), frame.point(x + math.cos(yaw), y + math.sin(yaw))
    draw.line([start, end], fill=colour + (255,), width=2)


def draw_configurations(draw: ImageDraw.ImageDraw, frame: Frame, task: t.Task) -> None:
    font = ImageFont.load_default()
    for name, pose in sorted(task.manifest.configurations.items()):
        if len(pose) not in (3, 7) or name not in task.all_objects:
            continue
        cx, cy = frame.point(pose[0], pose[1])
        draw.ellipse([cx - 3, cy - 3, cx + 3, cy + 3], fill=(0, 0, 0, 255))
        draw.text((cx + 4, cy + 2), name, fill=(0, 0, 0, 255), font=font)


def draw_paths(draw: ImageDraw.ImageDraw, frame: Frame, paths) -> None:
    """Each step's motion as a line, coloured by step so the order can be followed."""
    for step, step_paths in sorted(paths.items()):
        colour = MOVABLE_COLOURS[step % len(MOVABLE_COLOURS)]
        for path in step_paths:
            points = [frame.point(p[0], p[1]) for p in path]
            if len(points) > 1:
                draw.line(points, fill=colour + (230,), width=2)
