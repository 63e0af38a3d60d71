"""The map manifest: a YAML file giving a problem's geometry (workspace, shapes, poses).

``load_manifest(path, sink)`` reads it with source positions, checks it against
``schemas/manifest.schema.json``, loads the ROS map or mesh workspace, and returns a
``Manifest`` (or None when nothing is usable); every problem is a diagnostic in ``sink``.
"""

from tampddl.manifest.loader import load_manifest, manifest_schema
from tampddl.manifest.model import (
    Geometry,
    Manifest,
    MapWorkspace,
    MeshWorkspace,
    MotionSpec,
)
from tampddl.manifest.rosmap import MapMetadata, OccupancyGrid

__all__ = [
    "Geometry",
    "Manifest",
    "MapMetadata",
    "MapWorkspace",
    "MeshWorkspace",
    "MotionSpec",
    "OccupancyGrid",
    "load_manifest",
    "manifest_schema",
]
