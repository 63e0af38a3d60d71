"""Why a run ended as it did, from its statistics document (`outputs.statistics_document`,
what `solve --stats-file` writes): in words (`explanation_lines`), as JSON
(`explanation_document`) and as a picture of a 2D map (`draw_explanation`).

A proven "no plan" is explained by its proof. Any other run by what it learned (the
refinements, proven or from failed searches), the last abstract plan it checked and the
motion that broke it, and where its time went. The picture shows the fixed map's components
of free space for the body concerned: the part its start is in, the parts walled off from
it (with the walls that bound them in red), the configurations it can and cannot reach, and
the last plan's motions as arrows."""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from PIL import ImageDraw
from scipy import ndimage

from tampddl.check import task as t
from tampddl.manifest.model import MapWorkspace, MeshWorkspace
from tampddl.motion.proofs import ComponentMap, fixed_map_components
from tampddl.motion.raster import footprint_of
from tampddl.poses import initial_poses
from tampddl.render import (Labels, RenderError, arrow_head, cells_image,
                            configuration_poses, draw_caption, draw_movables, grid_frame,
                            map_colours, movable_colours, movable_geometry, with_legend)
from tampddl.abstraction.no_plan import CutMotion, NoPlanProof, UnreachableGoal

SHOWN = 8  # refinements or plan steps listed before "and N more"
PROVEN_WORDS = "(proven from the map)"  # how `GroundExplanation.words` ends for a proof
HEADLINES = {
    "solved": "solved: a plan whose every motion has a path",
    "unsolvable": "unsolvable: the planner's search proved that no plan exists",
    "unsolved": "unsolved: no plan within the search's bound (not a proof)",
    "time-out": "time-out: the time limit ran out before a plan was found",
    "interrupted": "interrupted: stopped by a signal before a plan was found",
    "unsupported": "unsupported: the planner does not take this problem",
    "error": "error: the run failed without a plan",
    "undecided": "undecided: the map and the task alone prove nothing",
}
MOTION_KINDS = [  # (statistics count, statistics seconds, words, document key)
    ("motion_proofs", "motion_proof_time", "proofs", "proofs"),
    ("motion_reused", "motion_reuse_time", "reused paths", "reuse"),
    ("motion_fixed_map", "motion_fixed_map_time", "fixed-map paths", "fixed_map"),
    ("motion_searches", "motion_search_time", "searches", "searches"),
    ("motion_failed_searches", "motion_failed_search_time", "failed searches",
     "failed_searches"),
]


class NotStatistics(ValueError):
    """The document is not a run's statistics."""


# -- the report ----------------------------------------------------------------------


def explanation_lines(document: dict) -> list[str]:
    """The report in words, one short line per fact."""
    return explanation_document(document)["lines"]


def explanation_document(document: dict) -> dict:
    """The report as JSON: its parts, and its `lines`."""
    if not isinstance(document, dict) or "outcome" not in document:
        raise NotStatistics("not a statistics file of `tampddl solve` (it has no outcome)")
    proof = proof_from_document(document.get("proof"))
    learned = learned_part(document)
    time = time_part(document)
    lines = [headline(document, proof)]
    if proof is not None:
        lines += proof.lines()[1:]
        if learned["count"]:
            lines += learned_lines(learned)
        lines.append(proof_time_line(time))
    else:
        lines += learned_lines(learned)
        if document["outcome"] != "solved":
            lines += plan_lines(document)
        lines += time_lines(time, document["outcome"] in ("time-out", "interrupted"))
    return {"outcome": document["outcome"], "planner": document.get("planner", ""),
            "headline": lines[0], "proof": document.get("proof"), "learned": learned,
            "last_plan": list(document.get("last_plan", [])),
            "last_failure": document.get("last_failure", ""),
            "last_motions": list(document.get("last_motions", [])), "time": time,
            "lines": lines}


def headline(document: dict, proof: NoPlanProof | None) -> str:
    if proof is not None:
        return proof.message()
    outcome = str(document["outcome"])
    return HEADLINES.get(outcome, f"{outcome}: no plan")


def proof_from_document(found: dict | None) -> NoPlanProof | None:
    """The `NoPlanProof` a statistics file holds (its `document()`), or None."""
    if not isinstance(found, dict):
        return None
    try:
        goals = [UnreachableGoal(g["goal"], g["achievers"], [CutMotion(**c) for c in g["cut"]],
                                 list(g["blocked"])) for g in found["goals"]]
        return NoPlanProof(goals, found["reachable"], found["colliding"], found["parts"],
                           found["poses"], found["refinements"], found.get("seconds", 0.0),
                           found.get("extents", {}))
    except (KeyError, TypeError) as error:
        raise NotStatistics(f"its proof is not one `tampddl solve` writes ({error})") from None


def learned_part(document: dict) -> dict:
    words = [str(w) for w in document.get("learned", [])]
    proven = sum(w.endswith(PROVEN_WORDS) for w in words)
    count = max(len(words), int(document.get("refinements_learned", 0)))
    return {"count": count, "proven": proven, "from_failed_searches": len(words) - proven,
            "refinements": words}


def learned_lines(learned: dict) -> list[str]:
    if not learned["count"]:
        return ["learned nothing: no motion failed"]
    words = learned["refinements"]
    if not words:  # a planner that counts its refinements without naming them
        return [f"learned {learned['count']} refinement(s)"]
    lines = [f"learned {learned['count']} refinement(s): {learned['proven']} proven from the "
             f"map, {learned['from_failed_searches']} from failed searches"]
    lines += [f"  {w}" for w in words[:SHOWN]]
    if len(words) > SHOWN:
        lines.append(f"  and {len(words) - SHOWN} more")
    return lines


def plan_lines(document: dict) -> list[str]:
    steps = list(document.get("last_plan", []))
    if not steps:
        calls = int(document.get("task_planner_calls", 0))
        last = document.get("last_call", "")
        if not calls:
            return ["no abstract plan: the task planner was not called"]
        return [f"no abstract plan was checked ({calls} task planner call(s)"
                + (f"; the last: {last})" if last else ")")]
    lines = [f"last abstract plan, {len(steps)} step(s):"]
    lines += [f"  {k}. {step}" for k, step in enumerate(steps[:SHOWN], 1)]
    if len(steps) > SHOWN:
        lines.append(f"  and {len(steps) - SHOWN} more")
    failure = document.get("last_failure", "")
    lines.append(f"it broke at {failure}" if failure else
                 "every motion of it checked so far has a path")
    return lines


def time_part(document: dict) -> dict:
    def number(name: str) -> float:
        value = document.get(name, 0)
        return float(value) if isinstance(value, (int, float)) else 0.0

    motion = {"seconds": number("motion_planning_time"), "queries": int(number("motion_queries")),
              "cache_hits": int(number("cache_hits"))}
    for count, seconds, _, key in MOTION_KINDS:
        motion[key] = {"count": int(number(count)), "seconds": number(seconds)}
    part = {"total": number("total_time"),
            "task_planning": {"seconds": number("task_planning_time"),
                              "calls": int(number("task_planner_calls"))},
            "motion_planning": motion,
            "grounding": {"seconds": number("grounding_time")},
            "abstraction": {"seconds": number("abstraction_time"),
                            "iterations": int(number("iterations"))},
            "simulation": {"seconds": number("simulation_time")},
            "no_plan_checks": {"seconds": number("no_plan_check_time"),
                               "count": int(number("no_plan_checks"))}}
    counted = sum(part[k]["seconds"] for k in ("task_planning", "motion_planning", "grounding",
                                               "abstraction", "simulation", "no_plan_checks"))
    part["rest"] = max(0.0, part["total"] - counted)
    return part


def time_lines(time: dict, cut_off: bool = False) -> list[str]:
    """Where the time went; `cut_off`: the run was stopped in the middle of a call, whose
    time is counted nowhere else."""
    motion = time["motion_planning"]
    lines = [f"time: {seconds_text(time['total'])} in all",
             f"  task planning: {seconds_text(time['task_planning']['seconds'])}, "
             f"{time['task_planning']['calls']} call(s)",
             f"  motion planning: {seconds_text(motion['seconds'])}, {motion['queries']} "
             f"query(ies), {motion['cache_hits']} from the cache"]
    for _, _, words, key in MOTION_KINDS:
        lines.append(f"    {words}: {motion[key]['count']}, {seconds_text(motion[key]['seconds'])}")
    lines += [f"  grounding: {seconds_text(time['grounding']['seconds'])}",
              f"  abstraction: {seconds_text(time['abstraction']['seconds'])}, "
              f"{time['abstraction']['iterations']} iteration(s)",
              f"  simulation: {seconds_text(time['simulation']['seconds'])}",
              f"  no-plan checks: {seconds_text(time['no_plan_checks']['seconds'])}, "
              f"{time['no_plan_checks']['count']} check(s)",
              f"  other: {seconds_text(time['rest'])} (loading, lowering, processes"
              + (", the call cut off)" if cut_off else ")")]
    return lines


def proof_time_line(time: dict) -> str:
    checks = time["no_plan_checks"]
    return (f"proven by {checks['count']} no-plan check(s) in {seconds_text(checks['seconds'])};"
            f" {seconds_text(time['total'])} in all")


def seconds_text(seconds: float) -> str:
    return f"{seconds:.2f} s" if seconds >= 0.1 else f"{seconds * 1000:.0f} ms"


# -- the picture ---------------------------------------------------------------------

START_PART = (196, 232, 196)  # light green: the part of free space the movable starts in
WALLED_PART = (252, 212, 170)  # light orange: a part holding a configuration it cannot reach
OTHER_PARTS = [(204, 221, 246), (228, 214, 244), (246, 240, 196), (208, 238, 238)]
BOUNDING_WALL = (220, 30, 30)
REACHED = (30, 150, 30)
UNREACHED = (220, 30, 30)
MOTION = (40, 70, 160)
FAILED = (220, 30, 30)


@dataclass
class Scene:
    """What the picture marks, by name."""

    movable: str | None  # whose body the components are for
    reachable: set[str] = field(default_factory=set)
    unreachable: set[str] = field(default_factory=set)
    motions: list[dict] = field(default_factory=list)  # `Statistics.last_motions`
    cut: list[CutMotion] = field(default_factory=list)  # motions the map rules out


def draw_explanation(task: t.Task, document: dict, output: Path) -> Path:
    """A PNG of the run's explanation on the problem's 2D map (RenderError for a 3D world
    or a problem without a map)."""
    workspace = getattr(task.manifest, "workspace", None)
    if isinstance(workspace, MeshWorkspace):
        raise RenderError("the explanation's picture is not drawn for a 3D world (2D maps only)")
    if not isinstance(workspace, MapWorkspace) or workspace.grid is None:
        raise RenderError("the explanation's picture needs a loaded 2D map")
    grid = workspace.grid
    report = explanation_document(document)
    scene = scene_of(task, report)
    components = body_components(task, grid, scene.movable)
    frame = grid_frame(grid)
    start, walled = marked_parts(task, scene, components)
    colours, others = part_colours(grid, components, start, walled)
    image = cells_image(colours, frame.scale * grid.resolution)
    draw = ImageDraw.Draw(image, "RGBA")
    labels = Labels(draw)
    placed = configuration_poses(task, initial_poses(task))
    movables = movable_colours(placed)
    draw_movables(draw, frame, task, placed, movables, labels)
    draw_motions(draw, frame, task.manifest.configurations, scene)
    draw_marked_configurations(draw, frame, task, scene, labels)
    draw_caption(draw, report["headline"])
    legend = legend_entries(scene, start is not None, bool(walled), others)
    output.parent.mkdir(parents=True, exist_ok=True)
    with_legend(image, movables, False, legend).save(output)
    return output


def scene_of(task: t.Task, report: dict) -> Scene:
    """The movable concerned and the configurations to mark: from the proof when there is
    one (what it proves unreachable), else from the last plan (what its motions reached,
    and the target of the one that failed)."""
    proof = proof_from_document(report["proof"])
    motions = [m for m in report["last_motions"] if isinstance(m, dict)]
    if proof is not None:
        cut = [c for g in proof.goals for c in g.cut]
        movable = next((c.movable for c in cut), None) or next(iter(proof.colliding), None) \
            or next(iter(proof.parts), None)
        reachable = set(proof.reachable.get(movable, []))
        parts = proof.parts.get(movable, {})
        reached_parts = {parts.get(name) for name in reachable}  # as `NoPlanProof.goal_lines`
        unreachable = {end for c in cut if c.movable == movable and c.why == "walled off"
                       for end in (c.start, c.target)
                       if end not in reachable and parts.get(end) not in reached_parts}
        unreachable |= set(proof.colliding.get(movable, []))
        return Scene(movable, reachable, unreachable, motions, cut)
    failing = next((m for m in motions if m.get("answer") == "no path"), None) or \
        failed_motion(report["last_failure"])
    movable = (failing or (motions[0] if motions else {})).get("movable") or \
        moving_movable(task)
    reached = {n for m in motions if m.get("answer") == "path" and m.get("movable") == movable
               for n in m.get("through", [])}
    start = initial_poses(task).get(movable) if movable else None
    reached |= {start} if start else set()
    missed = {failing["through"][-1]} if failing and failing.get("through") else set()
    return Scene(movable, reached, missed - reached, motions or ([failing] if failing else []))


FAILURE = re.compile(r"step (\d+) \(.*?\): (\S+) from (\S+)((?: to \S+)*): ")


def failed_motion(words: str) -> dict | None:
    """The motion `motion_check.failure_words` names, as in `Statistics.last_motions`: for a
    statistics file that has only the words."""
    found = FAILURE.match(words or "")
    if found is None:
        return None
    step, movable, start, targets = found.groups()
    return {"step": int(step), "movable": movable, "through": [start, *targets.split()[1::2]],
            "answer": "no path"}


def moving_movable(task: t.Task) -> str | None:
    """The first movable, by name, that has a motion model (one that moves by itself), else
    the first one."""
    names = sorted(initial_poses(task))
    moving = [n for n in names if getattr(movable_geometry(task, n), "motion", None) is not None]
    return next(iter(moving or names), None)


def body_components(task: t.Task, grid, movable: str | None) -> ComponentMap | None:
    geometry = movable_geometry(task, movable) if movable else None
    if geometry is None or (geometry.footprint is None and geometry.mesh is None):
        return None
    return fixed_map_components(grid, footprint_of(geometry))


def marked_parts(task: t.Task, scene: Scene, components: ComponentMap | None
                 ) -> tuple[int | None, set[int]]:
    """(the component the movable starts in, the components of configurations it cannot
    reach, other than that one)."""
    if components is None:
        return None, set()
    poses = task.manifest.configurations
    start_name = initial_poses(task).get(scene.movable)
    start = components.at(*poses[start_name][:2]) if start_name in poses else 0
    walled = {components.at(*poses[n][:2]) for n in scene.unreachable if n in poses}
    return start or None, walled - {0, start}


def part_colours(grid, components: ComponentMap | None, start: int | None,
                 walled: set[int]) -> tuple[np.ndarray, bool]:
    """[row_from_bottom, col, rgb] of the map with each component of free space in a light
    colour and the walls bounding the walled-off parts red; and whether other parts (neither
    the start's nor walled off) were drawn."""
    colours = map_colours(grid.occupied)
    if components is None:
        return colours, False
    parts = cell_components(grid, components)
    ids = [int(i) for i in np.unique(parts) if i]
    others = [i for i in ids if i != start and i not in walled]
    for k, part in enumerate(others):
        colours[parts == part] = OTHER_PARTS[k % len(OTHER_PARTS)]
    if start is not None:
        colours[parts == start] = START_PART
    for part in walled:
        colours[parts == part] = WALLED_PART
    if walled:
        colours[bounding_walls(grid, np.isin(parts, list(walled)), components.size)] = \
            BOUNDING_WALL
    return colours, bool(others)


def cell_components(grid, components: ComponentMap) -> np.ndarray:
    """The component of each map cell's centre ([row_from_bottom, col]; 0: none)."""
    res = float(grid.resolution)
    xs = grid.origin[0] + (np.arange(grid.cols) + 0.5) * res
    ys = grid.origin[1] + (np.arange(grid.rows) + 0.5) * res
    cols = np.floor((xs - components.x0) / components.size).astype(int)
    rows = np.floor((ys - components.y0) / components.size).astype(int)
    height, width = components.labels.shape
    inside = ((rows >= 0) & (rows < height))[:, None] & ((cols >= 0) & (cols < width))[None, :]
    labels = components.labels[np.clip(rows, 0, height - 1)[:, None],
                               np.clip(cols, 0, width - 1)[None, :]]
    return np.where(inside, labels, 0)


def bounding_walls(grid, part: np.ndarray, cell_size: float) -> np.ndarray:
    """The blocked map cells that bound `part`: reached from it through free cells within
    the band the body's disc leaves along the walls (a cell more than the proof cells'
    size), then one cell further."""
    steps = max(1, math.ceil(cell_size / float(grid.resolution))) + \
        max(1, math.ceil(band_width(grid, part)))
    grown = ndimage.binary_dilation(part, np.ones((3, 3), bool), iterations=steps,
                                    mask=grid.free)
    return ndimage.binary_dilation(grown, np.ones((3, 3), bool)) & grid.occupied


def band_width(grid, part: np.ndarray) -> float:
    """How many map cells the part keeps from the nearest wall (the disc's radius)."""
    if not part.any():
        return 0.0
    distance = ndimage.distance_transform_edt(grid.free)
    return float(distance[part].min())


def draw_motions(draw: ImageDraw.ImageDraw, frame, poses: dict, scene: Scene) -> None:
    """The motions the map rules out, thin; then the last plan's, the failed one red."""
    for cut in scene.cut:
        motion_arrow(draw, frame, poses, [cut.start, cut.target], FAILED, 1)
    for motion in scene.motions:
        failed = motion.get("answer") == "no path"
        motion_arrow(draw, frame, poses, motion.get("through", []), FAILED if failed else MOTION,
                     3 if failed else 2)


def motion_arrow(draw: ImageDraw.ImageDraw, frame, poses: dict, through: list[str], colour,
                 width: int) -> None:
    """Straight arrows from each configuration of `through` to the next."""
    points = [frame.point(*poses[n][:2]) for n in through if n in poses]
    for a, b in zip(points, points[1:]):
        if math.dist(a, b) < 1:
            continue
        draw.line([a, b], fill=colour + (230,), width=width)
        arrow_head(draw, a, b, colour + (255,), 4.0 + 2 * width)


def draw_marked_configurations(draw: ImageDraw.ImageDraw, frame, task: t.Task, scene: Scene,
                               labels: Labels) -> None:
    for name, pose in sorted(task.manifest.configurations.items()):
        if len(pose) != 3 or name not in task.all_objects:
            continue
        cx, cy = frame.point(pose[0], pose[1])
        draw.ellipse([cx - 3, cy - 3, cx + 3, cy + 3], fill=(0, 0, 0, 255))
        if name in scene.unreachable:
            draw.ellipse([cx - 8, cy - 8, cx + 8, cy + 8], outline=UNREACHED + (255,), width=3)
        elif name in scene.reachable:
            draw.ellipse([cx - 7, cy - 7, cx + 7, cy + 7], outline=REACHED + (255,), width=2)
        labels.put((cx, cy), name, (0, 0, 0))


def legend_entries(scene: Scene, start: bool, walled: bool, others: bool) -> list[tuple]:
    who = scene.movable or "the movable"
    entries = []
    if start:
        entries.append(("swatch", f"free space {who} starts in", START_PART))
    if walled:
        entries += [("swatch", "walled off from it", WALLED_PART),
                    ("swatch", "walls around it", BOUNDING_WALL)]
    if others:
        entries.append(("swatch", "other parts", OTHER_PARTS[0]))
    if scene.reachable:
        entries.append(("ring", f"reachable by {who}", REACHED))
    if scene.unreachable:
        entries.append(("ring", "not reached" if not scene.cut else "unreachable", UNREACHED))
    if scene.cut:
        entries.append(("arrow", "motion the map rules out", FAILED))
    if scene.motions:
        entries.append(("arrow", "last plan's motion", MOTION))
    if any(m.get("answer") == "no path" for m in scene.motions):
        entries.append(("arrow", "the motion that failed", FAILED))
    return entries
