"""Refuse inputs too large for the memory available, before reading them.

The front end and the lowering need about MEMORY_PER_BYTE bytes of address space per byte
of PDDL, with a margin: `lint` of a 16 MB Blocksworld problem from benchmarks/large_problem.py
peaks at 53 bytes a byte resident and runs within 1.2 GB of address space (75 bytes a byte).
Past the memory available a run would end in MemoryError or be killed.
"""

from __future__ import annotations

import os
import resource
from pathlib import Path

from tampddl.diagnostics import DiagnosticSink

MEMORY_PER_BYTE = 120
# Inputs needing less than this are never refused (Python itself needs more to start), so
# the editor's many small checks do not read /proc/meminfo each time.
ALWAYS_AVAILABLE = 64 << 20


def available_memory() -> int | None:
    """Bytes this process may still use: the address-space limit, else MemAvailable."""
    soft, _ = resource.getrlimit(resource.RLIMIT_AS)
    try:
        with open("/proc/meminfo", encoding="ascii") as meminfo:
            fields = dict(line.split(":", 1) for line in meminfo)
        free = int(fields["MemAvailable"].split()[0]) * 1024
    except (OSError, KeyError, ValueError):
        free = None
    limits = [v for v in (free, None if soft == resource.RLIM_INFINITY else soft) if v]
    return min(limits) if limits else None


def check_input_size(paths: list[Path], sink: DiagnosticSink) -> bool:
    """False, with an X003 error on the largest file, when the files would need more
    memory than is available."""
    sizes = {path: os.path.getsize(path) for path in paths if os.path.isfile(path)}
    needed = sum(sizes.values()) * MEMORY_PER_BYTE
    if needed <= ALWAYS_AVAILABLE:
        return True
    available = available_memory()
    if available is None or needed <= available:
        return True
    largest = max(sizes, key=sizes.get)
    sink.add(str(largest), None, "X003",
             f"the input is too large for the memory available: {mb(sizes[largest])} in "
             f"this file, about {mb(needed)} of memory needed to check it, "
             f"{mb(available)} available")
    return False


def exceeded_input_limit(size: int) -> int | None:
    """The limit on one input file's bytes when `size` is above it, else None: what the
    memory available allows at MEMORY_PER_BYTE (a file needing less than ALWAYS_AVAILABLE
    is never refused, and /proc/meminfo is not read for it). Checked on every file before it
    is read (`sources.read_input_bytes`), so gigabytes are refused instead of read."""
    if size * MEMORY_PER_BYTE <= ALWAYS_AVAILABLE:
        return None
    available = available_memory()
    if available is None or size * MEMORY_PER_BYTE <= available:
        return None
    return available // MEMORY_PER_BYTE


def mb(size: int) -> str:
    return f"{size / 1e9:.1f} GB" if size >= 1e9 else f"{size / 1e6:.1f} MB"
