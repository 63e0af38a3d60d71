"""Every place a name occurs in a domain, its problems and their manifests, and what it names.

Read off the ASTs, where every name keeps its span (the Task keeps one span per term, none
for the types written in a typed list), so that references and rename see each occurrence.
A name is resolved as the checker resolves it: by its position (an atom's head is a
predicate, a term's head a function, a typed list's `- t` a type), a `?variable` to the
innermost binder around it (an action's parameters, a `forall`/`exists`, a predicate's
signature), a bare name to a problem's object, else a domain constant, else a 0-ary
function. A manifest's keys under `configurations:` and `objects:` name objects of the
problems that point to it, those under `types:` types; a region's `type`, `for` and
`predicate` name a type, a movable (object or type) and a predicate.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass, field, fields, is_dataclass
from pathlib import Path

from tampddl.diagnostics import DiagnosticSink, Span
from tampddl.manifest.yaml_nodes import parse_yaml
from tampddl.sources import buffered_text, editor_buffers, read_input_text
from tampddl.syntax import ast
from tampddl.syntax.descent import collection_paused
from tampddl.syntax.parser import parse_file

# Built-in types: declared by no file, so never renamed.
BUILTIN_TYPES = frozenset({"object", "movable", "configuration", "number"})
OBJECT_SECTIONS = ("configurations", "objects")  # manifest keys that name objects


@dataclass(frozen=True)
class Symbol:
    """What a name stands for. `scope` tells apart equal names: () for a domain-wide name,
    (file, problem) for a problem's object, (file, binder line, column) for a variable."""

    kind: str  # predicate | function | action | type | object | variable
    name: str  # lower-cased, as PDDL compares names
    scope: tuple = ()


@dataclass(frozen=True)
class Occurrence:
    symbol: Symbol
    file: Path
    span: Span
    text: str  # as written
    declaration: bool = False


@dataclass(frozen=True)
class Binder:
    """Where a variable is bound: for hover, and for rename to stay inside its scope."""

    description: str  # `a parameter of action move`, `bound by forall`...
    type: str  # as PDDL writes it: `t` or `(either a b)`
    file: Path
    region: Span  # the binding form: the variable's scope
    visible: frozenset[str]  # the variables in scope where it is bound, its own list's too


@dataclass
class Index:
    occurrences: list[Occurrence] = field(default_factory=list)
    binders: dict[Symbol, Binder] = field(default_factory=dict)
    # files read in part or not at all: the code of their first error (S, U or X)
    unparsed: dict[Path, str] = field(default_factory=dict)
    manifest_keys: dict[Path, dict[str, set[str]]] = field(default_factory=dict)

    def at(self, file: Path, line: int, character: int) -> list[Occurrence]:
        """The occurrences covering the 0-based (`line`, `character`) of `file`."""
        line, column = line + 1, character + 1
        return [o for o in self.occurrences if o.file == file
                and o.span.line <= line <= o.span.end_line
                and (o.span.line < line or o.span.column <= column)
                and (o.span.end_line > line or column <= o.span.end_column)]

    def of(self, symbols: Iterable[Symbol]) -> list[Occurrence]:
        """Each place of `symbols`, in file order, each place once."""
        wanted = set(symbols)
        found = {(o.file, o.span): o for o in self.occurrences if o.symbol in wanted}
        return sorted(found.values(), key=lambda o: (str(o.file), o.span.line, o.span.column))

    def declared(self, kind: str, scopes: Iterable[tuple] | None = None) -> set[str]:
        """Names of `kind` declared (in any of `scopes`, when given)."""
        allowed = None if scopes is None else set(scopes)
        return {o.symbol.name for o in self.occurrences
                if o.declaration and o.symbol.kind == kind
                and (allowed is None or o.symbol.scope in allowed)}


def build_index(domain: Path, problems: Iterable[Path], buffers: dict[Path, str]) -> Index:
    """Parse the domain, its problems and their manifests (open buffers first) and index
    every name in them."""
    index = Index()
    with editor_buffers(buffers), collection_paused():
        domains, embedded = parsed(domain, index)
        if not domains:
            return index
        indexer = Indexer(index, domains[0])
        indexer.domain()
        files = [p for p in dict.fromkeys(Path(p).resolve() for p in problems) if p != domain]
        for problem in embedded + [d for f in files for d in parsed(f, index)[1]]:
            indexer.problem(problem)
    return index


def parsed(path: Path, index: Index) -> tuple[list[ast.Domain], list[ast.Problem]]:
    sink = DiagnosticSink()
    definitions = parse_file(path, sink)
    errors = [d.code for d in sink.items if d.is_error]
    if errors:
        index.unparsed[path] = errors[0]
    return ([d for d in definitions if isinstance(d, ast.Domain)],
            [d for d in definitions if isinstance(d, ast.Problem)])


def type_text(ref: ast.TypeRef | None) -> str:
    if ref is None:
        return "object"
    names = " ".join(n.text for n in ref.names)
    return f"(either {names})" if ref.either else names


Env = dict[str, Symbol]


class Indexer:
    """Walks the ASTs, adding an Occurrence for each name it meets."""

    def __init__(self, index: Index, domain: ast.Domain) -> None:
        self.index = index
        self.ast = domain
        self.file = Path(domain.file).resolve()
        self.constants = {c.name.key for c in domain.constants}
        self.functions = {f.name.key for f in domain.functions}
        predicates = {p.name.key for p in domain.predicates}
        self.path_is_predicate = "path" in predicates  # else `path` is the motion constraint
        self.objects: set[str] = set()
        self.object_scope: tuple = ()
        self.symbols: dict[tuple, Symbol] = {}  # one Symbol per name: a large problem has many uses

    def symbol(self, kind: str, name: str, scope: tuple = ()) -> Symbol:
        key = (kind, name, scope)
        found = self.symbols.get(key)
        if found is None:
            found = self.symbols[key] = Symbol(kind, name, scope)
        return found

    def add(self, kind: str, name: ast.Name, scope: tuple = (), declaration: bool = False
            ) -> Symbol:
        symbol = self.symbol(kind, name.key, scope)
        self.index.occurrences.append(Occurrence(symbol, self.file, name.span, name.text,
                                                 declaration))
        return symbol

    # ------------------------------------------------------------ declarations

    def domain(self) -> None:
        d = self.ast
        for item in d.types:
            self.add("type", item.name, declaration=True)
        self.type_refs(d.types)
        for item in d.constants:
            self.add("object", item.name, declaration=True)
        self.type_refs(d.constants)
        for signature in d.predicates:
            self.signature("predicate", signature)
        for signature in d.functions:
            self.signature("function", signature)
        for action in d.actions:
            self.action(action)
        for derived in d.derived:
            env = self.signature("predicate", derived.head, derived.span, "derived predicate")
            self.walk(derived.body, env)

    def action(self, action) -> None:
        """An action, or any form with a name and parameters (a durative action): its
        parameters are bound over every section of it."""
        self.add("action", action.name, declaration=True)
        env = self.bind(action.parameters, action.span, {},
                        f"a parameter of action `{action.name.text}`")
        for part in fields(action):
            if part.name not in ("name", "parameters", "span", "sections"):
                self.walk(getattr(action, part.name), env)

    def signature(self, kind: str, signature: ast.Signature, region: Span | None = None,
                  what: str | None = None) -> Env:
        self.add(kind, signature.name, declaration=True)
        self.type_ref(signature.type)
        return self.bind(signature.parameters, region or signature.span, {},
                         f"a parameter of {what or kind} `{signature.name.text}`")

    def problem(self, problem: ast.Problem) -> None:
        self.file = Path(problem.file).resolve()
        self.object_scope = (str(self.file), problem.name.key)
        self.objects = {o.name.key for o in problem.objects}
        for item in problem.objects:
            self.add("object", item.name, self.object_scope, declaration=True)
        self.type_refs(problem.objects)
        for element in problem.init:
            self.walk(element, {})
        self.walk(problem.goal, {})
        self.walk(problem.metric, {})
        if problem.map is not None:
            self.manifest((self.file.parent / problem.map.path).resolve())

    def type_ref(self, ref: ast.TypeRef | None) -> None:
        for name in ref.names if ref else ():
            self.add("type", name)

    def type_refs(self, typed: tuple[ast.Typed, ...]) -> None:
        """The types of a typed list: `a b - t` holds one `t`, shared by `a` and `b`."""
        for ref in {item.type.span: item.type for item in typed if item.type}.values():
            self.type_ref(ref)

    def bind(self, variables: tuple[ast.Typed, ...], region: Span, env: Env, what: str
             ) -> Env:
        """Declare `variables`, bound over `region`; the scope inside it."""
        visible = frozenset(env) | {v.name.key for v in variables}
        inner = dict(env)
        for item in variables:
            scope = (str(self.file), region.line, region.column)
            symbol = self.add("variable", item.name, scope, declaration=True)
            self.index.binders[symbol] = Binder(what, type_text(item.type), self.file, region,
                                                visible)
            inner[item.name.key] = symbol
        self.type_refs(variables)
        return inner

    # ------------------------------------------------------------ bodies

    def walk(self, node, env: Env) -> None:
        """Index the names in a formula, effect, term or expression."""
        if node is None or isinstance(node, (ast.Number, str, int, float, bool, Span)):
            return
        if isinstance(node, ast.Variable):
            self.variable(node.name, env)
        elif isinstance(node, ast.Constant):
            self.bare_name(node.name)
        elif isinstance(node, ast.FunctionTerm):
            self.add("function", node.name)
            self.walk(node.args, env)
        elif isinstance(node, ast.Atom):
            self.head(node.predicate)
            self.walk(node.args, env)
        elif isinstance(node, ast.PathAtom):
            self.head(node.head)
            self.walk(node.args, env)
            self.walk(node.carried, env)
            self.walk(node.obstacles, env)
        elif isinstance(node, (ast.Quantified, ast.ForallEffect, ast.Obstacle)):
            kind = getattr(node, "kind", "forall")
            inner = self.bind(node.variables, node.span, env, f"bound by `{kind}`")
            for part in (getattr(node, name) for name in ("body", "movable", "configuration",
                                                          "conditions")
                         if hasattr(node, name)):
                self.walk(part, inner)
        elif isinstance(node, tuple):
            for part in node:
                self.walk(part, env)
        elif is_dataclass(node):  # and, or, not, effects, init, metric; forms added later
            for part in fields(node):
                if part.name != "span":
                    self.walk(getattr(node, part.name), env)

    def variable(self, name: ast.Name, env: Env) -> None:
        symbol = env.get(name.key) or self.symbol("variable", name.key,
                                                  ("unbound", str(self.file)))
        self.index.occurrences.append(Occurrence(symbol, self.file, name.span, name.text))

    def head(self, name: ast.Name) -> None:
        if name.key != "path" or self.path_is_predicate:
            self.add("predicate", name)

    def bare_name(self, name: ast.Name) -> None:
        """An object of the problem, a domain constant, or a 0-ary function without
        brackets (`(- 20 recharges)`), in the order the checker tries them."""
        if name.key in self.objects:
            self.add("object", name, self.object_scope)
        elif name.key in self.constants:
            self.add("object", name)
        elif name.key in self.functions:
            self.add("function", name)
        else:
            self.add("object", name, self.object_scope)

    # ------------------------------------------------------------ manifest

    def manifest(self, path: Path) -> None:
        """The manifest's keys that name this problem's objects and the domain's types."""
        text = buffered_text(path)
        if text is None:
            try:
                text = read_input_text(path)
            except (OSError, UnicodeDecodeError):
                return
        document = parse_yaml(text, str(path), DiagnosticSink())
        if document is None or not isinstance(document.value, dict):
            return
        keys = self.index.manifest_keys.setdefault(path, {})
        for section in ("types", *OBJECT_SECTIONS):
            entries = document.value.get(section)
            for key in entries if isinstance(entries, dict) else ():
                if not isinstance(key, str):
                    continue
                keys.setdefault(section, set()).add(key)
                span = document.key_spans.get((section, key))
                if span is not None:
                    self.manifest_key(path, section, key, unquoted(span, key))
        regions = document.value.get("regions")
        for region, entry in regions.items() if isinstance(regions, dict) else ():
            for field_name, value in entry.items() if isinstance(entry, dict) else ():
                span = document.spans.get(("regions", region, field_name))
                if isinstance(value, str) and span is not None:
                    self.region_value(path, field_name, value, unquoted(span, value))

    def region_value(self, path: Path, field_name: str, value: str, span: Span) -> None:
        """A region's `type` names a type, its `predicate` a predicate, its `for` an object
        of the problem or else a type."""
        name = value.lower()
        if field_name == "predicate":
            symbol = self.symbol("predicate", name)
        elif field_name == "for" and (name in self.objects or name in self.constants):
            self.manifest_key(path, "objects", value, span)
            return
        elif field_name in ("type", "for"):
            symbol = self.symbol("type", name)
        else:
            return
        self.index.occurrences.append(Occurrence(symbol, path, span, value))

    def manifest_key(self, path: Path, section: str, key: str, span: Span) -> None:
        name = key.lower()
        if section == "types":
            symbol = self.symbol("type", name)
        else:
            constant = name in self.constants and name not in self.objects
            symbol = self.symbol("object", name, () if constant else self.object_scope)
        self.index.occurrences.append(Occurrence(symbol, path, span, key))


def unquoted(span: Span, key: str) -> Span:
    """The span of a key's name without the quotes of `"s":`."""
    if span.line == span.end_line and span.end_column - span.column == len(key) + 2:
        return Span(span.line, span.column + 1, span.end_line, span.end_column - 1)
    return span
