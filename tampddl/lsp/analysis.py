"""What the language server knows about one open document: its diagnostics (exactly what
`tampddl lint` reports for the files it belongs to) and the checked Task for navigation.

A document is a domain (a file holding `(define (domain`), a problem, or a map manifest
(YAML). A problem is checked with its domain: the file set in the server's `domain`
setting, else the `.pddl` file beside it that defines the domain its `(:domain NAME)`
names (`domain.pddl` first), else `domain.pddl`. A manifest is checked through each problem
beside it whose `(:map "...")` names it. Open buffers are read instead of their files.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from pathlib import Path

from tampddl.check.task import Task
from tampddl.codes import Severity
from tampddl.diagnostics import Diagnostic, Span
from tampddl.frontend import load, lowering_diagnostics
from tampddl.sources import editor_buffers, read_input_text

DOMAIN_DEFINITION = re.compile(r"\(\s*define\s*\(\s*domain\s+([^\s()]+)", re.I)
PROBLEM_DOMAIN = re.compile(r"\(\s*:domain\s+([^\s()]+)", re.I)
MAP_REFERENCE = re.compile(r"\(\s*:map\s+\"([^\"\n]*)\"", re.I)
YAML_SUFFIXES = (".yaml", ".yml")


@dataclass
class Analysis:
    """The findings for one document and, when it checked, the Task it belongs to."""

    path: Path
    diagnostics: list[Diagnostic] = field(default_factory=list)
    task: Task | None = None
    domain_file: Path | None = None


def is_manifest(path: Path) -> bool:
    return path.suffix.lower() in YAML_SUFFIXES


def analyse(path: Path, buffers: dict[Path, str], domain_setting: Path | None = None
            ) -> Analysis:
    """Lint the files `path` belongs to, reading `buffers` instead of their files."""
    path = path.resolve()
    with editor_buffers(buffers):
        if is_manifest(path):
            return analyse_manifest(path, buffers)
        text = buffers.get(path) or read_or_empty(path)
        if DOMAIN_DEFINITION.search(text):
            return linted(path, path, [])
        domain = domain_setting or domain_for(path, text, buffers)
        if domain is None:
            note = Diagnostic(str(path), Span.point(1, 1), "", Severity.NOTE,
                               "no domain found for this problem: put its domain beside it "
                               "(domain.pddl) or set the `domain` setting of tampddl")
            return Analysis(path, [note])
        return linted(path, domain.resolve(), [path])


def linted(path: Path, domain: Path, problems: list[Path]) -> Analysis:
    result = load(domain, problems)
    diagnostics = sorted(result.diagnostics + lowering_diagnostics(result),
                         key=Diagnostic.sort_key)
    mine = [d for d in diagnostics if same_file(d.file, path)]
    task = result.tasks[0] if problems and result.tasks else result.domain
    return Analysis(path, mine, task, domain)


def analyse_manifest(path: Path, buffers: dict[Path, str]) -> Analysis:
    """The manifest's findings, through every problem beside it that names it."""
    found: dict[tuple, Diagnostic] = {}
    task = None
    for problem, text in problems_naming(path, buffers):
        domain = domain_for(problem, text, buffers)
        if domain is None:
            continue
        analysis = linted(path, domain, [problem])
        task = task or analysis.task
        for d in analysis.diagnostics:
            found.setdefault((d.span, d.code, d.message), d)
    return Analysis(path, sorted(found.values(), key=Diagnostic.sort_key), task)


def file_group(path: Path, buffers: dict[Path, str], domain_setting: Path | None = None
               ) -> tuple[Path, list[Path]] | None:
    """The domain `path` belongs to and every problem checked with it (beside the domain,
    beside `path`, or open), for references and rename across files."""
    path = path.resolve()
    if is_manifest(path):
        problems = problems_naming(path, buffers)
        domain = next((d for d in (domain_setting or domain_for(p, t, buffers)
                                   for p, t in problems) if d is not None), None)
    else:
        text = buffers.get(path) or read_or_empty(path)
        domain = path if DOMAIN_DEFINITION.search(text) else \
            domain_setting or domain_for(path, text, buffers)
    if domain is None:
        return None
    domain = domain.resolve()
    folders = {domain.parent, path.parent} | {p.parent for p in buffers if p.suffix == ".pddl"}
    return domain, [p for folder in sorted(folders)
                    for p in problems_of(domain, folder, buffers, domain_setting)]


def problems_of(domain: Path, folder: Path, buffers: dict[Path, str],
                domain_setting: Path | None) -> list[Path]:
    """The problems in `folder` that `lint` would check with `domain`."""
    files = pddl_files(folder, buffers)
    return [p for p, text in files if not DOMAIN_DEFINITION.search(text)
            and (domain_setting or domain_for(p, text, buffers, files) or p).resolve() == domain]


def problems_naming(manifest: Path, buffers: dict[Path, str]) -> list[tuple[Path, str]]:
    """The problems beside `manifest` whose `(:map "...")` names it, with their texts."""
    return [(problem, text) for problem, text in pddl_files(manifest.parent, buffers)
            if any(same_file(manifest.parent / m, manifest)
                   for m in MAP_REFERENCE.findall(text))]


def domain_for(problem: Path, text: str, buffers: dict[Path, str],
               files: list[tuple[Path, str]] | None = None) -> Path | None:
    """The domain file beside `problem` that defines the domain it names; `files`: those
    beside it with their texts, when already read."""
    named = PROBLEM_DOMAIN.search(text)
    wanted = named.group(1).lower() if named else None
    candidates = sorted(files if files is not None else pddl_files(problem.parent, buffers),
                        key=lambda item: (item[0].name != "domain.pddl", item[0].name))
    for candidate, candidate_text in candidates:
        defined = DOMAIN_DEFINITION.search(candidate_text)
        if defined and (wanted is None or defined.group(1).lower() == wanted):
            return candidate
    fallback = problem.parent / "domain.pddl"
    return fallback if fallback.is_file() else None


def pddl_files(folder: Path, buffers: dict[Path, str]) -> list[tuple[Path, str]]:
    """Each `.pddl` file in `folder` with its text (an open buffer's where there is one)."""
    paths = {p.resolve() for p in folder.glob("*.pddl")}
    paths |= {p for p in buffers if p.parent == folder.resolve() and p.suffix == ".pddl"}
    return [(p, buffers.get(p) or read_or_empty(p)) for p in sorted(paths)]


def read_or_empty(path: Path) -> str:
    try:
        return read_input_text(path)
    except (OSError, UnicodeDecodeError):
        return ""


def same_file(file: str | Path, path: Path) -> bool:
    try:
        return Path(file).resolve() == path
    except OSError:
        return False
