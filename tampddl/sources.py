"""Texts that stand in for files on disk: an editor's unsaved buffers (`tampddl lsp`).

Readers of source files (`syntax.parser.read_source`, the manifest's YAML reader) ask here
first, so the language server checks what the user sees without saving it. A context
variable keeps the overlay to the analysis that set it.
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping
from contextlib import contextmanager
from contextvars import ContextVar
from pathlib import Path

_BUFFERS: ContextVar[Mapping[str, str]] = ContextVar("editor_buffers", default={})


def buffered_text(path: Path | str) -> str | None:
    """The open buffer's text for `path`, or None when the file should be read from disk."""
    buffers = _BUFFERS.get()
    return buffers.get(str(Path(path).resolve())) if buffers else None


@contextmanager
def editor_buffers(texts: Mapping[Path, str]) -> Iterator[None]:
    """Within the block, each of `texts` is read instead of its file."""
    token = _BUFFERS.set({str(Path(p).resolve()): text for p, text in texts.items()})
    try:
        yield
    finally:
        _BUFFERS.reset(token)
