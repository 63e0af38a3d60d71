"""Hover, go-to-definition, completion and document symbols, read off a checked Task.

The name under the cursor is found in the line's text; what it names is decided by where it
stands (after `(`: a predicate, function or action; after `-`: a type; a `?variable`: a
parameter of the action around it; else an object) and looked up in the Task, whose every
declaration keeps the span of its name. Configurations and movables also lead to their
entry in the map manifest, whose loader keeps the position of every YAML node.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

from tampddl.check import task as t
from tampddl.check.types import TypeHierarchy
from tampddl.diagnostics import Span

WORD = re.compile(r"\??[A-Za-z_][A-Za-z0-9_\-]*")


@dataclass(frozen=True)
class Location:
    file: Path
    span: Span


@dataclass(frozen=True)
class Found:
    """A declared name: its kind, a one-line description and where it is declared."""

    kind: str  # predicate | function | type | object | action | parameter
    name: str
    detail: str
    location: Location | None
    manifest: Location | None = None  # a movable's or configuration's manifest entry
    geometry: str = ""  # coordinates, footprint and motion model, from the manifest


def word_at(line: str, character: int) -> tuple[str, int] | None:
    """The name or variable covering `character` (0-based) and its start column."""
    for match in WORD.finditer(line):
        if match.start() <= character <= match.end():
            return match.group(), match.start()
    return None


def context_of(line: str, start: int) -> str:
    """`head` after `(`, `type` after `-` or `either`, else `argument`."""
    before = line[:start].rstrip()
    if before.endswith("("):
        return "head"
    if before.endswith(" -") or before == "-" or re.search(r"\(\s*either(\s+\S+)*$", before,
                                                           re.I):
        return "type"
    return "argument"


def find(task: t.Task, line_text: str, line: int, character: int) -> Found | None:
    """What the name at (`line`, `character`) (0-based) declares, or None."""
    word = word_at(line_text, character)
    if word is None:
        return None
    text, start = word
    if text.startswith("?"):
        return parameter(task, text.lower(), line + 1)
    kinds = {"head": ("predicate", "function", "action", "type", "object"),
             "type": ("type", "object", "predicate", "function"),
             "argument": ("object", "function", "type", "predicate")}
    for kind in kinds[context_of(line_text, start)]:
        found = LOOKUPS[kind](task, text.lower())
        if found is not None:
            return found
    return None


def domain_location(task: t.Task, span: Span | None) -> Location | None:
    return Location(Path(task.domain_file), span) if span else None


def predicate(task: t.Task, name: str) -> Found | None:
    declared = task.predicates.get(name)
    if declared is None:
        return None
    return Found("predicate", name, f"(:predicates ({name}{signature(declared.parameters)}))",
                 domain_location(task, declared.span))


def function(task: t.Task, name: str) -> Found | None:
    declared = task.functions.get(name)
    if declared is None:
        return None
    detail = f"(:functions ({name}{signature(declared.parameters)}) - {describe(declared.type)})"
    return Found("function", name, detail, domain_location(task, declared.span))


def action(task: t.Task, name: str) -> Found | None:
    declared = task.actions.get(name)
    if declared is None:
        return None
    detail = f"(:action {name} :parameters ({signature(declared.parameters).strip()}))"
    return Found("action", name, detail, domain_location(task, declared.name_span))


def type_(task: t.Task, name: str) -> Found | None:
    declared = task.types.get(name)
    if declared is None:
        return None
    parent = f" - {declared.parent}" if declared.parent else ""
    built_in = "" if declared.span else " (built in)"
    return Found("type", name, f"(:types {name}{parent}){built_in}",
                 domain_location(task, declared.span))


def object_(task: t.Task, name: str) -> Found | None:
    declared = task.all_objects.get(name)
    if declared is None:
        return None
    file = task.domain_file if declared.constant else task.problem_file
    section = ":constants" if declared.constant else ":objects"
    location = Location(Path(file), declared.span) if file and declared.span else None
    found = Found("object", name, f"({section} {name} - {describe(declared.type)})", location)
    return with_manifest(task, declared, found)


def with_manifest(task: t.Task, declared: t.ObjectDecl, found: Found) -> Found:
    """Add a configuration's coordinates or a movable's geometry, and its manifest entry."""
    manifest = task.manifest
    if manifest is None:
        return found
    hierarchy = TypeHierarchy(task.types)
    name = declared.name
    if hierarchy.is_configuration(declared.type) and name in manifest.configurations:
        coordinates = ", ".join(f"{c:g}" for c in manifest.configurations[name])
        region = manifest.drawn.get(name)
        if region is not None:  # drawn, not written: point at its region
            return Found(found.kind, name, f"{name} - {describe(declared.type)}",
                         None, Location(manifest.file, manifest.key_span_of("regions", region)),
                         f"coordinates: [{coordinates}], drawn from region `{region}`")
        return Found(found.kind, name, found.detail, found.location,
                     Location(manifest.file, manifest.key_span_of("configurations", name)),
                     f"coordinates: [{coordinates}]")
    if hierarchy.is_movable(declared.type) and declared.type:
        geometry = manifest.geometry_for(name, hierarchy.most_specific_first(declared.type[0]))
        if geometry is None:
            return found
        entry = ("objects", name) if name in manifest.objects else \
            ("types", next((ty for ty in hierarchy.most_specific_first(declared.type[0])
                            if ty in manifest.types), declared.type[0]))
        return Found(found.kind, name, found.detail, found.location,
                     Location(manifest.file, manifest.key_span_of(*entry)),
                     describe_geometry(geometry))
    return found


def describe_geometry(geometry) -> str:
    parts = []
    if geometry.footprint is not None:
        points = ", ".join(f"[{x:g}, {y:g}]" for x, y in geometry.footprint)
        parts.append(f"footprint: [{points}]")
    if geometry.mesh is not None:
        parts.append(f"mesh: {geometry.mesh}")
    if geometry.motion is not None:
        radius = geometry.motion.turning_radius
        extra = f", turning radius {radius:g}" if radius is not None else ""
        parts.append(f"motion: {geometry.motion.model}{extra}")
    return "\n".join(parts)


def parameter(task: t.Task, name: str, line: int) -> Found | None:
    """`?x` of the action whose text holds `line` (1-based)."""
    for declared in task.actions.values():
        span = declared.span
        if span is None or not span.line <= line <= span.end_line:
            continue
        for p in declared.parameters:
            if p.name.lower() == name:
                return Found("parameter", name,
                             f"{name} - {describe(p.type)}, a parameter of `{declared.name}`",
                             domain_location(task, p.span))
    return None


def describe(expr: t.TypeExpr) -> str:
    """A type as PDDL writes it: `t` or `(either a b)`."""
    return expr[0] if len(expr) == 1 else f"(either {' '.join(expr)})"


def signature(parameters) -> str:
    return "".join(f" {p.name} - {describe(p.type)}" for p in parameters)


LOOKUPS = {"predicate": predicate, "function": function, "action": action, "type": type_,
           "object": object_}


# ------------------------------------------------------------------ completion


def completions(task: t.Task, line_text: str, character: int, line: int) -> list[Found]:
    """Declared names that fit where the cursor is."""
    before = line_text[:character]
    partial = re.search(r"\??[A-Za-z0-9_\-]*$", before).group()
    start = character - len(partial)
    if partial.startswith("?"):
        names = [parameter(task, p.name, line + 1) for a in task.actions.values()
                 if a.span and a.span.line <= line + 1 <= a.span.end_line
                 for p in a.parameters]
    else:
        kinds = {"head": ("predicate", "function"), "type": ("type",),
                 "argument": ("object",)}[context_of(line_text, start)]
        names = [LOOKUPS[kind](task, name) for kind in kinds for name in declared(task, kind)]
    return [n for n in names if n is not None and n.name.startswith(partial.lower())]


def declared(task: t.Task, kind: str) -> list[str]:
    return list({"predicate": task.predicates, "function": task.functions,
                 "type": {k: v for k, v in task.types.items() if k != t.UNKNOWN},
                 "object": task.all_objects}[kind])


# ------------------------------------------------------------------ symbols


def symbols(task: t.Task, path: Path) -> list[Found]:
    """The declarations written in `path`: actions, predicates, functions, types, objects."""
    found = [LOOKUPS[kind](task, name)
             for kind in ("type", "predicate", "function", "action", "object")
             for name in (declared(task, kind) if kind != "action" else task.actions)]
    return [f for f in found if f is not None and f.location is not None
            and Path(f.location.file).resolve() == path]
