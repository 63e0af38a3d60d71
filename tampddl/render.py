"""Pictures of a problem: the map, every movable where it stands, every configuration with
its name, a plan's paths and a legend; PNG, or an animated GIF with one frame per state of the
plan and, with the paths, frames of each movable moving along its path.
World coordinates go in; the flip to image rows happens only here."""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Sequence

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
WALL = (60, 60, 60)
HEADING = (0, 0, 0)  # black and short, with a head: never mistaken for a path's coloured line
HEADING_LENGTH = 0.6  # metres
REGION = (128, 128, 0)  # olive: no movable's or path's colour
CLEAR_MARK = ("clear", "in no motion's way", HEADING)  # the legend of `draw_frame`'s `clear`
PATH_WIDTH = 3
FRAMES_PER_PATH = 12  # a GIF's in-between frames per path: smooth enough, files stay small
MOTION_FRAME_MS, STATE_FRAME_MS = 120, 900
FONT = ImageFont.load_default()
LEGEND_ROW = 18  # pixels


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
    the paths (step → list of paths of poses) when given; or a GIF with one frame per state
    and, with the paths, frames along each step's paths. A movable that a step carries
    (`:carry`) is drawn at its grasp on its carrier until it is put down."""
    states, carries = (plan_states(task, steps) if steps is not None
                       else ([initial_poses(task)], {}))
    output.parent.mkdir(parents=True, exist_ok=True)
    riding = riders(states, carries)
    if output.suffix.lower() == ".gif":
        frames, durations = [], []
        for image, duration in animation(task, states, steps, paths or {}, riding):
            frames.append(image)
            durations.append(duration)
        frames[0].save(output, save_all=True, append_images=frames[1:], duration=durations,
                       loop=0)
    else:
        placed = ride(task, configuration_poses(task, states[-1]), riding[-1])
        draw_frame(task, placed, paths, caption(steps, len(states) - 1)).save(output)
    return output


def animation(task: t.Task, states: list[dict[str, str]], steps, paths, riding):
    """(image, milliseconds) of each frame: every state held, and between two states the
    moving movables at poses along the step's paths, with what they carry."""
    for k, state in enumerate(states):
        if k > 0:
            before = configuration_poses(task, states[k - 1])
            moving = caption(steps, k).replace("after step", "step", 1)
            for moved in poses_along(before, paths.get(k - 1, []), set(riding[k])):
                yield (draw_frame(task, ride(task, moved, riding[k]), visible_paths(paths, k),
                                  moving), MOTION_FRAME_MS)
        placed = ride(task, configuration_poses(task, state), riding[k])
        yield draw_frame(task, placed, visible_paths(paths, k), caption(steps, k)), STATE_FRAME_MS


def riders(states: list[dict[str, str]], carries: dict[int, dict[str, str]]) -> list[dict]:
    """For each state, carried movable → its carrier: from the step that carries it until a
    step puts it somewhere (its configuration changes)."""
    riding: dict[str, str] = {}
    result = [dict(riding)]
    for k in range(1, len(states)):
        riding = {c: m for c, m in riding.items() if states[k].get(c) == states[k - 1].get(c)}
        riding.update(carries.get(k - 1, {}))
        result.append(dict(riding))
    return result


def ride(task: t.Task, placed: dict[str, tuple], riding: dict[str, str]) -> dict[str, tuple]:
    """The poses with each carried movable moved to its carrier's pose composed with its
    grasp (2D)."""
    placed = dict(placed)
    for carried, carrier in riding.items():
        geometry = movable_geometry(task, carried)
        pose = placed.get(carrier)
        if geometry is None or geometry.grasp is None or pose is None or len(pose) != 3:
            continue
        (x, y), yaw = place(((geometry.grasp[0], geometry.grasp[1]),), pose)[0], pose[2]
        placed[carried] = (x, y, yaw + geometry.grasp[2])
    return placed


def poses_along(before: dict[str, tuple], step_paths,
                carried: set[str] = frozenset()) -> list[dict[str, tuple]]:
    """The movables' poses at up to FRAMES_PER_PATH points along each path of a step, each
    path moving the movable (never a `carried` one) that stood nearest its first pose."""
    frames = []
    for path in step_paths:
        candidates = [name for name in before if name not in carried]
        if len(path) < 2 or not candidates:
            continue
        mover = min(candidates, key=lambda name: distance(before[name], path[0]))
        count = min(FRAMES_PER_PATH, len(path) - 1)
        for i in range(1, count):
            frames.append({**before, mover: tuple(path[round(i * (len(path) - 1) / count)])})
        before = {**before, mover: tuple(path[-1])}
    return frames


def distance(a, b) -> float:
    return math.hypot(a[0] - b[0], a[1] - b[1])


def configuration_poses(task: t.Task, state: dict[str, str]) -> dict[str, tuple]:
    """Each movable's pose coordinates in a state that names configurations."""
    configurations = task.manifest.configurations
    return {movable: tuple(configurations[conf]) for movable, conf in state.items()
            if conf in configurations}


def draw_frame(task: t.Task, placed: dict[str, tuple], paths, text: str,
               clear: frozenset[str] = frozenset(),
               extra: Sequence[tuple[str, str, tuple]] = ()) -> Image.Image:
    """One picture; `clear` are movables that stand where they are but are in no motion's
    way (a conditional obstacle whose condition is false: an open door), drawn in outline
    (`CLEAR_MARK` says so in the legend); `extra` adds entries to the legend
    (`with_legend`)."""
    workspace = getattr(task.manifest, "workspace", None)
    if isinstance(workspace, MeshWorkspace):
        frame, image = mesh_background(workspace)
    elif isinstance(workspace, MapWorkspace) and workspace.grid is not None:
        frame = grid_frame(workspace.grid)
        image = map_image(workspace.grid.occupied, frame.scale * workspace.grid.resolution)
    else:
        raise RenderError("only problems with a loaded 2D map or 3D mesh workspace can be drawn")
    draw = ImageDraw.Draw(image, "RGBA")
    labels = Labels(draw)
    colours = movable_colours(placed)
    regions = draw_regions(draw, frame, task, labels)
    draw_movables(draw, frame, task, placed, colours, labels, clear)
    if paths:
        draw_paths(draw, frame, paths)
    draw_configurations(draw, frame, task, labels)
    if text:
        draw_caption(draw, text)
    marks = [("region", "region", REGION)] if regions else []
    return with_legend(image, colours, bool(paths), marks + list(extra))


def draw_regions(draw: ImageDraw.ImageDraw, frame: Frame, task: t.Task,
                 labels: "Labels") -> bool:
    """Each region of the manifest as its outline, named at its first corner (its draws are
    configurations, drawn as those are). Whether there was any."""
    regions = getattr(task.manifest, "regions", {})
    for name, region in sorted(regions.items()):
        corners = [frame.point(x, y) for x, y in region.area]
        draw.polygon(corners, fill=REGION + (40,), outline=REGION + (255,), width=2)
        labels.put(corners[-1], name, REGION)
    return bool(regions)


def grid_frame(grid) -> Frame:
    """The frame of a 2D map drawn TARGET_WIDTH pixels wide."""
    (xmin, _), (xmax, ymax) = grid.bounds
    return Frame(xmin, ymax, TARGET_WIDTH / (xmax - xmin))


def draw_caption(draw: ImageDraw.ImageDraw, text: str) -> None:
    """`text` in red on a white box at the picture's top left."""
    left, top, right, bottom = draw.textbbox((12, 12), text, font=FONT)
    draw.rectangle([left - 4, top - 3, right + 4, bottom + 3], fill=(255, 255, 255, 230))
    draw.text((12, 12), text, fill=(200, 0, 0, 255), font=FONT)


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


def plan_states(task: t.Task, steps) -> tuple[list[dict[str, str]], dict[int, dict[str, str]]]:
    """Where every movable stands in each state of the plan (initial state first), and for
    each step that carries movables, carried movable → its carrier."""
    from tampddl.lower.up import lower_to_up
    from tampddl.poses import pose_fluents
    from tampddl.abstraction.problem import Refinements, abstract_problem
    from tampddl.abstraction.simulate import ground_motions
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
    carries: dict[int, dict[str, str]] = {}
    for motion in ground_motions(lowered.problem, abstract, plan):
        for carried in motion.carried:
            carries.setdefault(motion.step, {})[carried.name] = motion.movable.name
    return states, carries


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
        draw.polygon([frame.point(x, y) for x, y, _ in triangle], fill=WALL)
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
    return cells_image(map_colours(occupied), pixels_per_cell)


def map_colours(occupied: np.ndarray) -> np.ndarray:
    """[row_from_bottom, col, rgb] of the map: occupied cells dark grey, free white."""
    return np.where(occupied[..., None], np.array(WALL, dtype=np.uint8),
                    np.uint8(255)).astype(np.uint8)


def cells_image(colours: np.ndarray, pixels_per_cell: float) -> Image.Image:
    """An image of one colour per map cell (`[row_from_bottom, col, rgb]`), north up."""
    image = Image.fromarray(np.ascontiguousarray(colours[::-1]), mode="RGB")
    size = (round(colours.shape[1] * pixels_per_cell), round(colours.shape[0] * pixels_per_cell))
    return image.resize(size, Image.NEAREST)


def movable_colours(placed: dict[str, tuple]) -> dict[str, tuple[int, int, int]]:
    return {name: MOVABLE_COLOURS[i % len(MOVABLE_COLOURS)] for i, name in enumerate(sorted(placed))}


def draw_movables(draw: ImageDraw.ImageDraw, frame: Frame, task: t.Task,
                  placed: dict[str, tuple], colours, labels: "Labels",
                  clear: frozenset[str] = frozenset()) -> None:
    for movable, pose in sorted(placed.items()):
        geometry = movable_geometry(task, movable)
        if geometry is None:
            continue
        if len(pose) == 7 and geometry.mesh is not None:
            outline = top_view(geometry.mesh, pose)
        elif len(pose) == 3 and geometry.footprint is not None:
            outline = place(geometry.footprint, pose)
        else:
            continue
        colour = colours[movable]
        polygon = [frame.point(x, y) for x, y in outline]
        if movable in clear:  # outline only: it is there, but nothing has to avoid it
            draw.polygon(polygon, fill=colour + (25,), outline=colour + (255,), width=1)
        else:
            draw.polygon(polygon, fill=colour + (150,), outline=colour + (255,))
        pose = planar(pose)
        heading_mark(draw, frame, pose)
        labels.put(frame.point(pose[0], pose[1]), movable, colour)


def movable_geometry(task: t.Task, movable: str):
    """The manifest's geometry of a movable (its own entry over its types'), or None."""
    decl = task.all_objects.get(movable)
    if decl is None or task.manifest is None:
        return None
    hierarchy = TypeHierarchy(task.types)
    return task.manifest.geometry_for(movable, hierarchy.most_specific_first(decl.type[0]))


def heading_mark(draw: ImageDraw.ImageDraw, frame: Frame, pose) -> None:
    """A short black arrow from the pose along its yaw."""
    x, y, yaw = pose[:3]
    start = frame.point(x, y)
    end = frame.point(x + HEADING_LENGTH * math.cos(yaw), y + HEADING_LENGTH * math.sin(yaw))
    draw.line([start, end], fill=HEADING + (255,), width=1)
    arrow_head(draw, start, end, HEADING + (255,))


def arrow_head(draw: ImageDraw.ImageDraw, start, end, fill, size: float = 5.0) -> None:
    angle = math.atan2(end[1] - start[1], end[0] - start[0])
    corners = [(end[0] - size * math.cos(angle + turn), end[1] - size * math.sin(angle + turn))
               for turn in (0.5, -0.5)]
    draw.polygon([end, *corners], fill=fill)


def draw_configurations(draw: ImageDraw.ImageDraw, frame: Frame, task: t.Task,
                        labels: "Labels") -> None:
    for name, pose in sorted(task.manifest.configurations.items()):
        if len(pose) not in (3, 7) or name not in task.all_objects:
            continue
        cx, cy = frame.point(pose[0], pose[1])
        draw.ellipse([cx - 3, cy - 3, cx + 3, cy + 3], fill=(0, 0, 0, 255))
        labels.put((cx, cy), name, (0, 0, 0))


def draw_paths(draw: ImageDraw.ImageDraw, frame: Frame, paths) -> None:
    """Each step's motion as a thick line, coloured by step so the order can be followed,
    with a ring where it ends."""
    for step, step_paths in sorted(paths.items()):
        colour = MOVABLE_COLOURS[step % len(MOVABLE_COLOURS)]
        for path in step_paths:
            points = [frame.point(p[0], p[1]) for p in path]
            if len(points) > 1:
                draw.line(points, fill=colour + (230,), width=PATH_WIDTH, joint="curve")
                ex, ey = points[-1]
                draw.ellipse([ex - 5, ey - 5, ex + 5, ey + 5], outline=colour + (255,), width=2)


class Labels:
    """Names written beside points, each moved to the first of a few places around its point
    where it overlaps no name written before (the first place if every one does)."""

    OFFSETS = ((4, 2), (4, -14), (-6, 2), (-6, -14), (4, 14), (4, -26))  # (dx, dy); dx < 0:
    # to the left of the point by the label's width

    def __init__(self, draw: ImageDraw.ImageDraw) -> None:
        self.draw = draw
        self.boxes: list[tuple[float, float, float, float]] = []

    def put(self, point: tuple[float, float], text: str, colour) -> None:
        width, height = self.size(text)
        candidates = [self.box(point, offset, width, height) for offset in self.OFFSETS]
        box = next((b for b in candidates if not any(overlap(b, o) for o in self.boxes)),
                   candidates[0])
        self.boxes.append(box)
        self.draw.text(box[:2], text, fill=tuple(colour) + (255,), font=FONT)

    def size(self, text: str) -> tuple[float, float]:
        left, top, right, bottom = self.draw.textbbox((0, 0), text, font=FONT)
        return right - left, bottom - top

    @staticmethod
    def box(point, offset, width, height) -> tuple[float, float, float, float]:
        dx, dy = offset
        x = point[0] + dx if dx >= 0 else point[0] + dx - width
        y = point[1] + dy
        return (x, y, x + width, y + height)


def overlap(a, b) -> bool:
    return a[0] < b[2] and b[0] < a[2] and a[1] < b[3] and b[1] < a[3]


def with_legend(image: Image.Image, colours: dict[str, tuple], paths: bool,
                extra: Sequence[tuple[str, str, tuple]] = ()) -> Image.Image:
    """The picture with a strip below it that says what each mark means; `extra` adds
    (kind, text, colour) entries: kind "swatch" (a filled square), "ring" (a configuration
    marked), "arrow" (a motion)."""
    entries = [("wall", "wall")] + [("movable", name) for name in colours] + \
        [("heading", "heading"), ("configuration", "configuration")]
    if paths:
        entries.append(("path", "path (coloured by step)"))
    marks = {text: colour for _, text, colour in extra}
    colours = {**colours, **marks}
    entries += [(kind, text) for kind, text, _ in extra]
    scratch = ImageDraw.Draw(image)
    widths = [28 + scratch.textlength(text, font=FONT) + 16 for _, text in entries]
    rows, row, used = [], [], 8.0
    for entry, width in zip(entries, widths):
        if row and used + width > image.width:
            rows.append(row)
            row, used = [], 8.0
        row.append((entry, used))
        used += width
    rows.append(row)
    strip = LEGEND_ROW * len(rows) + 6
    out = Image.new("RGB", (image.width, image.height + strip), (255, 255, 255))
    out.paste(image, (0, 0))
    draw = ImageDraw.Draw(out, "RGBA")
    draw.line([(0, image.height), (image.width, image.height)], fill=(0, 0, 0), width=1)
    for r, row in enumerate(rows):
        y = image.height + 6 + r * LEGEND_ROW + LEGEND_ROW / 2
        for (kind, text), x in row:
            legend_mark(draw, kind, x, y, colours.get(text))
            draw.text((x + 26, y - 6), text, fill=(0, 0, 0), font=FONT)
    return out


def legend_mark(draw: ImageDraw.ImageDraw, kind: str, x: float, y: float, colour) -> None:
    if kind == "wall":
        draw.rectangle([x, y - 6, x + 18, y + 6], fill=WALL)
    elif kind == "movable":
        draw.rectangle([x, y - 6, x + 18, y + 6], fill=colour + (150,), outline=colour)
    elif kind == "heading":
        draw.line([(x, y), (x + 16, y)], fill=HEADING, width=1)
        arrow_head(draw, (x, y), (x + 18, y), HEADING + (255,))
    elif kind == "configuration":
        draw.ellipse([x + 6, y - 3, x + 12, y + 3], fill=(0, 0, 0))
    elif kind == "clear":
        draw.rectangle([x, y - 6, x + 18, y + 6], outline=tuple(colour), width=1)
    elif kind == "region":
        draw.rectangle([x, y - 6, x + 18, y + 6], fill=colour + (40,), outline=colour, width=2)
    elif kind == "swatch":
        draw.rectangle([x, y - 6, x + 18, y + 6], fill=tuple(colour), outline=(120, 120, 120))
    elif kind == "ring":
        draw.ellipse([x + 3, y - 6, x + 15, y + 6], outline=tuple(colour), width=2)
    elif kind == "arrow":
        draw.line([(x, y), (x + 14, y)], fill=tuple(colour), width=2)
        arrow_head(draw, (x, y), (x + 18, y), tuple(colour) + (255,), 6.0)
    else:
        draw.line([(x, y), (x + 18, y)], fill=MOVABLE_COLOURS[0], width=PATH_WIDTH)
