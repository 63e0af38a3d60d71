"""MkDocs hooks: pages generated from the code when the site is built (`make docs`).

`commands.md` is every subcommand's `--help`, from `tampddl.cli`'s parser; `codes.md` is
every diagnostic code of `tampddl.codes.CODES`, linked to its section of diagnostics.md.
Both are made in memory, so the source tree is never written and cannot drift.
"""

from __future__ import annotations

import argparse
import logging
import os
from collections.abc import Iterator
from pathlib import Path

from mkdocs.structure.files import File, Files

HELP_WIDTH = "96"  # argparse wraps help text at $COLUMNS
log = logging.getLogger("mkdocs.hooks.tampddl")


def on_files(files: Files, config) -> Files:
    files.append(File.generated(config, "commands.md", content=commands_page()))
    diagnostics = Path(config["docs_dir"]) / "diagnostics.md"
    files.append(File.generated(config, "codes.md", content=codes_page(diagnostics)))
    return files


def commands_page() -> str:
    from tampddl.cli import build_parser

    os.environ["COLUMNS"] = HELP_WIDTH
    sections = ["# Commands\n",
                "Every command and option, as `tampddl COMMAND --help` prints it (this page is "
                "generated from the argument parsers when the site is built).\n"]
    for name, parser in subcommands(build_parser(), "tampddl"):
        sections.append(f"## `{name}`\n\n```text\n{parser.format_help().rstrip()}\n```\n")
    return "\n".join(sections)


def subcommands(parser: argparse.ArgumentParser, name: str
                ) -> Iterator[tuple[str, argparse.ArgumentParser]]:
    """`parser` itself, then each of its subcommands (and theirs), depth first."""
    yield name, parser
    for action in parser._actions:  # argparse keeps its subparsers only here
        if isinstance(action, argparse._SubParsersAction):
            for child_name, child in action.choices.items():
                yield from subcommands(child, f"{name} {child_name}")


def codes_page(diagnostics: Path) -> str:
    from tampddl.codes import CODES

    documented = diagnostics.read_text(encoding="utf-8")
    rows = ["# Diagnostic codes\n",
            "Every code `lint`, `solve` and `convert` report (`tampddl.codes.CODES`; this page is "
            "generated from it), with its severity. Each links to its explanation, an example "
            "and the fix in [Diagnostics](diagnostics.md).\n",
            "| code | severity | what |", "| --- | --- | --- |"]
    for code, info in CODES.items():
        anchor = code.lower()
        if f'<a id="{anchor}"></a>' not in documented:
            log.warning("diagnostic code %s has no section in diagnostics.md", code)
        rows.append(f"| [{code}](diagnostics.md#{anchor}) | {info.severity.value} | {info.title} |")
    return "\n".join(rows) + "\n"
