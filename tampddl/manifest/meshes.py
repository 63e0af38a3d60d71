"""Mesh files, read once for everyone: the manifest loader (which reports a mesh it cannot read
as a diagnostic), the collision checkers, the motion layer's explanations and the renderer.

trimesh is imported only when a mesh is read, so importing the manifest stays cheap. A file is
read again only when it changes: the cache is keyed by the resolved path and the modification
time. It sits in the manifest package, as `rosmap.py` does for map images, because the
manifest loader is the lowest layer that reads meshes.
"""

from __future__ import annotations

from functools import lru_cache
from pathlib import Path
from typing import Any


def read_mesh(path: Path | str) -> Any:
    """What trimesh reads from ``path`` as one mesh (cached while the file is unchanged),
    checked for nothing: errors of trimesh's loaders, and of a missing file, propagate."""
    path = Path(path)
    return _read_mesh(str(path.resolve()), path.stat().st_mtime_ns)


def load_mesh(path: Path | str) -> Any:
    """A trimesh mesh read from ``path`` (cached while the file is unchanged); ValueError
    when it has no triangles."""
    mesh = read_mesh(path)
    if getattr(mesh, "is_empty", True) or len(mesh.faces) == 0:
        raise ValueError(f"mesh '{Path(path).resolve()}' has no triangles")
    return mesh


def workspace_mesh(workspace) -> Any:
    """A `MeshWorkspace`'s walls: the mesh its manifest loaded, else read from its file."""
    loaded = workspace.loaded
    return loaded if loaded not in (None, False) else load_mesh(workspace.mesh)


@lru_cache(maxsize=64)
def _read_mesh(path: str, mtime_ns: int) -> Any:
    import trimesh

    return trimesh.load(path, force="mesh")
