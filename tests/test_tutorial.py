"""docs/tutorial.md runs as written: its files are written and its commands run in order.

A fenced block with `title="FILE"` is a file the reader writes (a later block with the same
title replaces it). A ```console block holds commands (`$ ` lines), each followed by lines that
must appear in its output (stdout and stderr together); a `...` line marks lines left out. `$ echo $?` checks the exit status of
the command before it, which must otherwise be 0.
"""

from __future__ import annotations

import os
import re
import stat
import subprocess
import sys
from dataclasses import dataclass, field
from pathlib import Path

import pytest

from tampddl.cli import main as tampddl

PROJECT = Path(__file__).resolve().parents[1]
TUTORIAL = PROJECT / "docs" / "tutorial.md"
FENCE = re.compile(r'^```(\w+)(?: title="([^"]+)")?\n(.*?)^```$', re.S | re.M)


@dataclass
class File:
    name: str
    text: str


@dataclass
class Command:
    line: str
    expected: list[str] = field(default_factory=list)
    status: int = 0


def tutorial_steps() -> list[File | Command]:
    steps: list[File | Command] = []
    for language, title, body in FENCE.findall(TUTORIAL.read_text(encoding="utf-8")):
        if title:
            steps.append(File(title, body))
        elif language == "console":
            steps.extend(console_commands(body))
    return steps


ELIDED = "..."  # output lines the tutorial leaves out


def console_commands(body: str) -> list[Command]:
    commands: list[Command] = []
    lines = body.splitlines()
    for index, line in enumerate(lines):
        if line == "$ echo $?":
            commands[-1].status = int(lines[index + 1])
        elif line.startswith("$ "):
            commands.append(Command(line[2:]))
        elif commands and line != ELIDED and not (index > 0 and lines[index - 1] == "$ echo $?"):
            commands[-1].expected.append(line)
    return commands


def shims(folder: Path) -> dict[str, str]:
    """`tampddl` and `python` in the commands: this interpreter and this source tree."""
    bin_dir = folder / ".bin"
    bin_dir.mkdir()
    for name, module in (("tampddl", "-m tampddl "), ("python", "")):
        script = bin_dir / name
        script.write_text(f'#!/bin/sh\nexec "{sys.executable}" {module}"$@"\n')
        script.chmod(script.stat().st_mode | stat.S_IEXEC)
    return {**os.environ, "PATH": f"{bin_dir}{os.pathsep}{os.environ['PATH']}",
            "PYTHONPATH": str(PROJECT)}


def test_tutorial_has_files_and_commands() -> None:
    steps = tutorial_steps()
    names = {step.name for step in steps if isinstance(step, File)}
    assert {"draw_map.py", "room.yaml", "domain.pddl", "problem.pddl"} <= names
    commands = [step for step in steps if isinstance(step, Command)]
    assert any(command.status == 1 for command in commands)  # the lint error on purpose
    assert all(command.expected or command.line.startswith(("python", "sed"))
               for command in commands)


def test_tutorial_files_lint_clean(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """The fast part: the tutorial's final files, its map drawn, are clean for lint."""
    for step in tutorial_steps():
        if isinstance(step, File):
            (tmp_path / step.name).write_text(step.text)
    subprocess.run([sys.executable, "draw_map.py"], cwd=tmp_path, check=True)
    status = tampddl(["lint", str(tmp_path / "domain.pddl"), str(tmp_path / "problem.pddl")])
    assert (status, capsys.readouterr().out.strip()) == (0, "no findings")


def test_tutorial_runs_as_written(tmp_path: Path) -> None:
    environment = shims(tmp_path)
    for step in tutorial_steps():
        if isinstance(step, File):
            (tmp_path / step.name).write_text(step.text)
            continue
        run = subprocess.run(step.line, shell=True, cwd=tmp_path, env=environment,
                             capture_output=True, text=True, timeout=300)
        output = run.stdout + run.stderr
        assert run.returncode == step.status, f"$ {step.line}\n{output}"
        for expected in step.expected:
            assert expected in output, f"$ {step.line}: {expected!r} not in\n{output}"
