"""The registry of diagnostic codes. Codes are stable: never renumber, only add.

Letters name the stage: S syntax, N names, A arity, T types, R requirements,
P path/motion constraints, D durative actions and time, U unsupported PDDL 2.1/2.2/3
features, M map manifest, G geometry, L lowering, X tool errors.
Every code here is documented in docs/diagnostics.md and exercised by a test.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass


class Severity(str, enum.Enum):
    ERROR = "error"
    WARNING = "warning"
    NOTE = "note"


E, W = Severity.ERROR, Severity.WARNING


@dataclass(frozen=True)
class CodeInfo:
    severity: Severity
    title: str


CODES: dict[str, CodeInfo] = {
    # syntax
    "S001": CodeInfo(E, "unexpected character"),
    "S002": CodeInfo(E, "unclosed parenthesis"),
    "S003": CodeInfo(E, "unexpected closing parenthesis"),
    "S004": CodeInfo(E, "unexpected token"),
    "S005": CodeInfo(E, "unexpected end of file"),
    "S006": CodeInfo(E, "file is neither a domain nor a problem"),
    "S007": CodeInfo(E, "unterminated string"),
    "S008": CodeInfo(E, "forms nested too deeply"),
    # names
    "N001": CodeInfo(E, "unknown predicate"),
    "N002": CodeInfo(E, "unknown function"),
    "N003": CodeInfo(E, "undefined object or constant"),
    "N004": CodeInfo(E, "undeclared type"),
    "N005": CodeInfo(E, "duplicate definition"),
    "N006": CodeInfo(E, "unbound variable"),
    "N007": CodeInfo(W, "problem names a different domain"),
    "N008": CodeInfo(W, "built-in type redeclared"),
    "N009": CodeInfo(E, "section missing or repeated"),
    "N010": CodeInfo(W, "initial value given twice"),
    # arity
    "A001": CodeInfo(E, "wrong number of arguments"),
    # types
    "T001": CodeInfo(E, "type mismatch"),
    "T002": CodeInfo(E, "numeric expression expected"),
    "T003": CodeInfo(E, "cycle in the type hierarchy"),
    "T004": CodeInfo(E, "assignment to a fluent of another kind"),
    # requirements
    "R001": CodeInfo(E, "construct needs a requirement that is not declared"),
    "R002": CodeInfo(E, "unknown requirement"),
    "R003": CodeInfo(W, "standard construct used without its requirement"),
    # path / motion constraints
    "P001": CodeInfo(E, "path outside the top level of a precondition"),
    "P002": CodeInfo(E, "first argument of path is not a movable"),
    "P003": CodeInfo(E, "path start or waypoint is not a configuration"),
    "P004": CodeInfo(E, "path configurations of different types"),
    "P005": CodeInfo(E, "obstacle is not a movable with a configuration"),
    "P006": CodeInfo(E, "motion problem without a :map"),
    "P007": CodeInfo(E, "path without a waypoint"),
    "P008": CodeInfo(E, "`:avoid` outside a path constraint"),
    "P009": CodeInfo(E, "obstacle condition names a variable bound inside it"),
    "P010": CodeInfo(E, "carried term is not a movable other than the one that moves"),
    # durative actions and time (PDDL 2.1 / 2.2)
    "D001": CodeInfo(E, "time specifier outside a durative action's conditions and effects"),
    "D002": CodeInfo(E, "condition or effect of a durative action without a time"),
    "D003": CodeInfo(E, "`over all` on an effect"),
    "D004": CodeInfo(E, "duration missing or not of a form PDDL 2.1 allows"),
    "D005": CodeInfo(E, "`#t` outside a continuous effect"),
    # PDDL 2.1 / 2.2 / 3 features that are recognised but not supported
    "U001": CodeInfo(E, "PDDL 3 preferences are not supported"),
    "U002": CodeInfo(E, "PDDL 3 state-trajectory constraints are not supported"),
    # (until 0.1: every timed initial literal, and every durative action)
    "U003": CodeInfo(E, "timed values of functions are not supported"),
    "U004": CodeInfo(E, "durative-action construct not supported yet"),
    # manifest
    "M001": CodeInfo(E, "YAML syntax error"),
    "M002": CodeInfo(E, "manifest does not match its schema"),
    "M003": CodeInfo(E, "file not found"),
    "M004": CodeInfo(E, "image cannot be read"),
    "M005": CodeInfo(W, "manifest names an unknown object or type"),
    "M006": CodeInfo(E, "movable without geometry"),
    "M007": CodeInfo(E, "configuration without coordinates"),
    "M008": CodeInfo(E, "coordinates of the wrong length"),
    "M009": CodeInfo(E, "invalid map metadata"),
    "M010": CodeInfo(E, "mesh cannot be read"),
    "M011": CodeInfo(W, "quaternion is not normalised"),
    "M012": CodeInfo(E, "map image larger than the limit"),
    "M013": CodeInfo(E, "region gives fewer collision-free configurations than asked"),
    "M014": CodeInfo(E, "region names something it cannot draw for"),
    "M015": CodeInfo(E, "carried movable without a usable grasp"),
    "M016": CodeInfo(E, "movable of a timed motion without a speed limit"),
    "M017": CodeInfo(E, "number outside its physical range"),
    "M018": CodeInfo(E, "degenerate shape"),
    # geometry
    "G001": CodeInfo(W, "configuration overlaps fixed obstacles"),
    "G002": CodeInfo(W, "configuration leaves the map"),
    "G003": CodeInfo(W, "goal unreachable: the fixed map walls it off"),
    # lowering
    "L001": CodeInfo(E, "construct cannot be expressed in the target"),
    "L002": CodeInfo(E, "construct PDDLStream cannot express"),
    # tool
    "X001": CodeInfo(E, "input file cannot be read"),
    "X002": CodeInfo(E, "refinements file cannot be used"),
    "X003": CodeInfo(E, "input too large for the memory available"),
}
