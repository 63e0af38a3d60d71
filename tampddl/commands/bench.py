"""`tampddl bench generate DOMAIN ...`: the paper's benchmark instances, drawn on disk."""

from __future__ import annotations


def add_parser(commands) -> None:
    # the generators' options live beside them; this module keeps the command in its place
    from tampddl.bench.generate import add_parser as add_bench

    add_bench(commands)
