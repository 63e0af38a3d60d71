"""Shared fixtures: copies of the examples in a temporary folder, ready to be broken.

`workspace` gives a `Workspace` over `tmp_path`; `ws.copy("doors")` copies an example's files
there, `ws.edit(name, old, new)` changes one exact piece of text (failing loudly if the
example no longer contains it), and `ws.load(...)` runs the front end on the copies.
"""

from __future__ import annotations

import shutil
from dataclasses import dataclass
from pathlib import Path

import pytest

from tampddl.frontend import FrontEndResult, load

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


@dataclass
class Workspace:
    """A folder of input files, usually a copy of one example."""

    root: Path

    def copy(self, example: str) -> "Workspace":
        for source in (EXAMPLES / example).iterdir():
            if source.is_file():
                shutil.copy(source, self.root / source.name)
        return self

    def path(self, name: str) -> Path:
        return self.root / name

    def read(self, name: str) -> str:
        return self.path(name).read_text(encoding="utf-8")

    def write(self, name: str, text: str | bytes) -> Path:
        target = self.path(name)
        if isinstance(text, bytes):
            target.write_bytes(text)
        else:
            target.write_text(text, encoding="utf-8")
        return target

    def edit(self, name: str, old: str, new: str) -> "Workspace":
        """Replace the first occurrence of `old` in file `name` by `new`."""
        text = self.read(name)
        assert old in text, f"{name} no longer contains {old!r}: update the test"
        self.write(name, text.replace(old, new, 1))
        return self

    def load(self, *names: str, bind_maps: bool = True) -> FrontEndResult:
        domain, *problems = [self.path(n) for n in names]
        return load(domain, problems, bind_maps=bind_maps)


@pytest.fixture
def workspace(tmp_path: Path) -> Workspace:
    return Workspace(tmp_path)


@pytest.fixture
def examples_dir() -> Path:
    return EXAMPLES


# ------------------------------------------------------------------ the fast parser

def pytest_addoption(parser) -> None:
    parser.addoption("--check-fast-parser", action="store_true",
                     help="compare every parse of the run with the lark parser's (slow)")


@pytest.fixture(autouse=True)
def check_fast_parser(request, monkeypatch) -> None:
    """Under --check-fast-parser, every text any test parses in this process is parsed by
    both paths, and a difference of AST or diagnostics fails that test."""
    if not request.config.getoption("--check-fast-parser"):
        return
    from tampddl.syntax import parser

    fast_parse = parser.parse_text

    def both(text: str, file: str, sink):
        reference = parser.DiagnosticSink()
        expected = parser.parse_with_lark(
            parser.cut_unsupported(text, file, reference), file, reference) \
            if parser.check_parentheses(text, file, reference) else []
        before = len(sink.items)
        definitions = fast_parse(text, file, sink)
        assert (definitions, sink.items[before:]) == (expected, reference.items), file
        return definitions

    from tampddl.format import source

    monkeypatch.setattr(parser, "parse_text", both)
    monkeypatch.setattr(source, "parse_text", both)
