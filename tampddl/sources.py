"""Where input files are read: every file tampddl reads as input (PDDL, manifests, map YAML,
images, meshes, plan, paths, statistics and refinements files) is opened here, and texts
that stand in for files on disk (an editor's unsaved buffers, `tampddl lsp`).

A path must name a regular file: a device (`/dev/zero` never ends), a FIFO (opening one
waits for a writer), a folder or a loop of symbolic links is refused before a byte is read,
and so is a file larger than the memory available allows (`input_size.exceeded_input_limit`).
Readers of source files (`syntax.parser.read_source`, the manifest's YAML reader) ask for an
open buffer first, so the language server checks what the user sees without saving it. A
context variable keeps the overlay to the analysis that set it.
"""

from __future__ import annotations

import errno
import os
import stat
from collections.abc import Iterator, Mapping
from contextlib import contextmanager
from contextvars import ContextVar
from pathlib import Path

from tampddl.input_size import exceeded_input_limit, mb

_BUFFERS: ContextVar[Mapping[str, str]] = ContextVar("editor_buffers", default={})


MISSING = (FileNotFoundError, NotADirectoryError)


def unreadable(error: OSError, what: str, path) -> tuple[str, str]:
    """(code, message) of a manifest file that cannot be read as input: M003 when it is
    missing, the refusal's own code (X001, X003) otherwise."""
    if isinstance(error, InputRefused):
        return error.code, f"{what}: {error}"
    return "M003", f"{what} '{path}' not found"


class InputRefused(OSError):
    """A path tampddl will not read, with the diagnostic code that says why: X001 (not a
    regular file) or X003 (too large). ``str()`` is one line naming the path."""

    def __init__(self, path: Path | str, reason: str, code: str = "X001") -> None:
        super().__init__(f"cannot read {path}: {reason}")
        self.path, self.reason, self.code = str(path), reason, code

    def __str__(self) -> str:
        return self.args[0]


def resolved(path: Path | str) -> Path:
    """The absolute path with symbolic links followed; a loop of links is left as written
    (absolute), so that reading it is refused with a message rather than a RuntimeError."""
    try:
        return Path(path).resolve()
    except (OSError, RuntimeError):  # RuntimeError: Python before 3.13 on a loop of links
        return Path(path).absolute()


def buffered_text(path: Path | str) -> str | None:
    """The open buffer's text for `path`, or None when the file should be read from disk."""
    buffers = _BUFFERS.get()
    return buffers.get(str(resolved(path))) if buffers else None


@contextmanager
def editor_buffers(texts: Mapping[Path, str]) -> Iterator[None]:
    """Within the block, each of `texts` is read instead of its file."""
    token = _BUFFERS.set({str(resolved(p)): text for p, text in texts.items()})
    try:
        yield
    finally:
        _BUFFERS.reset(token)


def check_input_file(path: Path | str) -> int:
    """The size of the regular file at `path`. FileNotFoundError (also NotADirectoryError)
    when nothing is there; InputRefused when it is not a regular file or too large."""
    try:
        info = os.stat(path)  # never blocks, unlike opening a FIFO
    except OSError as error:
        raise _refusal(path, error) from None
    return _checked_size(path, info)


def read_input_bytes(path: Path | str) -> bytes:
    """The whole of a regular file, refused (InputRefused) before reading when it is not
    one or is too large; reads no more than the limit even if the file grows meanwhile."""
    try:
        # O_NONBLOCK: should `path` become a FIFO after a stat, opening it does not wait
        handle = os.open(path, os.O_RDONLY | os.O_NONBLOCK | os.O_CLOEXEC)
    except OSError as error:
        raise _refusal(path, error) from None
    try:
        size = _checked_size(path, os.fstat(handle))  # the file opened, not a new one
    except InputRefused:
        os.close(handle)
        raise
    with os.fdopen(handle, "rb") as file:
        data = file.read(size + 1)
    if len(data) > size:
        raise InputRefused(path, "it grew while it was read", "X003")
    return data


def read_input_text(path: Path | str, encoding: str = "utf-8-sig") -> str:
    """`read_input_bytes` decoded (UnicodeDecodeError when it is not that encoding)."""
    return read_input_bytes(path).decode(encoding)


def _checked_size(path: Path | str, info: os.stat_result) -> int:
    kind = _not_regular(info.st_mode)
    if kind is not None:
        raise InputRefused(path, f"it is {kind}, not a regular file")
    limit = exceeded_input_limit(info.st_size)
    if limit is not None:
        raise InputRefused(path, f"{mb(info.st_size)}, more than the {mb(limit)} the memory "
                           "available allows for one input file", "X003")
    return info.st_size


def _not_regular(mode: int) -> str | None:
    """What the file is when it is not a regular file."""
    for test, kind in ((stat.S_ISDIR, "a folder"), (stat.S_ISCHR, "a device"),
                       (stat.S_ISBLK, "a device"), (stat.S_ISFIFO, "a pipe (FIFO)"),
                       (stat.S_ISSOCK, "a socket")):
        if test(mode):
            return kind
    return None if stat.S_ISREG(mode) else "not a regular file"


def _refusal(path: Path | str, error: OSError) -> OSError:
    """A missing file stays FileNotFoundError (callers name it M003 or X001 "no such file");
    anything else becomes an InputRefused naming the path."""
    if isinstance(error, (FileNotFoundError, NotADirectoryError)):
        return error
    if error.errno == errno.ELOOP:
        return InputRefused(path, "a loop of symbolic links")
    if isinstance(error, IsADirectoryError):
        return InputRefused(path, "it is a folder, not a regular file")
    return InputRefused(path, error.strerror or str(error))
