"""`tampddl lsp`: the language server, over standard input and output."""

from __future__ import annotations

import argparse


def add_parser(commands, help_line: str) -> None:
    lsp = commands.add_parser("lsp", help=help_line)
    lsp.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    from tampddl.lsp.server import serve

    return serve()
