"""Map images are measured from their header before decoding, and refused over the limit.

The big image is written here, row by row through zlib, so the test itself never holds it.
"""

from __future__ import annotations

import struct
import warnings
import zlib
from pathlib import Path

from tampddl.cli import main
from tampddl.manifest.rosmap import MAX_MAP_PIXELS, max_map_pixels


def chunk(kind: bytes, data: bytes) -> bytes:
    body = kind + data
    return struct.pack(">I", len(data)) + body + struct.pack(">I", zlib.crc32(body))


def write_black_png(path: Path, width: int, height: int) -> None:
    """A valid 8-bit greyscale PNG, all black: a few hundred kB for 13000 x 13000."""
    compressor = zlib.compressobj(9)
    row = b"\0" * (width + 1)  # filter byte, then the pixels
    data = b"".join(compressor.compress(row) for _ in range(height)) + compressor.flush()
    header = struct.pack(">IIBBBBB", width, height, 8, 0, 0, 0, 0)
    path.write_bytes(b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", header) + chunk(b"IDAT", data)
                     + chunk(b"IEND", b""))


def lint_doors(workspace, capsys) -> tuple[int, str, str]:
    status = main(["lint", str(workspace.path("domain.pddl")),
                   str(workspace.path("doors-1.pddl"))])
    out, err = capsys.readouterr()
    return status, out, err


def test_a_huge_black_png_is_refused_from_its_header(workspace, capsys, monkeypatch):
    monkeypatch.delenv("TAMPDDL_MAX_MAP_PIXELS", raising=False)
    ws = workspace.copy("doors")
    write_black_png(ws.path("doors-1.png"), 13000, 13000)
    assert ws.path("doors-1.png").stat().st_size < 1_000_000
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # Pillow's DecompressionBombWarning would raise here
        status, out, err = lint_doors(ws, capsys)
    assert status == 1 and err == ""
    assert "doors-1.map.yaml:1:8: M012 error: map image" in out
    assert "13000 x 13000 pixels, more than the limit of 25,000,000" in out
    assert "DecompressionBomb" not in out


def test_the_limit_can_be_raised(workspace, capsys, monkeypatch):
    ws = workspace.copy("doors")
    write_black_png(ws.path("doors-1.png"), 400, 400)
    monkeypatch.setenv("TAMPDDL_MAX_MAP_PIXELS", "159999")
    assert " M012 error" in lint_doors(ws, capsys)[1]
    monkeypatch.setenv("TAMPDDL_MAX_MAP_PIXELS", "160000")
    assert " M012 " not in lint_doors(ws, capsys)[1]  # read: a black map, G001 warnings


def test_a_limit_that_is_not_a_positive_number_keeps_the_default(monkeypatch):
    for value in ("", "lots", "-5", "0", "1e9"):
        monkeypatch.setenv("TAMPDDL_MAX_MAP_PIXELS", value)
        assert max_map_pixels() == MAX_MAP_PIXELS
    monkeypatch.setenv("TAMPDDL_MAX_MAP_PIXELS", " 1000 ")
    assert max_map_pixels() == 1000
