"""Messages that lead to the fix: a syntax error lists what can follow in its context, and
an unknown keyword, requirement, type, predicate, function, object, variable or plan step
names the closest declared name ("did you mean `visited`?"), in the text, JSON and SARIF
output alike. Each case breaks a copy of examples/doors; the language server's quick fix
is in test_lsp.py."""

from __future__ import annotations

import json

import pytest

from tampddl.cli import main
from tampddl.diagnostics import Span, Suggestion
from tampddl.suggestions import closest, did_you_mean, distance, threshold

PLAIN_ACTION_PARTS = "expected `:parameters`, `:precondition`, `:effect` or `)`"


# ------------------------------------------------------------------ the helper


def test_distance_counts_a_swap_of_neighbours_as_one_edit() -> None:
    assert distance("visited", "visietd", 3) == 1
    assert distance("visted", "visited", 3) == 1
    assert distance("abc", "xyz", 3) == 3
    assert distance("abc", "abcdef", 1) == 2  # the lengths alone are past the limit


def reference_distance(a: str, b: str) -> int:
    """The optimal-string-alignment distance, cell by cell."""
    table = [[i + j if not i * j else 0 for j in range(len(b) + 1)] for i in range(len(a) + 1)]
    for i in range(1, len(a) + 1):
        for j in range(1, len(b) + 1):
            table[i][j] = min(table[i - 1][j] + 1, table[i][j - 1] + 1,
                              table[i - 1][j - 1] + (a[i - 1] != b[j - 1]))
            if i > 1 and j > 1 and a[i - 1] == b[j - 2] and a[i - 2] == b[j - 1]:
                table[i][j] = min(table[i][j], table[i - 2][j - 2] + 1)
    return table[-1][-1]


def test_bit_parallel_distance_matches_the_table() -> None:
    words = ["", "a", "ab", "ba", "abc", "acb", "cab", "abcabc", "bcaacb", "aabbcc", "cbacba",
             "visited", "visted", "visietd", "o0", "oo0", "robot-conf", "robot-cnf"]
    for a in words:
        for b in words:
            assert distance(a, b, 99) == reference_distance(a, b), (a, b)


def test_threshold_is_a_third_of_the_length_at_least_one() -> None:
    assert [threshold(w) for w in ("a", "oo0", "visted", ":precondtion")] == [1, 1, 2, 4]


def test_the_closest_without_case_and_a_second_only_as_close() -> None:
    assert closest("VISTED", ["visited", "vista", "goal"]) == ["visited"]  # vista: 2 edits
    assert closest("oo", ["o1", "o0", "o2", "r1"]) == ["o0", "o1"]
    assert closest("rbot", ["robots", "robot"]) == ["robot"]


def test_no_suggestion_when_everything_is_far_or_a_whole_replacement() -> None:
    assert closest("teleport", ["typing", "adl"]) == []
    assert closest("a", ["g"]) == []  # one letter for another is no spelling mistake
    assert did_you_mean("zz", Span(1, 1, 1, 3), ["s", "g"]) == ("", ())


def test_did_you_mean_gives_the_message_and_the_replacements() -> None:
    span = Span(3, 5, 3, 8)
    assert did_you_mean("oo", span, ["o0", "o1"]) == (
        "; did you mean `o0` or `o1`?", (Suggestion("o0", span), Suggestion("o1", span)))


# ------------------------------------------------------------------ through the front end


def only_error(ws, *files: str):
    (found,) = [d for d in ws.load(*files).diagnostics if d.is_error]
    return found


def test_plain_action_offers_only_its_own_parts(doors) -> None:
    ws = doors.edit("domain.pddl", "(:action move", "(:action move :bogus")
    found = only_error(ws, "domain.pddl", "doors-1.pddl")
    assert found.code == "S004"
    assert found.message.endswith(PLAIN_ACTION_PARTS), found.message
    assert found.suggestions == ()


def test_misspelled_action_keyword(doors) -> None:
    ws = doors.edit("domain.pddl", ":precondition (and", ":precondtion (and")
    found = only_error(ws, "domain.pddl", "doors-1.pddl")
    assert found.code == "S004"
    assert PLAIN_ACTION_PARTS in found.message
    assert found.message.endswith("; did you mean `:precondition`?"), found.message
    assert [s.replacement for s in found.suggestions] == [":precondition"]
    assert found.suggestions[0].span == found.span


def test_durative_action_offers_only_its_own_parts(doors) -> None:
    ws = doors.edit("domain.pddl", "(:action open",
                    "(:durative-action open :precondition (visited ?x)")
    found = only_error(ws, "domain.pddl", "doors-1.pddl")
    assert "expected `:parameters`, `:duration`, `:condition`, `:effect` or `)`" \
        in found.message, found.message
    assert "`:precondition`" not in found.message.split("; expected ")[1].split(";")[0]
    assert [s.replacement for s in found.suggestions] == [":condition"]


def test_misspelled_section_keyword(doors) -> None:
    ws = doors.edit("domain.pddl", "(:predicates", "(:predicats")
    found = only_error(ws, "domain.pddl", "doors-1.pddl")
    assert found.message.endswith("did you mean `:predicates`?"), found.message


@pytest.mark.parametrize("file, old, new, code, wanted", [
    ("domain.pddl", "(visited ?to)))", "(visted ?to)))", "N001", "visited"),
    ("domain.pddl", "(= (pose ?r) ?from)", "(= (poze ?r) ?from)", "N002", "pose"),
    ("doors-2.pddl", "(= (open-pose d0) o0)", "(= (open-pose d0) oo0)", "N003", "o0"),
    ("domain.pddl", "(visited ?c - robot-conf)", "(visited ?c - robot-cnf)", "N004",
     "robot-conf"),
    ("domain.pddl", "(= (pose ?r) ?from)", "(= (pose ?r) ?frm)", "N006", "?from"),
    ("domain.pddl", ":typing :object", ":TYPNG :object", "R002", ":typing"),
], ids=["predicate", "function", "object", "type", "variable", "requirement"])
def test_unknown_names_suggest_the_closest(doors, file, old, new, code, wanted) -> None:
    ws = doors.edit(file, old, new)
    found = only_error(ws, "domain.pddl", "doors-2.pddl")
    assert found.code == code
    assert found.message.endswith(f"; did you mean `{wanted}`?"), found.message
    (suggestion,) = found.suggestions
    assert suggestion == Suggestion(wanted, found.span)


# ------------------------------------------------------------------ output formats


def lint(capsys, ws, *options) -> dict | list:
    status = main(["lint", str(ws.path("domain.pddl")), str(ws.path("doors-2.pddl")),
                   *options])
    assert status == 1
    return json.loads(capsys.readouterr().out)


@pytest.fixture
def misspelled(doors):
    """doors-2 with `oo0` for `o0` at 9:23."""
    return doors.edit("doors-2.pddl", "(= (open-pose d0) o0)", "(= (open-pose d0) oo0)")


def test_json_carries_the_suggestion(capsys, misspelled) -> None:
    (found,) = lint(capsys, misspelled, "--format", "json")
    assert found["suggestions"] == [{"replacement": "o0", "span": {
        "line": found["line"], "column": found["column"], "end_line": found["end_line"],
        "end_column": found["end_column"]}}]
    text = misspelled.read("doors-2.pddl").splitlines()[found["line"] - 1]
    assert text[found["column"] - 1:found["end_column"] - 1] == "oo0"


def test_sarif_carries_the_suggestion_as_a_fix(capsys, misspelled) -> None:
    (result,) = lint(capsys, misspelled, "--format", "sarif")["runs"][0]["results"]
    (fix,) = result["fixes"]
    (change,) = fix["artifactChanges"]
    (replacement,) = change["replacements"]
    region = result["locations"][0]["physicalLocation"]["region"]
    assert replacement == {"deletedRegion": region, "insertedContent": {"text": "o0"}}
    assert change["artifactLocation"] == \
        result["locations"][0]["physicalLocation"]["artifactLocation"]


def test_plan_steps_suggest_actions_and_objects(capsys, doors) -> None:
    plan = doors.write("doors-1.plan", "(mvoe r1 s b0)\n")
    status = main(["validate", str(doors.path("domain.pddl")),
                   str(doors.path("doors-1.pddl")), str(plan)])
    assert status != 0
    assert "no action `mvoe`; did you mean `move`?" in capsys.readouterr().out
    doors.write("doors-1.plan", "(move r1 s bb0)\n")
    main(["validate", str(doors.path("domain.pddl")), str(doors.path("doors-1.pddl")),
          str(plan)])
    assert "no object `bb0`; did you mean `b0`?" in capsys.readouterr().out


@pytest.fixture
def doors(workspace):
    return workspace.copy("doors")
