"""The front end as one call: read files, parse, check, bind the map manifest.

A file may hold a domain, a problem, or both (as the example of docs/design.md does);
problems found in the domain file are checked when no other problem file is given.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

from tampddl.check.checker import check_domain, check_problem
from tampddl.check.task import Task
from tampddl.diagnostics import Diagnostic, DiagnosticSink
from tampddl.input_size import check_input_size
from tampddl.syntax import ast
from tampddl.syntax.descent import collection_paused
from tampddl.syntax.parser import parse_file

if TYPE_CHECKING:  # annotations only: the binder imports the manifest model when it binds
    from tampddl.manifest.model import Region


@dataclass
class FrontEndResult:
    tasks: list[Task] = field(default_factory=list)
    domain: Task | None = None
    diagnostics: list[Diagnostic] = field(default_factory=list)

    @property
    def has_errors(self) -> bool:
        return any(d.is_error for d in self.diagnostics)


DrawCount = Callable[["Region"], int]  # how many configurations to draw from a region


def load(domain_path: Path, problem_paths: list[Path] = (), bind_maps: bool = True,
         draw_count: DrawCount | None = None) -> FrontEndResult:
    """``draw_count``: draw that many from each manifest region instead of its ``count``
    (`solve` draws more when a solve is stuck; the first draws stay the same)."""
    with collection_paused():
        return load_files(domain_path, problem_paths, bind_maps, draw_count)


def load_files(domain_path: Path, problem_paths: list[Path], bind_maps: bool,
               draw_count: DrawCount | None = None) -> FrontEndResult:
    sink = DiagnosticSink()
    result = FrontEndResult()
    if not check_input_size([Path(domain_path), *map(Path, problem_paths)], sink):
        result.diagnostics = sink.sorted()
        return result
    definitions = parse_file(Path(domain_path), sink)
    domains = [d for d in definitions if isinstance(d, ast.Domain)]
    problems = [d for d in definitions if isinstance(d, ast.Problem)]
    if definitions and not domains:
        sink.add(str(domain_path), definitions[0].span, "S006",
                 "expected a domain first: this file holds only a problem")
    for extra in domains[1:]:
        sink.add(str(domain_path), extra.name.span, "N005",
                 "a second domain in one file; give one domain per run")
    if domains:
        result.domain = check_domain(domains[0], sink)
        if problem_paths:
            problems = parsed_problems(problem_paths, sink)
        for problem in problems:
            task = check_problem(result.domain, problem, sink)
            if bind_maps:
                bind_map(task, problem, sink, draw_count)
            result.tasks.append(task)
    result.diagnostics = sink.sorted()
    return result


def parsed_problems(paths: list[Path], sink: DiagnosticSink) -> list[ast.Problem]:
    problems: list[ast.Problem] = []
    for path in paths:
        definitions = parse_file(Path(path), sink)
        found = [d for d in definitions if isinstance(d, ast.Problem)]
        if definitions and not found:
            sink.add(str(path), definitions[0].span, "S006",
                     "expected a problem: this file holds only a domain")
        problems.extend(found)
    return problems


def bind_map(task: Task, problem: ast.Problem, sink: DiagnosticSink,
             draw_count: DrawCount | None = None) -> None:
    """Load the manifest a problem names and bind it to the task's objects."""
    if task.map_file is None or problem.map is None:
        return
    from tampddl.check.binding import bind_manifest

    def draw_more(workspace, shapes, region: Region, count: int) -> list[tuple[float, ...]]:
        return draw_region(workspace, shapes, region, max(count, draw_count(region)))

    bind_manifest(task, problem, sink, draw=draw_region if draw_count is None else draw_more)


def draw_region(workspace, shapes, region, count) -> list[tuple[float, ...]]:
    """The motion layer's sampler, imported only for a manifest that has regions (the
    collision checkers take a while to import)."""
    from tampddl.motion.regions import draw_region as draw

    return draw(workspace, shapes, region, count)


def lowering_diagnostics(result: FrontEndResult) -> list[Diagnostic]:
    """What lowering to UP (which `solve` and `convert` do) reports on an input the checker
    accepted, so that `lint` reports it first; each finding once."""
    if result.has_errors:
        return []
    from tampddl.lower.up import LoweringError, checking_environment, lower_to_up

    found: dict[tuple, Diagnostic] = {}
    for task in result.tasks or ([result.domain] if result.domain else []):
        try:
            lower_to_up(task, checking_environment())
        except LoweringError as error:
            for d in error.sink.items:
                found.setdefault((d.file, d.span, d.code, d.message), d)
    return list(found.values())
