"""The documentation site: its generated pages cover the code, and `mkdocs build --strict`
builds it without a warning (the `docs` extra installs MkDocs: `make docs`)."""

from __future__ import annotations

import importlib.util
import os
import subprocess
import sys
from pathlib import Path

import pytest

pytest.importorskip("mkdocs")
pytest.importorskip("mkdocstrings")

from tampddl.codes import CODES  # noqa: E402

PROJECT = Path(__file__).resolve().parents[1]


def docs_hooks():
    spec = importlib.util.spec_from_file_location("docs_hooks", PROJECT / "scripts" / "docs_hooks.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_commands_page_has_every_subcommand() -> None:
    page = docs_hooks().commands_page()
    for command in ("lint", "convert", "solve", "explain", "planners", "validate", "render", "fmt",
                    "lsp", "bench generate"):
        assert f"## `tampddl {command}`" in page
        assert f"usage: tampddl {command}" in page


def test_codes_page_links_every_code() -> None:
    page = docs_hooks().codes_page(PROJECT / "docs" / "diagnostics.md")
    for code in CODES:
        assert f"| [{code}](diagnostics.md#{code.lower()}) |" in page


@pytest.mark.slow
def test_site_builds_strict_without_warnings(tmp_path: Path) -> None:
    run = subprocess.run([sys.executable, "-m", "mkdocs", "build", "--strict", "-d", str(tmp_path)],
                         cwd=PROJECT, capture_output=True, text=True, timeout=600,
                         env={**os.environ, "NO_MKDOCS_2_WARNING": "1", "PYTHONPATH": str(PROJECT)})
    output = run.stdout + run.stderr
    assert run.returncode == 0, output
    assert "WARNING" not in output
    assert (tmp_path / "commands" / "index.html").exists()
    assert (tmp_path / "api" / "index.html").exists()
