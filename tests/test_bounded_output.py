"""No cascades, a cap per file, and excerpts and messages of bounded length.

The inputs are small files of our own (or the doors example, edited), written to tmp_path.
"""

from __future__ import annotations

import json

from tampddl.cli import main
from tampddl.diagnostics import MAX_MESSAGE
from tampddl.report.formatters import MAX_PER_FILE, excerpt

DOMAIN = """(define (domain boxes)
  (:requirements :strips :typing)
  (:types box place)
  (:predicates (at ?b - box ?p - place))
  (:action move :parameters (?b - box ?from ?to - plase)
    :precondition (and (at ?b ?from) (on ?b ?from))
    :effect (and (not (at ?b ?from)) (at ?b ?to) (not (on ?b ?from)) (on ?b ?to))))
"""


def problem(objects: int, init: str) -> str:
    names = " ".join(f"p{i}" for i in range(objects))
    return (f"(define (problem boxes-1) (:domain boxes)\n  (:objects b1 - box {names} - place)\n"
            f"  (:init {init})\n  (:goal (at b1 p0)))\n")


def lint(capsys, *paths, options=()) -> tuple[int, str]:
    status = main(["lint", *map(str, paths), *options])
    return status, capsys.readouterr().out


def test_an_unknown_name_is_reported_once_and_an_unknown_type_once(workspace, capsys):
    """`on` is used three times, `plase` types two parameters used four times: two errors,
    no N001 per use and no T001 for the parameters typed `plase`."""
    ws = workspace
    ws.write("domain.pddl", DOMAIN)
    ws.write("problem.pddl", problem(2, "(at b1 p1)"))
    status, out = lint(capsys, ws.path("domain.pddl"), ws.path("problem.pddl"))
    codes = [line.split(": ")[1].split()[0] for line in out.splitlines() if ": N0" in line
             or ": T0" in line]
    assert status == 1 and codes == ["N004", "N001"], out
    assert out.count("note: used 2 more times in this file; reported at the first use only") == 1
    assert "note: used 1 more time" not in out  # `?from ?to - plase` is one place


def test_findings_are_capped_per_file_with_a_closing_line(workspace, capsys):
    """150 different undefined objects: 100 shown, a closing line, the summary counts all;
    JSON and --max-findings 0 keep every one."""
    plain = DOMAIN.replace("plase", "place").replace(" (on ?b ?from)", "").replace(
        " (not)", "").replace(" (on ?b ?to)", "")
    workspace.write("domain.pddl", plain)
    workspace.write("problem.pddl", problem(1, " ".join(f"(at b1 q{i})" for i in range(150))))
    files = workspace.path("domain.pddl"), workspace.path("problem.pddl")
    status, out = lint(capsys, *files)
    assert status == 1 and out.count(" N003 error") == MAX_PER_FILE == 100
    assert f"{files[1]}: ... and 50 more findings in this file" in out
    assert out.rstrip().endswith("150 errors, 0 warnings")
    assert lint(capsys, *files, options=("--max-findings", "0"))[1].count(" N003 error") == 150
    found = json.loads(lint(capsys, *files, options=("--format", "json"))[1])
    assert len(found) == 150


def test_deep_nesting_prints_a_short_excerpt(workspace, capsys):
    depth = 100_000
    workspace.write("deep.pddl", "(define (domain deep) (:requirements :strips) (:predicates (p))"
                    " (:action a :parameters () :precondition " + "(and " * depth
                    + ")" * depth + " :effect (p)))\n")
    status, out = lint(capsys, workspace.path("deep.pddl"))
    assert status == 1 and " S008 error" in out
    assert len(out) < 1000  # 600 kB before: the whole line, twice
    source, carets = out.splitlines()[1:3]
    assert source[carets.index("^")] == "("  # the caret still points at the 129th `(`


def test_excerpt_keeps_short_lines_and_windows_long_ones():
    assert excerpt("(at b1 x)", 2, 4) == ["  (at b1 x)", "   ^^"]
    line = "x" * 500 + "(bad)" + "y" * 500
    source, carets = excerpt(line, 501, 506)
    assert len(source) < 120 and source.startswith("  ...") and source.endswith("...")
    assert source[carets.index("^"):carets.index("^") + 5] == "(bad)"
    assert carets.count("^") == 5


def test_a_manifest_that_is_a_big_text_file_is_not_quoted_whole(workspace, capsys):
    ws = workspace.copy("doors")
    ws.write("notes.txt", "".join(f"user{i}:x:{i}:{i}:/home/user{i}:/bin/sh\n"
                                  for i in range(5000)))
    ws.edit("doors-1.pddl", '"doors-1.yaml"', '"notes.txt"')
    status, out = lint(capsys, ws.path("domain.pddl"), ws.path("doors-1.pddl"))
    assert status == 1 and " M002 error" in out
    assert len(out) < 1000  # 190 kB of the file quoted in the message before
    assert all(len(line) <= MAX_MESSAGE + 100 for line in out.splitlines())
