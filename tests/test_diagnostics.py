"""Diagnostics: every broken input gives the right code at the right file, line and column.

Each case copies an example into tmp_path, breaks it with exact text edits, runs the front
end and looks for exactly one diagnostic of the expected code at the expected place. Messages
are never compared: they are for people and may change; codes and positions may not.

Cases that show a bug in the front end are written as the behaviour should be and marked
xfail(strict=True), with the bug in the reason; fixing the bug makes them pass (and then
the marker must go).
"""

from __future__ import annotations

import re
import sys
import types
from dataclasses import dataclass, field
from pathlib import Path

import pytest

from tampddl.codes import CODES, Severity
from tampddl.diagnostics import Diagnostic, DiagnosticSink
from tampddl.lower.pddlstream import lower_to_pddlstream
from tampddl.lower.up import LoweringError, lower_to_up
from tampddl.abstraction.refinements import load_refinements

DOCS = Path(__file__).resolve().parents[1] / "docs" / "diagnostics.md"

# The example files the cases edit (see examples/README.md).
DOMAIN, PROBLEM, MANIFEST, ROSMAP, IMAGE = (
    "domain.pddl", "doors-1.pddl", "doors-1.yaml", "doors-1.map.yaml", "doors-1.png")
MAZE_PROBLEM = "problem.pddl"
DESIGN = "doors-2.pddl"

PATH_FORM = "(path ?r ?from ?to :avoid (forall (?d - door) (?d (door-pose ?d))))"
GOAL = "(:goal (visited g))"


# ------------------------------------------------------------------ cases


@dataclass(frozen=True)
class Replace:
    """Replace the first `old` in `file` by `new`."""

    file: str
    old: str
    new: str

    def apply(self, ws) -> None:
        ws.edit(self.file, self.old, self.new)


@dataclass(frozen=True)
class Write:
    """Replace the whole content of `file` (text or bytes)."""

    file: str
    content: str | bytes

    def apply(self, ws) -> None:
        ws.write(self.file, self.content)


@dataclass(frozen=True)
class Case:
    """Broken input and the one diagnostic it must produce.

    `files` are the domain and problems given to the front end (default: the example's own);
    `line` and `column` are None only for file-level codes (X001). `stage="lower"` also lowers
    the task to UP, for L001; `stage="pddlstream"` to PDDLStream, for L002; `stage="proof"` adds lint's proof, for G003.
    """

    code: str
    file: str
    line: int | None
    column: int | None
    edits: tuple = ()
    example: str = "doors"
    files: tuple[str, ...] = ()
    stage: str = "load"
    setup: object = field(default=None, compare=False)  # callable(monkeypatch), e.g. stubs

    @property
    def where(self) -> tuple:
        return (self.file, self.line, self.column)


def edit(file: str, old: str, new: str) -> tuple[Replace]:
    return (Replace(file, old, new),)


DEFAULT_FILES = {"doors": (DOMAIN, PROBLEM), "maze": (DOMAIN, MAZE_PROBLEM), "design": (DESIGN,)}


def diagnostics_of(case: Case, workspace, monkeypatch) -> list[Diagnostic]:
    """Build the case's input in tmp_path and run the front end (and lowering) on it."""
    if case.setup is not None:
        case.setup(monkeypatch)
    ws = workspace.copy(case.example)
    for change in case.edits:
        change.apply(ws)
    result = ws.load(*(case.files or DEFAULT_FILES[case.example]))
    diagnostics = list(result.diagnostics)
    if case.stage == "refinements":
        problem = lower_to_up(result.tasks[0]).problem
        sink = DiagnosticSink()
        assert load_refinements(ws.path("refinements.json"), problem, sink) is None
        diagnostics += sink.items
    if case.stage == "proof":  # what lint adds after the front end (commands/lint.py)
        from tampddl.commands.lint import unreachable_goals

        diagnostics += unreachable_goals(result)
    if case.stage in ("lower", "pddlstream"):
        assert not result.has_errors, render(diagnostics)
        lower = lower_to_up if case.stage == "lower" else lower_to_pddlstream
        try:
            lower(result.tasks[0])
        except LoweringError as error:
            diagnostics += error.sink.items
    return diagnostics


def place(d: Diagnostic) -> tuple:
    return (Path(d.file).name, d.span.line if d.span else None,
            d.span.column if d.span else None)


def render(diagnostics: list[Diagnostic]) -> str:
    return "\n".join(f"{place(d)} {d.code} {d.severity.value}: {d.message}" for d in diagnostics)


def assert_reported(case: Case, diagnostics: list[Diagnostic]) -> None:
    """Exactly one diagnostic of the code, at the expected file, line and column, with the
    registered severity."""
    found = [d for d in diagnostics if d.code == case.code]
    assert [place(d) for d in found] == [case.where], render(diagnostics)
    assert found[0].severity is CODES[case.code].severity


def check(case: Case, workspace, monkeypatch) -> list[Diagnostic]:
    diagnostics = diagnostics_of(case, workspace, monkeypatch)
    assert_reported(case, diagnostics)
    return diagnostics


# ------------------------------------------------------------------ the variants asked for

SYNTAX = {
    "missing-paren-in-action": Case(
        "S002", DOMAIN, 13, 3, edit(DOMAIN, "(visited ?to)))", "(visited ?to))")),
    "missing-paren-at-end": Case(
        "S002", PROBLEM, 2, 1, edit(PROBLEM, GOAL + ")", GOAL)),
    "extra-paren-at-end": Case(
        "S003", DOMAIN, 21, 53, edit(DOMAIN, "(open-pose ?d))))", "(open-pose ?d)))))")),
    "extra-paren-in-goal": Case(
        "S003", PROBLEM, 11, 23, edit(PROBLEM, GOAL + ")", GOAL + "))")),
    "extra-paren-mid-domain": Case(  # the `)` that closed (define before `(:functions`
        "S003", DOMAIN, 7, 42,
        edit(DOMAIN, "(visited ?c - robot-conf))", "(visited ?c - robot-conf)))")),
    "unterminated-string": Case(
        "S007", PROBLEM, 4, 9, edit(PROBLEM, '(:map "doors-1.yaml")', '(:map "doors-1.yaml)')),
}

NAMES = {
    "unknown-predicate-in-goal": Case(
        "N001", PROBLEM, 11, 11, edit(PROBLEM, GOAL, "(:goal (visitd g))")),
    "unknown-predicate-in-effect": Case(
        "N001", DOMAIN, 17, 42, edit(DOMAIN, "(visited ?to)))", "(visits ?to)))")),
    "wrong-arity-predicate": Case(
        "A001", PROBLEM, 11, 10, edit(PROBLEM, GOAL, "(:goal (visited g s))")),
    "wrong-arity-function": Case(
        "A001", DOMAIN, 15, 27, edit(DOMAIN, "(= (pose ?r) ?from)", "(= (pose ?r ?to) ?from)")),
    "undeclared-type-in-domain": Case(
        "N004", DOMAIN, 7, 30, edit(DOMAIN, "(visited ?c - robot-conf)", "(visited ?c - robot-cnf)")),
    "undeclared-type-in-problem": Case(  # once, not once per object of the list
        "N004", PROBLEM, 5, 43, edit(PROBLEM, "s g b0 - robot-conf", "s g b0 - robot-cnf")),
    "undefined-object-in-goal": Case(
        "N003", PROBLEM, 11, 19, edit(PROBLEM, GOAL, "(:goal (visited zz))")),
    "undefined-object-in-init": Case(
        "N003", PROBLEM, 7, 18, edit(PROBLEM, "(= (pose r1) s)", "(= (pose r1) s9)")),
    "type-mismatch-argument": Case(
        "T001", PROBLEM, 11, 19, edit(PROBLEM, GOAL, "(:goal (visited d0))")),
    "type-mismatch-init-value": Case(
        "T001", PROBLEM, 7, 18, edit(PROBLEM, "(= (pose r1) s)", "(= (pose r1) c0)")),
    "type-mismatch-assign": Case(
        "T001", DOMAIN, 17, 36, edit(DOMAIN, "(assign (pose ?r) ?to)", "(assign (pose ?r) ?r)")),
}

REQUIREMENTS_AND_PATHS = {
    "motion-constraints-not-declared": Case(
        "R001", DOMAIN, 16, 24, edit(DOMAIN, " :motion-constraints)", ")")),
    "path-in-goal": Case(
        "P001", PROBLEM, 11, 27, edit(PROBLEM, GOAL, "(:goal (and (visited g) (path r1 s g)))")),
    "path-with-avoid-in-goal": Case(
        "P001", PROBLEM, 11, 27,
        edit(PROBLEM, GOAL, "(:goal (and (visited g) (path r1 s g :avoid)))")),
    "path-under-or": Case(
        "P001", DOMAIN, 16, 42, edit(DOMAIN, PATH_FORM, f"(or (visited ?to) {PATH_FORM})")),
    "path-under-not": Case(
        "P001", DOMAIN, 16, 29, edit(DOMAIN, PATH_FORM, f"(not {PATH_FORM})")),
    "path-under-nested-and": Case(
        "P001", DOMAIN, 16, 29, edit(DOMAIN, PATH_FORM, f"(and {PATH_FORM})")),
    "path-under-exists": Case(
        "P001", DOMAIN, 16, 50,
        edit(DOMAIN, PATH_FORM, f"(exists (?x - robot-conf) {PATH_FORM})")),
    "path-in-init": Case(
        "P001", PROBLEM, 7, 21, edit(PROBLEM, "(= (pose r1) s)", "(= (pose r1) s) (path r1 s g)")),
    "path-as-effect": Case(
        "P001", DOMAIN, 17, 55, edit(DOMAIN, "(visited ?to)))", "(visited ?to) (path ?r ?from ?to)))")),
    "path-with-avoid-as-effect": Case(
        "P001", DOMAIN, 17, 55,
        edit(DOMAIN, "(visited ?to)))", "(visited ?to) (path ?r ?from ?to :avoid)))")),
    "path-in-when-condition": Case(
        "P001", DOMAIN, 17, 61,
        edit(DOMAIN, "(visited ?to)))", "(visited ?to) (when (path ?r ?from ?to) (visited ?from))))")),
    "path-first-argument-a-configuration": Case(
        "P002", DOMAIN, 16, 30, edit(DOMAIN, "(path ?r ?from", "(path ?from ?from")),
    "path-first-argument-a-fluent": Case(
        "P002", DOMAIN, 16, 30, edit(DOMAIN, "(path ?r ?from", "(path (pose ?r) ?from")),
}

MANIFEST_CASES = {
    "configuration-without-coordinates": Case(
        "M007", PROBLEM, 5, 36, edit(MANIFEST, "  g:  [26, 26, 1.5708]\n", "")),
    "se3-pose-on-2d-map": Case(
        "M008", MANIFEST, 13, 7,
        edit(MANIFEST, "g:  [26, 26, 1.5708]", "g:  [26, 26, 0, 0, 0, 0, 1]")),
    "missing-map-image": Case(
        "M003", ROSMAP, 1, 8, edit(ROSMAP, "image: doors-1.png", "image: nothere.png")),
    "missing-map-yaml": Case(
        "M003", MANIFEST, 4, 8, edit(MANIFEST, "map: doors-1.map.yaml", "map: nothere.map.yaml")),
    "missing-manifest": Case(
        "M003", PROBLEM, 4, 9, edit(PROBLEM, '"doors-1.yaml"', '"nothere.yaml"')),
    "yaml-syntax-error": Case(
        "M001", MANIFEST, 3, 10, edit(MANIFEST, "version: 1", "version: [1")),
    "unknown-manifest-key": Case(
        "M002", MANIFEST, 3, 1, edit(MANIFEST, "version: 1", "version: 1\ncolour: red")),
    "unknown-geometry-key": Case(
        "M002", MANIFEST, 10, 5,
        edit(MANIFEST, "    motion:", "    colour: red\n    motion:")),
}

DUPLICATES = {
    "predicate": Case(
        "N005", DOMAIN, 7, 43,
        edit(DOMAIN, "(visited ?c - robot-conf)", "(visited ?c - robot-conf) (visited ?d - door)")),
    "action": Case(
        "N005", DOMAIN, 18, 12,
        edit(DOMAIN, "  (:action open", "  (:action move :parameters () :effect ())\n  (:action open")),
    "object": Case(
        "N005", PROBLEM, 5, 41, edit(PROBLEM, "s g b0 - robot-conf", "s g b0 g - robot-conf")),
    "object-shadowing-constant": Case(
        "N005", PROBLEM, 5, 13,
        edit(DOMAIN, "  (:types robot", "  (:constants r1 - robot)\n  (:types robot")),
    "type": Case(  # below two unrelated parents; below `object` and another is fine
        "N005", DOMAIN, 6, 53, edit(DOMAIN, "door-conf - configuration",
                                    "door-conf robot - configuration")),
    "function": Case(
        "N005", DOMAIN, 12, 25,
        edit(DOMAIN, "(button ?d - door) - robot-conf)", "(button ?d - door) (pose ?x) - robot-conf)")),
}


@pytest.mark.parametrize("case", SYNTAX.values(), ids=SYNTAX.keys())
def test_syntax_errors(case, workspace, monkeypatch):
    check(case, workspace, monkeypatch)


@pytest.mark.parametrize("case", NAMES.values(), ids=NAMES.keys())
def test_names_arity_and_types(case, workspace, monkeypatch):
    check(case, workspace, monkeypatch)


@pytest.mark.parametrize("case", REQUIREMENTS_AND_PATHS.values(),
                         ids=REQUIREMENTS_AND_PATHS.keys())
def test_requirements_and_path_constraints(case, workspace, monkeypatch):
    check(case, workspace, monkeypatch)


@pytest.mark.parametrize("case", MANIFEST_CASES.values(), ids=MANIFEST_CASES.keys())
def test_manifest_errors(case, workspace, monkeypatch):
    check(case, workspace, monkeypatch)


@pytest.mark.parametrize("case", DUPLICATES.values(), ids=DUPLICATES.keys())
def test_duplicate_definitions(case, workspace, monkeypatch):
    check(case, workspace, monkeypatch)


def test_missing_motion_requirement_is_the_only_finding(workspace, monkeypatch):
    """Without `:motion-constraints` the doors domain is still readable: R001, nothing else."""
    case = REQUIREMENTS_AND_PATHS["motion-constraints-not-declared"]
    assert [d.code for d in diagnostics_of(case, workspace, monkeypatch)] == ["R001"]


# ------------------------------------------------------------------ one case per code


def stub_trimesh(monkeypatch) -> None:
    """M010 needs trimesh; without it, stand in a loader that fails as trimesh does on a
    file that is not a mesh."""
    try:
        import trimesh  # noqa: F401
    except ImportError:
        def refuse(path, **options):
            raise ValueError(f"{path}: not a mesh file")

        monkeypatch.setitem(sys.modules, "trimesh", types.SimpleNamespace(load=refuse))


# r1 (2 x 1 m, heading east) fits nowhere in a box inside the wall between the rooms
REGION_IN_A_WALL = "regions:\n  spot:\n    type: robot-conf\n    for: r1\n    box: [[16, 2], [16.5, 10]]\n"
MESH_WORKSPACE = "  mesh: world.stl\n  bounds: [[0, 0, 0], [30, 30, 3]]"
BATTERY = edit(DOMAIN, "(button ?d - door) - robot-conf)",
               "(button ?d - door) - robot-conf\n              (battery ?r - robot) - number)")

EITHER_OBJECT = (
    Replace(PROBLEM, "c0 o0 - door-conf)", "c0 o0 - door-conf  x - (either robot door))"),
    Replace(MANIFEST, "objects:\n", "objects:\n  x: {footprint: [[0, 0], [1, 0], [1, 1]]}\n"),
)

def durative(body: str, duration: str = "(= ?duration 1)") -> tuple[Replace]:
    """A durative action `wait` before `open` (line 18), its second line `body`."""
    return edit(DOMAIN, "  (:action open", "  (:durative-action wait :parameters (?r - robot "
                f"?c - robot-conf) :duration {duration}\n    {body})\n  (:action open")


BY_CODE: dict[str, Case] = {
    # syntax
    "S001": Case("S001", DOMAIN, 6, 11, edit(DOMAIN, "(:types robot", "(:types @robot")),
    "S002": SYNTAX["missing-paren-in-action"],
    "S003": SYNTAX["extra-paren-at-end"],
    "S004": Case("S004", DOMAIN, 5, 18, edit(DOMAIN, "(:requirements :typing", "(:requirements typing")),
    "S005": Case("S005", DOMAIN, 1, 36, (Write(DOMAIN, "; the domain is still to be written\n"),)),
    "S006": Case("S006", PROBLEM, 2, 1, files=(PROBLEM,)),
    "S007": SYNTAX["unterminated-string"],
    "S008": Case("S008", DOMAIN, 17, 680,  # at the 129th `(`
                 edit(DOMAIN, "(visited ?to)))",
                      "(visited ?to) " + "(and " * 200 + ")" * 200 + "))")),
    # names
    "N001": NAMES["unknown-predicate-in-goal"],
    "N002": Case("N002", DOMAIN, 15, 28, edit(DOMAIN, "(= (pose ?r) ?from)", "(= (poze ?r) ?from)")),
    "N003": NAMES["undefined-object-in-goal"],
    "N004": NAMES["undeclared-type-in-domain"],
    "N005": DUPLICATES["predicate"],
    "N006": Case("N006", DOMAIN, 15, 33, edit(DOMAIN, "(= (pose ?r) ?from)", "(= (pose ?x) ?from)")),
    "N007": Case("N007", DESIGN, 21, 12, edit(DESIGN, "(:domain doors)", "(:domain doorz)"),
                 example="design"),
    "N008": Case("N008", DOMAIN, 6, 69, edit(DOMAIN, "- configuration)", "- configuration movable)")),
    "N009": Case("N009", PROBLEM, 2, 18, edit(PROBLEM, GOAL, "")),
    "N010": Case("N010", MAZE_PROBLEM, 13, 21,
                 edit(MAZE_PROBLEM, "(= (pose r1) s)", "(= (pose r1) s) (= (pose r1) s)"),
                 example="maze"),
    # arity and types
    "A001": NAMES["wrong-arity-predicate"],
    "T001": NAMES["type-mismatch-argument"],
    "T002": Case("T002", DOMAIN, 15, 27, edit(DOMAIN, "(= (pose ?r) ?from)", "(< (pose ?r) 3)")),
    "T003": Case("T003", DOMAIN, 6, 11, edit(DOMAIN, "(:types robot", "(:types a - b b - a robot")),
    "T004": Case("T004", DOMAIN, 17, 18, edit(DOMAIN, "(assign (pose ?r) ?to)", "(increase (pose ?r) ?to)")),
    # requirements
    "R001": REQUIREMENTS_AND_PATHS["motion-constraints-not-declared"],
    "R002": Case("R002", DOMAIN, 5, 62, edit(DOMAIN, ":motion-constraints)", ":motion-constraints :teleport)")),
    "R003": Case("R003", DOMAIN, 20, 19,
                 edit(DOMAIN, ":precondition (= (pose ?r) (button ?d))",
                      ":precondition (not (= (pose ?r) (button ?d)))")),
    # path constraints
    "P001": REQUIREMENTS_AND_PATHS["path-in-goal"],
    "P002": REQUIREMENTS_AND_PATHS["path-first-argument-a-configuration"],
    "P003": Case("P003", DOMAIN, 16, 33, edit(DOMAIN, "(path ?r ?from ?to", "(path ?r ?r ?to")),
    "P004": Case("P004", DOMAIN, 20, 69,
                 edit(DOMAIN, ":precondition (= (pose ?r) (button ?d))",
                      ":precondition (and (= (pose ?r) (button ?d)) "
                      "(path ?r (pose ?r) (door-pose ?d)))")),
    "P005": Case("P005", DOMAIN, 29, 51,
                 edit(DOMAIN, "(forall (?o - door) (?o (door-pose ?o)))",
                      "(forall (?o - door) ((door-pose ?o) ?o))"),
                 example="maze"),
    "P006": Case("P006", PROBLEM, 2, 18, edit(PROBLEM, '(:map "doors-1.yaml")', "")),
    "P007": Case("P007", DOMAIN, 16, 24, edit(DOMAIN, PATH_FORM, "(path ?r ?from)")),
    "P008": Case("P008", DOMAIN, 16, 37, edit(DOMAIN, PATH_FORM, "(visited ?to :avoid (?r ?from))")),
    "P009": Case("P009", DOMAIN, 16, 65,
                 edit(DOMAIN, PATH_FORM, "(path ?r ?from ?to :avoid (when (visited ?d) "
                      "(forall (?d - door) (?d (door-pose ?d)))))")),
    "P010": Case("P010", DOMAIN, 16, 51,
                 edit(DOMAIN, PATH_FORM, "(path ?r ?from ?to :carry (?r))")),
    # durative actions and time
    "D001": Case("D001", DOMAIN, 20, 19,
                 edit(DOMAIN, ":precondition (= (pose ?r) (button ?d))",
                      ":precondition (at start (= (pose ?r) (button ?d)))")),
    "D002": Case("D002", DOMAIN, 19, 30, durative(":condition (and) :effect (visited ?c)")),
    "D003": Case("D003", DOMAIN, 19, 30,
                 durative(":condition (and) :effect (over all (visited ?c))")),
    "D004": Case("D004", DOMAIN, 18, 77, durative(":effect (at end (visited ?c))",
                                                   duration="(= 1 ?duration)")),
    "D005": Case("D005", DOMAIN, 18, 90, durative(":effect (at end (visited ?c))",
                                                   duration="(= ?duration #t)")),
    # unsupported PDDL 2.1 / 2.2 / 3 features
    "U001": Case("U001", PROBLEM, 11, 27,
                 edit(PROBLEM, GOAL, "(:goal (and (visited g) (preference p1 (visited s))))")),
    "U002": Case("U002", PROBLEM, 12, 3,
                 edit(PROBLEM, GOAL, GOAL + "\n  (:constraints (always (visited g)))")),
    "U003": Case("U003", PROBLEM, 7, 28,
                 edit(PROBLEM, "(= (pose r1) s)", "(= (pose r1) s) (at 10 (= (pose r1) g))")),
    "U004": Case("U004", DOMAIN, 19, 26,
                 durative(":condition (at start (path ?r ?c ?c)) :effect (at end (visited ?c))")),
    # manifest
    "M001": MANIFEST_CASES["yaml-syntax-error"],
    "M002": MANIFEST_CASES["unknown-manifest-key"],
    "M003": MANIFEST_CASES["missing-map-image"],
    "M004": Case("M004", ROSMAP, 1, 8, (Write(IMAGE, b"this is not a PNG"),)),
    "M005": Case("M005", MANIFEST, 8, 3,
                 edit(MANIFEST, "objects:\n", "objects:\n  r9: {footprint: [[0, 0], [1, 0], [1, 1]]}\n")),
    "M006": Case("M006", PROBLEM, 5, 13,
                 edit(MANIFEST, "    motion: {model: reeds-shepp, turning_radius: 2.0}\n", "")),
    "M007": MANIFEST_CASES["configuration-without-coordinates"],
    "M008": MANIFEST_CASES["se3-pose-on-2d-map"],
    "M009": Case("M009", ROSMAP, 2, 13, edit(ROSMAP, "resolution: 0.1", "resolution: -0.1")),
    "M010": Case("M010", MANIFEST, 4, 9,
                 (Replace(MANIFEST, "  map: doors-1.map.yaml", MESH_WORKSPACE),
                  Write("world.stl", b"solid nothing\nthis is not a mesh\n")),
                 setup=stub_trimesh),
    "M011": Case("M011", MANIFEST, 13, 19,
                 edit(MANIFEST, "g:  [26, 26, 1.5708]", "g:  [26, 26, 0, 0, 0, 0, 2]")),
    "M012": Case("M012", ROSMAP, 1, 8, setup=lambda monkeypatch: monkeypatch.setenv(
        "TAMPDDL_MAX_MAP_PIXELS", "89999")),  # the map is 300 x 300
    "M013": Case("M013", MANIFEST, 18, 3, edit(MANIFEST, "# d0 open", "# d0 open\n" + REGION_IN_A_WALL)),
    "M014": Case("M014", MANIFEST, 19, 11, edit(MANIFEST, "# d0 open", "# d0 open\n" + REGION_IN_A_WALL.replace(
        "type: robot-conf", "type: door"))),
    "M015": Case("M015", PROBLEM, 5, 24,
                 edit(DOMAIN, "(?r - robot ?from ?to - robot-conf)",
                      "(?r - robot ?e - door ?from ?to - robot-conf)")
                 + edit(DOMAIN, PATH_FORM, "(path ?r ?from ?to :carry (?e))")),
    # a timed motion's movable without max_speed
    "M016": Case("M016", PROBLEM, 5, 13, durative(
        ":condition (over all (path ?r ?c ?c)) :effect (at end (visited ?c))",
        duration="(= ?duration (motion-time))")),
    # a turning radius of a nanometre: half a 0.1 m cell at least
    "M017": Case("M017", MANIFEST, 10, 50, edit(MANIFEST, "turning_radius: 2.0", "turning_radius: 1e-9")),
    # a footprint with no area
    "M018": Case("M018", MANIFEST, 9, 16, edit(
        MANIFEST, "[[-1, -0.5], [1, -0.5], [1, 0.5], [-1, 0.5]]", "[[0, 0], [0, 0], [0, 0]]")),
    # geometry
    "G001": Case("G001", MANIFEST, 13, 3, edit(MANIFEST, "g:  [26, 26, 1.5708]", "g:  [16.3, 26, 0]")),
    "G002": Case("G002", MANIFEST, 13, 3, edit(MANIFEST, "g:  [26, 26, 1.5708]", "g:  [-5, 26, 0]")),
    # g outside the map: the robot can be there in no motion, so the goal is walled off
    "G003": Case("G003", PROBLEM, 11, 10, edit(MANIFEST, "g:  [26, 26, 1.5708]", "g:  [-5, 26, 0]"),
                 stage="proof"),
    # lowering
    "L001": Case("L001", PROBLEM, 5, 73, EITHER_OBJECT, stage="lower"),
    "L002": Case("L002", DOMAIN, 13, 16, BATTERY, stage="pddlstream"),
    # tool
    "X001": Case("X001", "missing.pddl", None, None, files=("missing.pddl", PROBLEM)),
    "X002": Case("X002", "refinements.json", 2, 16, (
        Write("refinements.json", '[{"movable": "r1",\n "start": "s", ]}]'),), stage="refinements"),
}

# Codes no input can trigger today, each with the reason. Empty: every code is exercised
# (M010 through a stand-in loader when trimesh is not installed).
UNTRIGGERABLE: dict[str, str] = {
    # needs a process with little memory: test_unseen_inputs.py runs one
    "X003": "input too large for the memory available",
}


def test_one_geometry_finding_per_configuration_names_every_movable(workspace, monkeypatch):
    """Three robots of one type whose goal is in a wall: one G001, not three."""
    robots = (Replace(PROBLEM, "(:objects r1 - robot", "(:objects r1 r2 r3 - robot"),
              Replace(MANIFEST, "types:\n", "types:\n  robot: {footprint: [[-1, -0.5], [1, -0.5], "
                      "[1, 0.5], [-1, 0.5]]}\n"))
    case = Case("G001", MANIFEST, 14, 3, robots + BY_CODE["G001"].edits)
    (found,) = [d for d in check(case, workspace, monkeypatch) if d.code == "G001"]
    assert all(f"`{name}`" in found.message for name in ("r1", "r2", "r3")), found.message


@pytest.mark.parametrize("code", sorted(BY_CODE))
def test_every_code_is_triggered_by_input(code, workspace, monkeypatch):
    case = BY_CODE[code]
    assert case.code == code
    check(case, workspace, monkeypatch)


def test_the_code_table_covers_the_registry():
    assert set(BY_CODE) | set(UNTRIGGERABLE) == set(CODES)
    assert not set(BY_CODE) & set(UNTRIGGERABLE)


def test_warnings_are_warnings(workspace, monkeypatch):
    warnings = {code for code, info in CODES.items() if info.severity is Severity.WARNING}
    assert warnings == {"N007", "N008", "N010", "R003", "M005", "M011", "G001", "G002", "G003"}
    for code in sorted(warnings):
        found = [d for d in diagnostics_of(BY_CODE[code], workspace, monkeypatch)
                 if d.code == code]
        assert found and all(d.severity is Severity.WARNING for d in found)
        assert not any(d.is_error for d in found)


# ------------------------------------------------------------------ sections and lowering

SECTIONS = {
    "no-goal": BY_CODE["N009"],
    "no-domain-section": Case("N009", PROBLEM, 2, 18, edit(PROBLEM, "  (:domain doors)\n", "")),
    "two-goals": Case("N009", PROBLEM, 12, 4, edit(PROBLEM, GOAL, GOAL + "\n  (:goal (visited s))")),
    "two-maps": Case("N009", PROBLEM, 5, 4,
                     edit(PROBLEM, '(:map "doors-1.yaml")', '(:map "doors-1.yaml")\n  (:map "x.yaml")')),
    "two-domain-sections": Case("N009", PROBLEM, 4, 4,
                                edit(PROBLEM, "(:domain doors)", "(:domain doors)\n  (:domain doors)")),
    "two-metrics": Case("N009", PROBLEM, 13, 4,
                        edit(PROBLEM, GOAL, GOAL + "\n  (:metric minimize 0)\n  (:metric minimize 0)")),
    "action-with-two-effects": Case(
        "N009", DOMAIN, 17, 56,
        edit(DOMAIN, "(visited ?to)))", "(visited ?to)) :effect ())")),
}


@pytest.mark.parametrize("case", SECTIONS.values(), ids=SECTIONS.keys())
def test_sections_missing_or_repeated(case, workspace, monkeypatch):
    check(case, workspace, monkeypatch)


DERIVED = (
    Replace(DOMAIN, ":motion-constraints)", ":motion-constraints :derived-predicates)"),
    Replace(DOMAIN, "  (:action move",
            "  (:derived (reached ?c - robot-conf) (visited ?c))\n  (:action move"),
)

LOWERING = {
    "either-object-in-problem": BY_CODE["L001"],
    "derived-predicate-in-domain": Case("L001", DOMAIN, 13, 3, DERIVED, stage="lower"),
    "either-type-in-domain": Case(
        "L001", DOMAIN, 6, 32, edit(DOMAIN, "(:types robot door - movable",
                                    "(:types robot door - movable thing - (either robot door)"),
        stage="lower"),
}


@pytest.mark.parametrize("case", LOWERING.values(), ids=LOWERING.keys())
def test_lowering_errors_point_into_the_right_file(case, workspace, monkeypatch):
    check(case, workspace, monkeypatch)


def test_byte_order_mark_is_accepted(workspace):
    ws = workspace.copy("doors")
    ws.write(DOMAIN, "\ufeff" + ws.read(DOMAIN))
    assert ws.load(DOMAIN, PROBLEM).diagnostics == []


@dataclass(frozen=True)
class WindowsLineEndings:
    file: str

    def apply(self, ws) -> None:
        ws.path(self.file).write_bytes(ws.read(self.file).replace("\n", "\r\n").encode())


def test_crlf_line_endings_keep_positions(workspace, monkeypatch):
    case = NAMES["unknown-predicate-in-effect"]
    crlf = Case(case.code, case.file, case.line, case.column,
                case.edits + (WindowsLineEndings(DOMAIN),))
    check(crlf, workspace, monkeypatch)
    assert b"\r\n" in workspace.path(DOMAIN).read_bytes()


# ------------------------------------------------------------------ positions are never lost

ALL_CASES = {**{f"syntax/{k}": v for k, v in SYNTAX.items()},
             **{f"names/{k}": v for k, v in NAMES.items()},
             **{f"paths/{k}": v for k, v in REQUIREMENTS_AND_PATHS.items()},
             **{f"manifest/{k}": v for k, v in MANIFEST_CASES.items()},
             **{f"duplicate/{k}": v for k, v in DUPLICATES.items()},
             **{f"sections/{k}": v for k, v in SECTIONS.items()},
             **{f"lowering/{k}": v for k, v in LOWERING.items()},
             **{f"code/{k}": v for k, v in BY_CODE.items()}}


def unwrap(case):
    return case.values[0] if hasattr(case, "values") else case


@pytest.mark.parametrize("case", [unwrap(c) for c in ALL_CASES.values()], ids=ALL_CASES.keys())
def test_diagnostics_keep_their_position(case, workspace, monkeypatch):
    """Every diagnostic names a file, and all but file-level ones (X001) a span that lies
    inside that file, with a registered code."""
    for d in diagnostics_of(case, workspace, monkeypatch):
        assert d.code in CODES and d.file, d
        if d.code == "X001":
            continue
        assert d.span is not None, d
        lines = Path(d.file).read_text(encoding="utf-8", errors="replace").count("\n") + 1
        assert 1 <= d.span.line <= d.span.end_line <= lines, d
        assert d.span.column >= 1 and d.span.end_column >= 1, d
        assert (d.span.end_line, d.span.end_column) >= (d.span.line, d.span.column), d


# ------------------------------------------------------------------ documentation

ANCHOR = re.compile(r'^<a id="([a-z]\d{3})"></a>\s*\n### ([A-Z]\d{3}) — (.+)$', re.M)


def documented() -> dict[str, tuple[str, str]]:
    """code -> (anchor, title) for each `<a id="s001"></a>` + `### S001 — title` pair."""
    text = DOCS.read_text(encoding="utf-8")
    return {code: (anchor, title.strip()) for anchor, code, title in ANCHOR.findall(text)}


def test_every_code_is_documented_and_every_section_is_a_code():
    docs = documented()
    assert set(docs) == set(CODES)
    headings = re.findall(r"^### ([A-Z]\d{3})\b", DOCS.read_text(encoding="utf-8"), re.M)
    assert sorted(headings) == sorted(set(headings)), "a code has two sections"
    for code, (anchor, title) in docs.items():
        assert anchor == code.lower()
        assert title == CODES[code].title, code


def test_each_documented_section_has_an_example_and_a_fix():
    text = DOCS.read_text(encoding="utf-8")
    sections = re.split(r"^<a id=", text, flags=re.M)[1:]
    assert len(sections) == len(CODES)
    for section in sections:
        code = section[1:5].upper()
        assert "```" in section, f"{code}: no example"
        assert re.search(r"\*\*Fix", section), f"{code}: no fix"


# ------------------------------------------------------------------ lint reports what solve rejects


def solve_rejections(result) -> set[tuple]:
    """What `solve` and `convert --to up` stop on after a clean front end: lowering to UP."""
    if result.has_errors or not result.tasks:
        return set()
    try:
        lower_to_up(result.tasks[0])
    except LoweringError as error:
        return {(d.code, *place(d)) for d in error.sink.items}
    return set()


@pytest.mark.parametrize("case", [unwrap(c) for c in ALL_CASES.values()], ids=ALL_CASES.keys())
def test_lint_reports_first_what_solve_rejects(case, workspace, monkeypatch, capsys):
    """Every example, every broken variant: each input error lowering finds, `lint` has
    already reported with the same code and position."""
    import json

    from tampddl.cli import main

    if case.setup is not None:
        case.setup(monkeypatch)
    ws = workspace.copy(case.example)
    for change in case.edits:
        change.apply(ws)
    files = [str(ws.path(n)) for n in (case.files or DEFAULT_FILES[case.example])]
    rejected = solve_rejections(ws.load(*(case.files or DEFAULT_FILES[case.example])))
    capsys.readouterr()
    main(["lint", "--format", "json", *files])
    linted = {(d["code"], Path(d["file"]).name, d["line"], d["column"])
              for d in json.loads(capsys.readouterr().out)}
    assert rejected <= linted, (rejected, linted)


@pytest.mark.parametrize("example,files", [("doors", (DOMAIN, "doors-2.pddl")),
                                           ("doors", (DOMAIN, "doors-4.pddl")),
                                           ("maze", (DOMAIN, MAZE_PROBLEM)), ("design", (DESIGN,)),
                                           ("fetch", (DOMAIN, "fetch.pddl"))])
def test_examples_lint_clean_and_lower(example, files, workspace):
    ws = workspace.copy(example)
    result = ws.load(*files)
    assert not result.diagnostics and solve_rejections(result) == set()
