"""Whatever `lint` accepts, `solve` must not crash on: numbers out of their physical range
and files that are not regular files.

Each case breaks a copy of examples/doors/ as a mutation once crashed `solve` (a NaN that
stopped GEOS, 1e308 that overflowed a cell index, a nanometre turning radius that exhausted
memory, a 1-pixel map, /dev/zero read until memory ran out, a loop of symbolic links), and
asserts that `lint` reports the code at its file, line and column and that `solve` refuses
the input (exit status 2), never an internal error (3).
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from PIL import Image

from tampddl.cli import main
from tampddl.exit_codes import EXIT_FINDINGS, EXIT_INPUT_ERROR
from tampddl.plan_files import read_plan
from tampddl.sources import InputRefused, read_input_bytes

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "doors"
DOMAIN, PROBLEM, MANIFEST, ROSMAP, IMAGE = (
    "domain.pddl", "doors-1.pddl", "doors-1.yaml", "doors-1.map.yaml", "doors-1.png")
ROBOT = "[[-1, -0.5], [1, -0.5], [1, 0.5], [-1, 0.5]]"


def doors(tmp_path: Path) -> Path:
    folder = tmp_path / "doors"
    shutil.copytree(EXAMPLE, folder)
    return folder


def edit(path: Path, old: str, new: str) -> None:
    text = path.read_text(encoding="utf-8")
    assert old in text, old
    path.write_text(text.replace(old, new, 1), encoding="utf-8")


def tiny_image(folder: Path) -> None:
    Image.new("L", (1, 1), 255).save(folder / IMAGE)


# name -> (file edited, old text, new text) or a function of the folder; the code and
# where lint reports it: (file, line, column)
NUMBER_CASES = {
    "nan-in-footprint": ((MANIFEST, ROBOT, "[[-1, -0.5], [.nan, -0.5], [1, 0.5], [-1, 0.5]]"),
                         ("M002", MANIFEST, 9, 29)),
    "configuration-1e308": ((MANIFEST, "c0: [16.3, 15, 0]", "c0: [1e308, 15, 0]"),
                            ("M017", MANIFEST, 15, 7)),
    "origin-1e308": ((ROSMAP, "origin: [0.0, 0.0, 0.0]", "origin: [1e308, 1e308, 0]"),
                     ("M009", ROSMAP, 3, 9)),
    "resolution-1e-300": ((ROSMAP, "resolution: 0.1", "resolution: 1e-300"),
                          ("M009", ROSMAP, 2, 13)),
    "footprint-without-area": ((MANIFEST, ROBOT, "[[0, 0], [0, 0], [0, 0]]"),
                               ("M018", MANIFEST, 9, 16)),
    "footprint-crossing-itself": ((MANIFEST, ROBOT, "[[-1, -0.5], [1, 0.5], [1, -0.5], [-1, 0.5]]"),
                                  ("M018", MANIFEST, 9, 16)),
    "turning-radius-1e-9": ((MANIFEST, "turning_radius: 2.0", "turning_radius: 1e-9"),
                            ("M017", MANIFEST, 10, 50)),
    "turning-radius-beyond-the-map": ((MANIFEST, "turning_radius: 2.0", "turning_radius: 1e6"),
                                      ("M017", MANIFEST, 10, 50)),
    "map-of-one-pixel": (tiny_image, ("M004", ROSMAP, 1, 8)),
}


def break_example(folder: Path, change) -> None:
    if callable(change):
        change(folder)
    else:
        file, old, new = change
        edit(folder / file, old, new)


def run(capsys, *argv: object) -> tuple[int, str]:
    status = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return status, out + err


def reported(output: str, code: str, folder: Path, file: str) -> list[tuple[int, int]]:
    """(line, column) of each `code` that `output` reports in `file`."""
    pattern = rf"^{re.escape(str(folder / file))}:(\d+):(\d+): {code} error"
    return [(int(a), int(b)) for a, b in re.findall(pattern, output, re.M)]


@pytest.mark.parametrize("name", sorted(NUMBER_CASES))
def test_numbers_out_of_range_are_findings_and_solve_refuses_them(name, tmp_path, capsys):
    change, (code, file, line, column) = NUMBER_CASES[name]
    folder = doors(tmp_path)
    break_example(folder, change)
    files = (folder / DOMAIN, folder / PROBLEM)
    status, output = run(capsys, "lint", *files)
    # an error of the input is a finding for lint (exit 1), as docs/diagnostics.md says
    assert status == EXIT_FINDINGS and reported(output, code, folder, file) == [(line, column)], output
    status, output = run(capsys, "solve", *files, "--timeout", "20")
    assert status == EXIT_INPUT_ERROR and "internal error" not in output, output
    assert reported(output, code, folder, file) == [(line, column)], output


def test_a_configuration_just_off_the_map_stays_a_warning(tmp_path, capsys):
    folder = doors(tmp_path)
    edit(folder / MANIFEST, "g:  [26, 26, 1.5708]", "g:  [-5, 26, 0]")
    status, output = run(capsys, "lint", folder / DOMAIN, folder / PROBLEM, "--no-proofs")
    assert status == EXIT_FINDINGS and " G002 warning" in output and "0 errors" in output


# -- files that are not regular files ----------------------------------------------------


def cli(*argv: object, timeout: float = 10) -> subprocess.CompletedProcess:
    """tampddl in a process of its own, killed after `timeout` s: a read that never ends
    fails the test instead of hanging it."""
    env = dict(os.environ, PYTHONPATH=str(Path(__file__).resolve().parents[1]))
    return subprocess.run([sys.executable, "-m", "tampddl", *map(str, argv)], env=env,
                          capture_output=True, text=True, timeout=timeout,
                          preexec_fn=cap_memory)


def cap_memory() -> None:
    """4 GB of address space: should /dev/zero be read after all, the child fails, not the
    machine."""
    import resource

    resource.setrlimit(resource.RLIMIT_AS, (4 << 30, 4 << 30))


def link(folder: Path, name: str, target: str) -> None:
    (folder / name).unlink()
    (folder / name).symlink_to(target)


def loop(folder: Path, name: str) -> None:
    link(folder, name, "other.yaml")
    (folder / "other.yaml").symlink_to(name)


# name -> how the example is broken; the X001 and where it is reported: (file, line, column),
# None for a file given on the command line
FILE_CASES = {
    "domain-is-dev-zero": (lambda f: link(f, DOMAIN, "/dev/zero"), (DOMAIN, None, None)),
    "problem-is-a-fifo": (lambda f: ((f / PROBLEM).unlink(), os.mkfifo(f / PROBLEM)),
                          (PROBLEM, None, None)),
    "map-yaml-is-dev-zero": (lambda f: link(f, ROSMAP, "/dev/zero"), (MANIFEST, 4, 8)),
    "map-yaml-is-dev-urandom": (lambda f: link(f, ROSMAP, "/dev/urandom"), (MANIFEST, 4, 8)),
    "manifest-is-a-loop-of-links": (lambda f: loop(f, MANIFEST), (PROBLEM, 4, 9)),
    "manifest-is-a-folder": (lambda f: ((f / MANIFEST).unlink(), (f / MANIFEST).mkdir()),
                             (PROBLEM, 4, 9)),
    "image-is-dev-zero": (lambda f: link(f, IMAGE, "/dev/zero"), (ROSMAP, 1, 8)),
}


@pytest.mark.parametrize("name", sorted(FILE_CASES))
def test_files_that_are_not_regular_files_are_refused_at_once(name, tmp_path):
    change, (file, line, column) = FILE_CASES[name]
    folder = doors(tmp_path)
    change(folder)
    done = cli("lint", folder / DOMAIN, folder / PROBLEM)
    where = f"{folder / file}:{line}:{column}" if line else f"{folder / file}"
    assert done.returncode == EXIT_INPUT_ERROR, done.stdout + done.stderr
    assert re.search(rf"^{re.escape(where)}: X001 error: .*cannot read ", done.stdout, re.M), \
        done.stdout


@pytest.mark.slow
def test_solve_refuses_dev_zero_as_it_refuses_it_in_lint(tmp_path):
    folder = doors(tmp_path)
    link(folder, ROSMAP, "/dev/zero")
    done = cli("solve", folder / DOMAIN, folder / PROBLEM, "--timeout", "20", timeout=60)
    assert done.returncode == EXIT_INPUT_ERROR, done.stderr
    assert f"X001 error: map YAML: cannot read {folder / ROSMAP}: it is a device" in done.stderr


@pytest.mark.parametrize("kind", ["device", "fifo", "folder", "loop"])
def test_every_input_reader_refuses_what_is_not_a_regular_file(kind, tmp_path):
    path = tmp_path / "plan.txt"
    if kind == "device":
        path.symlink_to("/dev/zero")
    elif kind == "fifo":
        os.mkfifo(path)
    elif kind == "folder":
        path.mkdir()
    else:
        path.symlink_to(path)
    with pytest.raises(InputRefused) as refused:
        read_plan(path)  # a plan file, read by validate and render
    assert refused.value.code == "X001" and str(path) in str(refused.value)
    assert "\n" not in str(refused.value)


def test_a_missing_file_stays_file_not_found(tmp_path):
    with pytest.raises(FileNotFoundError):
        read_input_bytes(tmp_path / "missing.yaml")
