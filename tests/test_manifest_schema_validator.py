"""The manifest's own schema validator against jsonschema, the reference (a test dependency).

Both run over every shipped manifest and hundreds of broken ones: the same errors in the
same order (keyword, place, message, `anyOf` alternatives), and the same M002 diagnostics.
"""

from __future__ import annotations

import copy
import random
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import pytest
from jsonschema import Draft202012Validator
from test_manifest import DESIGN_MANIFEST

from tampddl.diagnostics import DiagnosticSink
from tampddl.manifest import loader
from tampddl.manifest.loader import check_schema, manifest_schema
from tampddl.manifest.schema_validator import SchemaError, SchemaValidator
from tampddl.manifest.yaml_nodes import YamlDocument, parse_yaml

ROOT = Path(__file__).resolve().parents[1]
SHIPPED = sorted((ROOT / "examples").glob("**/*.yaml"))  # the *.map.yaml are not manifests:
# they are wrong manifests, compared as well

# Forms the examples do not show: a mesh workspace, an inline ROS map, every motion model.
MORE_MANIFESTS = {
    "mesh": """\
version: 1
workspace: {mesh: room.stl, bounds: [[0, 0, 0], [4, 4, 3]]}
objects:
  drone: {mesh: drone.stl, motion: {model: se3}}
configurations:
  a: [1, 1, 1, 0, 0, 0, 1]
""",
    "inline": """\
version: 1
workspace:
  image: m.png
  resolution: 0.05
  origin: [0, 0, 0]
  negate: 0
  occupied_thresh: 0.65
  free_thresh: 0.196
  mode: trinary
types:
  robot: {footprint: [[0, 0], [1, 0], [0, 1]], motion: {model: dubins, turning_radius: 1}}
  box: {footprint: [[0, 0], [1, 0], [1, 1]], motion: {model: se2}}
configurations:
  s: [0, 0, 0]
""",
}

# Values put in place of a node: wrong types, empty and short forms, bad enums.
REPLACEMENTS: list[Any] = [
    None, "", "x", "hovercraft", "dubins", "se3", 0, -1, 1, 2.5, 1e400, True, False,
    [], [1], [1, 2], [1, 2, 3], [[1, 2]], ["a", "b", "c"], {}, {"bogus": 1}, {"model": "se2"},
    {"footprint": [[0, 0], [1, 0], [0, 1]], "mesh": "m.stl"},
]


def documents() -> list[tuple[str, YamlDocument]]:
    texts = {path.relative_to(ROOT).as_posix(): path.read_text("utf-8") for path in SHIPPED}
    texts |= {"design": DESIGN_MANIFEST, **MORE_MANIFESTS}
    parsed = [(name, parse_yaml(text, name, DiagnosticSink())) for name, text in texts.items()]
    assert all(document is not None for _, document in parsed)
    return parsed  # type: ignore[return-value]


def paths(value: Any, path: tuple = ()) -> Iterator[tuple]:
    """Every node's path, the root's included."""
    yield path
    if isinstance(value, dict):
        for key, item in value.items():
            yield from paths(item, path + (key,))
    elif isinstance(value, list):
        for index, item in enumerate(value):
            yield from paths(item, path + (index,))


Change = Callable[[Any, Any], Any]  # given the parent node and the key or index


def changed(value: Any, path: tuple, change: Change) -> Any:
    """A deep copy of `value` with `change` made to the node at `path`."""
    if not path:
        return change(None, None)
    value = copy.deepcopy(value)
    parent = node_at(value, path[:-1])
    change(parent, path[-1])
    return value


def node_at(value: Any, path: tuple) -> Any:
    for part in path:
        value = value[part]
    return value


def changes(value: Any) -> Iterator[tuple[tuple, Change]]:
    """Each node replaced, dropped, given an extra key, shortened or lengthened."""
    for path in paths(value):
        for replacement in REPLACEMENTS:
            yield path, lambda p, last, r=replacement: r if p is None else p.__setitem__(last, r)
        node = node_at(value, path)
        if path and isinstance(path[-1], str):
            yield path, lambda p, last: p.pop(last)
        if path and isinstance(node, dict):
            yield path, lambda p, last: p[last].__setitem__("extra_key", 1)
        if path and isinstance(node, list) and node:
            yield path, lambda p, last: p[last].pop()
            yield path, lambda p, last: p[last].append(p[last][0])


def broken_manifests(count: int, seed: int) -> list[tuple[YamlDocument, Any]]:
    """`count` of all the changes to the manifests, drawn at random, each applied."""
    every = [(document, path, change) for _, document in documents()
             for path, change in changes(document.value)]
    drawn = random.Random(seed).sample(every, count)
    return [(document, changed(document.value, path, change)) for document, path, change in drawn]


def summary(error: Any) -> tuple:
    """What the loader reads of an error, its alternatives' too."""
    return (error.validator, list(error.absolute_path), error.message,
            list(error.schema_path), [summary(e) for e in error.context])


OURS, REFERENCE = SchemaValidator(manifest_schema()), Draft202012Validator(manifest_schema())


def compare(instance: Any) -> int:
    ours = [summary(e) for e in OURS.iter_errors(instance)]
    reference = [summary(e) for e in REFERENCE.iter_errors(instance)]
    assert ours == reference, instance
    return len(ours)


@pytest.mark.parametrize("name, document", documents(), ids=lambda x: x if isinstance(x, str) else "")
def test_same_errors_as_jsonschema_on_the_shipped_manifests(name, document):
    compare(document.value)


def test_same_errors_as_jsonschema_on_broken_manifests():
    errors = [compare(instance) for _, instance in broken_manifests(800, seed=0)]
    assert sum(1 for count in errors if count) >= 600  # most changes break the manifest


def test_same_m002_diagnostics_as_with_jsonschema(monkeypatch):
    for document, instance in broken_manifests(300, seed=1):
        broken = YamlDocument(document.file, instance, document.spans, document.key_spans)
        ours, reference = DiagnosticSink(), DiagnosticSink()
        check_schema(broken, ours)
        with monkeypatch.context() as patch:
            patch.setattr(loader, "_validator", lambda: REFERENCE)
            check_schema(broken, reference)
        assert ours.items == reference.items


def test_the_shipped_schema_uses_only_supported_keywords():
    SchemaValidator(manifest_schema())  # raises SchemaError otherwise


@pytest.mark.parametrize("edit", [
    lambda s: s["$defs"]["file"].__setitem__("pattern", "^[a-z]"),
    lambda s: s["$defs"]["motion"]["properties"]["model"].__setitem__("oneOf", [{}]),
    lambda s: s["properties"]["types"].__setitem__("patternProperties", {"^a": {}}),
    lambda s: s["$defs"]["pose"].__setitem__("prefixItems", [{"type": "number"}]),
    lambda s: s["$defs"]["pose"].__setitem__("items", False),
    lambda s: s["$defs"]["rosMode"].__setitem__("type", "text"),
    lambda s: s["properties"]["workspace"]["properties"].__setitem__("map", {"$ref": "other.json"}),
    lambda s: s["$defs"]["geometry"]["not"].__setitem__("maximum", 3),
], ids=["pattern", "oneOf", "patternProperties", "prefixItems", "items-false", "unknown-type",
        "external-ref", "nested-in-not"])
def test_a_schema_keyword_it_does_not_implement_is_refused(edit):
    schema = copy.deepcopy(manifest_schema())
    edit(schema)
    with pytest.raises(SchemaError):
        SchemaValidator(schema)
