"""Safe YAML reading that remembers where every value and every mapping key came from.

PyYAML's ``yaml.safe_load`` throws positions away, and silently keeps the last of two
duplicate keys. We compose the node graph with a ``SafeLoader`` (never an unsafe loader),
then build plain Python values ourselves so we can record a ``Span`` per node path and
report duplicate keys.

A *path* is a tuple of mapping keys (str) and sequence indices (int) from the document
root, like a JSON pointer: ``("objects", "r1", "footprint", 2)``. The root is ``()``.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Union

import yaml
from yaml.nodes import MappingNode, Node, ScalarNode, SequenceNode

from tampddl.diagnostics import DiagnosticSink, Note, Span
from tampddl.sources import (MISSING, InputRefused, buffered_text, read_input_bytes,
                             unreadable)

NodePath = tuple[Union[str, int], ...]

_MAP_TAG = "tag:yaml.org,2002:map"
_SEQ_TAG = "tag:yaml.org,2002:seq"
_MERGE_TAG = "tag:yaml.org,2002:merge"

# Alias expansion can make a tiny file enormous ("billion laughs"); we copy a value per
# path to keep per-path spans, so cap the number of nodes we are willing to build.
MAX_NODES = 200_000


class _Loader(yaml.SafeLoader):
    """SafeLoader that also reads YAML 1.2 floats such as ``5e-2`` or ``1.0e5``.

    PyYAML follows YAML 1.1, where those are strings; ROS (yaml-cpp) reads them as
    numbers, and a map YAML with ``resolution: 5e-2`` must not fail here.
    """


_Loader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(
        r"""^(?:[-+]?[0-9][0-9_]*(?:\.[0-9_]*)?[eE][-+]?[0-9]+
            |[-+]?\.[0-9_]+(?:[eE][-+]?[0-9]+)?)$""",
        re.X,
    ),
    list("-+0123456789."),
)


@dataclass
class YamlDocument:
    """A YAML document as plain Python values plus the source span of each node."""

    file: str
    value: Any
    spans: dict[NodePath, Span] = field(default_factory=dict)
    key_spans: dict[NodePath, Span] = field(default_factory=dict)
    """Span of the mapping key that introduces the value at a path (the path includes the key)."""

    def span_of(self, path: NodePath) -> Span | None:
        """The span of the node at ``path``, else of its nearest ancestor that has one."""
        return nearest_span(self.spans, path)

    def key_span_of(self, path: NodePath) -> Span | None:
        """The span of the key introducing ``path``, else the best node span."""
        return self.key_spans.get(tuple(path)) or self.span_of(path)


def nearest_span(spans: dict[NodePath, Span], path: NodePath) -> Span | None:
    path = tuple(path)
    while True:
        if path in spans:
            return spans[path]
        if not path:
            return None
        path = path[:-1]


def span_of_node(node: Node) -> Span:
    """PyYAML marks are 0-based; Span is 1-based with an exclusive end."""
    start, end = node.start_mark, node.end_mark
    return Span(start.line + 1, start.column + 1, end.line + 1, end.column + 1)


def format_path(path: NodePath) -> str:
    """``("objects", "r1", "footprint", 2)`` -> ``objects.r1.footprint[2]``."""
    text = ""
    for part in path:
        text += f"[{part}]" if isinstance(part, int) else (f".{part}" if text else str(part))
    return text or "the top level"


def where_in(path: NodePath) -> str:
    """``in objects.r1``, or ``at the top level`` for the root, to end a message."""
    return f"in {format_path(path)}" if path else "at the top level"


def read_yaml_file(
    path: Path,
    sink: DiagnosticSink,
    referenced_from: tuple[str, Span | None] | None = None,
    what: str = "file",
) -> YamlDocument | None:
    """Read and compose ``path``; reports M003 (missing), X001 (not a regular file, or
    unreadable), X003 (too large) or M001.

    A missing file is reported at ``referenced_from`` (file, span) when given, so the
    user sees the line that names it.
    """
    where_file, where_span = referenced_from or (str(path), None)
    buffered = buffered_text(path)  # an editor's unsaved text (tampddl lsp)
    if buffered is not None:
        return parse_yaml(buffered, str(path), sink)
    try:
        data = read_input_bytes(path)
    except (*MISSING, InputRefused) as error:
        sink.add(where_file, where_span, *unreadable(error, what, path))
        return None
    except OSError as error:
        sink.add(where_file, where_span, "X001", f"cannot read {what} '{path}': {error.strerror}")
        return None
    text = _decode(data, str(path), sink)
    return None if text is None else parse_yaml(text, str(path), sink)


def _decode(data: bytes, file: str, sink: DiagnosticSink) -> str | None:
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError as error:
        before = data[: error.start]
        line = before.count(b"\n") + 1
        column = len(before) - (before.rfind(b"\n") + 1) + 1
        sink.add(file, Span.point(line, column), "M001", "file is not valid UTF-8 text")
        return None


def parse_yaml(text: str, file: str, sink: DiagnosticSink) -> YamlDocument | None:
    """Compose one YAML document safely; None (after an M001) when it cannot be read."""
    loader: _Loader | None = None
    try:
        loader = _Loader(text)  # the reader rejects non-printable characters right here
        root = loader.get_single_node()
        document = YamlDocument(file, None)
        if root is not None:
            document.value = _Builder(loader, document, sink).build(root, ())
        return document
    except yaml.MarkedYAMLError as error:
        _report_marked_error(error, file, sink)
    except yaml.reader.ReaderError as error:
        _report_reader_error(error, text, file, sink)
    except _TooLarge as error:
        sink.add(file, error.span, "M001", "document too large after expanding aliases")
    except RecursionError:
        # the reader stopped where the nesting got too deep: point there
        where = Span.point(loader.line + 1, loader.column + 1) if loader is not None else None
        sink.add(file, where, "M001", "YAML nesting too deep")
    finally:
        if loader is not None:
            loader.dispose()
    return None


def _report_marked_error(error: yaml.MarkedYAMLError, file: str, sink: DiagnosticSink) -> None:
    mark = error.problem_mark or error.context_mark
    span = Span.point(mark.line + 1, mark.column + 1) if mark else None
    message = error.problem or error.context or "YAML syntax error"
    notes: tuple[Note, ...] = ()
    if error.context and error.problem and error.context_mark is not None:
        context_span = Span.point(error.context_mark.line + 1, error.context_mark.column + 1)
        notes = (Note(error.context, file, context_span),)
    sink.add(file, span, "M001", message, notes=notes)


def _report_reader_error(
    error: yaml.reader.ReaderError, text: str, file: str, sink: DiagnosticSink
) -> None:
    before = text[: error.position]
    line = before.count("\n") + 1
    column = len(before) - (before.rfind("\n") + 1) + 1
    character = error.character if isinstance(error.character, str) else chr(error.character)
    sink.add(file, Span.point(line, column), "M001", f"unacceptable character {character!r}")


class _TooLarge(Exception):
    def __init__(self, span: Span) -> None:
        self.span = span


class _Builder:
    """Turns a composed node graph into plain values, recording spans as it goes."""

    def __init__(self, loader: _Loader, document: YamlDocument, sink: DiagnosticSink) -> None:
        self.loader = loader
        self.document = document
        self.sink = sink
        self.count = 0
        self.active: set[int] = set()  # node ids on the current branch, to stop alias cycles

    def build(self, node: Node, path: NodePath) -> Any:
        self.count += 1
        if self.count > MAX_NODES:
            raise _TooLarge(span_of_node(node))
        self.document.spans[path] = span_of_node(node)
        if id(node) in self.active:
            self._error(node, "recursive alias is not supported")
            return None
        self.active.add(id(node))
        try:
            return self._build_node(node, path)
        finally:
            self.active.discard(id(node))

    def _build_node(self, node: Node, path: NodePath) -> Any:
        if isinstance(node, ScalarNode):
            return self._scalar(node)
        if node.tag not in (_MAP_TAG, _SEQ_TAG):
            self._error(node, f"unsupported YAML tag '{node.tag}'")
            return None
        if isinstance(node, SequenceNode):
            return [self.build(item, path + (i,)) for i, item in enumerate(node.value)]
        return self._mapping(node, path)

    def _scalar(self, node: ScalarNode) -> Any:
        try:
            return self.loader.construct_object(node, deep=True)
        except yaml.constructor.ConstructorError as error:
            self._error(node, error.problem or "cannot read this scalar")
            return None

    def _mapping(self, node: MappingNode, path: NodePath) -> dict[str, Any]:
        result: dict[str, Any] = {}
        merged: list[Node] = []
        for key_node, value_node in node.value:
            if key_node.tag == _MERGE_TAG:
                merged.append(value_node)
                continue
            key = self._key(key_node)
            if key is None:
                continue
            if key in result:
                self._duplicate(key, key_node, path)
                continue
            self.document.key_spans[path + (key,)] = span_of_node(key_node)
            result[key] = self.build(value_node, path + (key,))
        for source in merged:
            self._merge(result, source, path)
        return result

    def _key(self, key_node: Node) -> str | None:
        # Keys are names here (objects, types, configurations). Take the source text, so
        # a configuration called `no` or `on` stays a name and not a YAML 1.1 boolean.
        if isinstance(key_node, ScalarNode):
            return str(key_node.value)
        self._error(key_node, "mapping keys must be plain names, not lists or mappings")
        return None

    def _duplicate(self, key: str, key_node: Node, path: NodePath) -> None:
        first = self.document.key_spans.get(path + (key,))
        notes = (Note("first defined here", self.document.file, first),) if first else ()
        self.sink.add(
            self.document.file,
            span_of_node(key_node),
            "M002",
            f"duplicate key '{key}' {where_in(path)}",
            notes=notes,
        )

    def _merge(self, result: dict[str, Any], source: Node, path: NodePath) -> None:
        """YAML ``<<: *anchor`` merge keys: keys written in the mapping itself win."""
        sources = source.value if isinstance(source, SequenceNode) else [source]
        for mapping in sources:
            if not isinstance(mapping, MappingNode):
                self._error(mapping, "a merge key '<<' needs a mapping or a list of mappings")
                continue
            nested = []
            for key_node, value_node in mapping.value:
                if key_node.tag == _MERGE_TAG:
                    nested.append(value_node)
                    continue
                key = self._key(key_node)
                if key is not None and key not in result:
                    self.document.key_spans[path + (key,)] = span_of_node(key_node)
                    result[key] = self.build(value_node, path + (key,))
            for inner in nested:
                self._merge(result, inner, path)

    def _error(self, node: Node, message: str) -> None:
        self.sink.add(self.document.file, span_of_node(node), "M001", message)
