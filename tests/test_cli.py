"""The command line: `tampddl lint` and `tampddl convert`, their output formats and exit codes.

Runs `tampddl.cli.main` in-process (capsys captures what it prints), and once through
`python -m tampddl` to prove the entry point works.
"""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

from tampddl.cli import main
from tampddl.codes import CODES

DOCS = Path(__file__).resolve().parents[1] / "docs" / "diagnostics.md"
GOAL = "(:goal (visited g))"

CLEAN = {
    "doors-1": ("doors", "domain.pddl", "doors-1.pddl"),
    "doors-2-and-4": ("doors", "domain.pddl", "doors-2.pddl", "doors-4.pddl"),
    "maze": ("maze", "domain.pddl", "problem.pddl"),
    "design": ("design", "doors-2.pddl"),
}


def run(capsys, *argv) -> tuple[int, str, str]:
    status = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return status, out, err


@pytest.fixture
def doors(workspace):
    """A copy of examples/doors."""
    return workspace.copy("doors")


@pytest.fixture
def broken(doors):
    """doors-1 with one error: an unknown predicate `visitd` at 11:11 of doors-1.pddl."""
    return doors.edit("doors-1.pddl", GOAL, "(:goal (visitd g))")


@pytest.fixture
def warned(doors):
    """doors-1 with one warning (N007) and no error."""
    return doors.edit("doors-1.pddl", "(:domain doors)", "(:domain doorz)")


def lint(capsys, ws, *options):
    return run(capsys, "lint", ws.path("domain.pddl"), ws.path("doors-1.pddl"), *options)


# ------------------------------------------------------------------ lint


@pytest.mark.parametrize("example", CLEAN.values(), ids=CLEAN.keys())
def test_lint_clean_example(capsys, examples_dir, example):
    folder, *files = example
    status, out, err = run(capsys, "lint", *(examples_dir / folder / f for f in files))
    assert (status, out, err) == (0, "no findings\n", "")


def test_lint_text_shows_location_source_line_and_caret(capsys, broken):
    status, out, _ = lint(capsys, broken)
    assert status == 1
    lines = out.splitlines()
    problem = broken.path("doors-1.pddl")
    assert re.fullmatch(rf"{re.escape(str(problem))}:11:11: N001 error: .+", lines[0])
    source = problem.read_text().splitlines()[10]
    assert lines[1] == "  " + source
    assert lines[2] == "  " + " " * 10 + "^" * len("visitd")
    assert source[10:16] == "visitd"
    assert lines[-1] == "1 error, 0 warnings"


def test_lint_json(capsys, broken):
    status, out, _ = lint(capsys, broken, "--format", "json")
    assert status == 1
    findings = json.loads(out)
    assert [(f["code"], f["severity"], f["line"], f["column"]) for f in findings] == [
        ("N001", "error", 11, 11)]
    assert Path(findings[0]["file"]) == broken.path("doors-1.pddl")
    assert (findings[0]["end_line"], findings[0]["end_column"]) == (11, 17)


def test_lint_json_clean_is_an_empty_list(capsys, doors):
    status, out, _ = lint(capsys, doors, "--format", "json")
    assert (status, json.loads(out)) == (0, [])


def test_lint_sarif_has_the_2_1_0_shape(capsys, broken):
    status, out, _ = lint(capsys, broken, "--format", "sarif")
    assert status == 1
    log = json.loads(out)
    assert log["version"] == "2.1.0"
    assert "sarif-2.1.0" in log["$schema"]
    (run_,) = log["runs"]
    driver = run_["tool"]["driver"]
    assert driver["name"] == "tampddl"
    (result,) = run_["results"]
    assert result["ruleId"] == "N001"
    assert result["level"] == "error"
    assert result["message"]["text"]
    location = result["locations"][0]["physicalLocation"]
    assert Path(location["artifactLocation"]["uri"]) == broken.path("doors-1.pddl")
    assert location["region"] == {"startLine": 11, "startColumn": 11,
                                  "endLine": 11, "endColumn": 17}
    (rule,) = driver["rules"]
    assert rule["id"] == "N001"
    assert rule["shortDescription"]["text"] == CODES["N001"].title
    anchor = rule["helpUri"].split("#")[1]
    assert f'<a id="{anchor}"></a>' in DOCS.read_text(encoding="utf-8")


def test_lint_github_annotations(capsys, broken):
    status, out, _ = lint(capsys, broken, "--format", "github")
    assert status == 1
    (line,) = out.splitlines()
    assert line.startswith("::error file=")
    assert f"file={broken.path('doors-1.pddl')},line=11,col=11," in line
    assert ",title=N001::" in line


def test_lint_github_warning_annotation(capsys, warned):
    _, out, _ = lint(capsys, warned, "--format", "github")
    assert out.startswith("::warning file=")


def test_lint_missing_file_is_a_tool_error(capsys, doors):
    status, out, _ = run(capsys, "lint", doors.path("missing.pddl"), doors.path("doors-1.pddl"))
    assert status == 2
    assert "X001" in out


def test_lint_missing_problem_file_is_a_tool_error(capsys, doors):
    status, out, _ = run(capsys, "lint", doors.path("domain.pddl"), doors.path("nothere.pddl"))
    assert status == 2
    assert "X001" in out


@pytest.mark.parametrize("argv", [
    ["lint", "--bogus", "d.pddl"],
    ["lint", "d.pddl", "--format", "xml"],
    ["lint", "d.pddl", "--fail-on", "note"],
    ["lint"],
    ["frobnicate"],
    [],
    ["convert", "d.pddl", "p.pddl"],  # --to is required
], ids=["unknown-option", "unknown-format", "unknown-severity", "no-domain",
        "unknown-command", "no-command", "convert-without-to"])
def test_bad_usage_exits_2(capsys, argv):
    with pytest.raises(SystemExit) as stop:
        main(argv)
    assert stop.value.code == 2
    assert "usage:" in capsys.readouterr().err


def test_fail_on_error_ignores_warnings(capsys, warned):
    status, out, _ = lint(capsys, warned, "--fail-on", "error")
    assert status == 0
    assert "N007 warning" in out
    assert out.splitlines()[-1] == "0 errors, 1 warning"


def test_warnings_fail_by_default(capsys, warned):
    assert lint(capsys, warned)[0] == 1


def test_fail_on_error_still_fails_on_errors(capsys, broken):
    assert lint(capsys, broken, "--fail-on", "error")[0] == 1


def test_no_maps_skips_the_manifest(capsys, doors):
    doors.edit("doors-1.yaml", "version: 1", "version: [1")
    assert lint(capsys, doors)[0] == 1
    assert lint(capsys, doors, "--no-maps") == (0, "no findings\n", "")


def test_help_names_every_command_as_it_is(capsys):
    with pytest.raises(SystemExit) as stop:
        main(["--help"])
    out = capsys.readouterr().out
    assert stop.value.code == 0 and "soon" not in out
    assert all(command in out for command in ("lint", "convert", "solve", "validate", "render"))


def test_version(capsys):
    with pytest.raises(SystemExit) as stop:
        main(["--version"])
    assert stop.value.code == 0
    assert capsys.readouterr().out.startswith("tampddl ")


def test_entry_point_runs_as_a_module(examples_dir, tmp_path):
    doors = examples_dir / "doors"
    command = [sys.executable, "-m", "tampddl", "lint", doors / "domain.pddl",
               doors / "doors-1.pddl"]
    done = subprocess.run(command, capture_output=True, text=True, timeout=120, cwd=tmp_path)
    assert (done.returncode, done.stdout) == (0, "no findings\n"), done.stderr
    missing = subprocess.run(command[:4] + [tmp_path / "missing.pddl"], capture_output=True,
                             text=True, timeout=120, cwd=tmp_path)
    assert missing.returncode == 2 and "X001" in missing.stdout


# ------------------------------------------------------------------ convert


def convert(capsys, ws, *options):
    return run(capsys, "convert", ws.path("domain.pddl"), ws.path("doors-1.pddl"), *options)


def test_convert_to_up_prints_the_problem(capsys, doors):
    status, out, err = convert(capsys, doors, "--to", "up")
    assert (status, err) == (0, "")
    assert "problem name = doors-1" in out
    for name in ("r1", "d0", "s", "g", "b0", "c0", "o0"):
        assert re.search(rf"\b{name}\b", out), name
    assert "motion constraints" in out
    assert re.search(r"waypoints\(r, from, \[to\]\)", out)


def test_convert_to_pddlstream_needs_a_folder_and_writes_one(capsys, doors, tmp_path):
    status, out, err = convert(capsys, doors, "--to", "pddlstream")
    assert status == 2 and out == "" and "pass -o DIR" in err
    out_dir = tmp_path / "out"
    status, out, err = convert(capsys, doors, "--to", "pddlstream", "-o", out_dir)
    assert status == 0 and out.startswith("wrote ")
    assert (out_dir / "problem.py").is_file() and (out_dir / "stream.pddl").is_file()


def test_convert_broken_input_exits_2_with_diagnostics(capsys, broken):
    status, out, err = convert(capsys, broken, "--to", "up")
    assert (status, out) == (2, "")
    assert ":11:11: N001 error" in err


def test_convert_without_problem_exits_2(capsys, doors):
    status, _, err = run(capsys, "convert", doors.path("domain.pddl"), "--to", "up")
    assert status == 2
    assert "no problem" in err


def snapshot(folder: Path) -> dict[str, bytes]:
    return {p.name: p.read_bytes() for p in sorted(folder.iterdir())}


def test_convert_writes_one_file_and_leaves_the_others(capsys, doors, tmp_path):
    out_dir = tmp_path / "out"
    out_dir.mkdir()
    for name in ("domain.pddl", "doors-1.pddl", "doors-1.yaml", "notes.txt", "doors-1.up"):
        (out_dir / name).write_text(f"precious {name}\n")
    before = snapshot(out_dir)
    status, out, _ = convert(capsys, doors, "--to", "up", "-o", out_dir)
    assert status == 0
    after = snapshot(out_dir)
    written = set(after) - set(before)
    assert len(written) == 1
    (name,) = written
    assert out.strip() == f"wrote {out_dir / name}"
    assert {k: after[k] for k in before} == before
    _, printed, _ = convert(capsys, doors, "--to", "up")
    assert after[name].decode() == printed


def test_convert_into_the_input_folder_leaves_the_inputs(capsys, doors):
    before = snapshot(doors.root)
    assert convert(capsys, doors, "--to", "up", "-o", doors.root)[0] == 0
    after = snapshot(doors.root)
    assert {k: after[k] for k in before} == before
    assert len(after) == len(before) + 1


def test_convert_creates_the_output_folder(capsys, doors, tmp_path):
    out_dir = tmp_path / "a" / "b"
    assert convert(capsys, doors, "--to", "up", "-o", out_dir)[0] == 0
    assert len(list(out_dir.iterdir())) == 1


@pytest.mark.parametrize("force", [[], ["--force"]], ids=["", "force"])
def test_convert_onto_an_existing_file_is_an_input_error(capsys, doors, tmp_path, force):
    target = tmp_path / "out.txt"
    target.write_text("precious\n")
    status, out, err = convert(capsys, doors, "--to", "up", "-o", target, *force)
    assert (status, out) == (2, "")
    assert "not a folder" in err and "internal error" not in err
    assert target.read_text() == "precious\n"


def test_convert_never_replaces_its_own_output_without_force(capsys, doors, tmp_path):
    out_dir = tmp_path / "out"
    assert convert(capsys, doors, "--to", "up", "-o", out_dir)[0] == 0
    (written,) = out_dir.iterdir()
    written.write_text("edited by hand\n")
    status, out, err = convert(capsys, doors, "--to", "up", "-o", out_dir)
    assert (status, out) == (2, "")
    assert "--force" in err
    assert written.read_text() == "edited by hand\n"
    assert convert(capsys, doors, "--to", "up", "-o", out_dir, "--force")[0] == 0
    assert written.read_text() != "edited by hand\n"
    assert list(out_dir.iterdir()) == [written]


def test_every_option_of_every_command_has_help() -> None:
    """`tampddl COMMAND --help` explains each argument, not only names it."""
    import argparse

    from tampddl.cli import build_parser

    def undocumented(parser: argparse.ArgumentParser, name: str):
        for action in parser._actions:
            if isinstance(action, argparse._SubParsersAction):
                for command, sub in action.choices.items():
                    yield from undocumented(sub, f"{name} {command}")
            elif not action.help:
                yield f"{name} {'/'.join(action.option_strings) or action.dest}"

    assert list(undocumented(build_parser(), "tampddl")) == []


def test_a_reader_that_goes_away_ends_the_command_quietly():
    """`tampddl planners | head -1`: the pipe closes under the command, which ends as a
    shell's tools do (128 + SIGPIPE), not as an internal error."""
    read, write = os.pipe()
    os.close(read)  # the reader is gone before the command writes anything
    try:
        run = subprocess.run([sys.executable, "-m", "tampddl", "planners"], stdout=write,
                             stderr=subprocess.PIPE, timeout=60)
    finally:
        os.close(write)
    error = run.stderr.decode()
    assert run.returncode == 128 + 13, error
    assert "internal error" not in error
