"""`tampddl lsp`: a Language Server Protocol server over standard input and output.

Diagnostics are published when a document opens and, debounced, after the user stops
typing; every open document is re-checked then, since a change to a domain changes its
problems' findings. Hover, definition, completion and symbols use the last Task that
checked for the document, so they keep working while a line is half typed. References,
rename, `?variables` and the manifest's keys are read off the current text (an Index of
every name of the domain, its problems and their manifests, built for each request).
"""

from __future__ import annotations

import asyncio
import logging
from pathlib import Path

from lsprotocol import types as lsp
from lsprotocol.converters import get_converter
from pygls.exceptions import JsonRpcException
from pygls.lsp.server import LanguageServer
from pygls.uris import from_fs_path, to_fs_path

from tampddl import __version__
from tampddl.check.task import Task
from tampddl.codes import Severity
from tampddl.diagnostics import Diagnostic, Span
from tampddl.lsp.analysis import Analysis, analyse, file_group, is_manifest
from tampddl.lsp.navigation import LOOKUPS, Found, Location, completions, find, symbols, word_at
from tampddl.lsp.occurrences import Index, Occurrence, build_index
from tampddl.lsp.rename import RenameRefused, declarations, references, rename, renamable

DEBOUNCE_SECONDS = 0.3
SERVER_CONVERTER = get_converter()  # LSP types to JSON and back, for a diagnostic's `data`
REFUSED = int(lsp.LSPErrorCodes.RequestFailed)  # the error code of a refused rename
DOCS = Path(__file__).resolve().parents[2] / "docs" / "diagnostics.md"
SEVERITIES = {Severity.ERROR: lsp.DiagnosticSeverity.Error,
              Severity.WARNING: lsp.DiagnosticSeverity.Warning,
              Severity.NOTE: lsp.DiagnosticSeverity.Information}
KINDS = {"predicate": lsp.SymbolKind.Boolean, "function": lsp.SymbolKind.Function,
         "action": lsp.SymbolKind.Method, "type": lsp.SymbolKind.Class,
         "object": lsp.SymbolKind.Constant, "parameter": lsp.SymbolKind.Variable}
COMPLETION_KINDS = {"predicate": lsp.CompletionItemKind.Interface,
                    "function": lsp.CompletionItemKind.Function,
                    "type": lsp.CompletionItemKind.Class,
                    "object": lsp.CompletionItemKind.Constant,
                    "parameter": lsp.CompletionItemKind.Variable}


class TampddlServer(LanguageServer):
    def __init__(self) -> None:
        super().__init__("tampddl", __version__)
        self.tasks: dict[str, Task] = {}  # uri -> last Task that checked
        self.domain_setting: Path | None = None
        self.pending: asyncio.TimerHandle | None = None

    def buffers(self) -> dict[Path, str]:
        return {Path(to_fs_path(uri)).resolve(): doc.source
                for uri, doc in self.workspace.text_documents.items()}

    def check(self, uri: str) -> Analysis:
        analysis = analyse(Path(to_fs_path(uri)), self.buffers(), self.domain_setting)
        if analysis.task is not None:
            self.tasks[uri] = analysis.task
        self.text_document_publish_diagnostics(lsp.PublishDiagnosticsParams(
            uri=uri, diagnostics=[to_lsp(d) for d in analysis.diagnostics]))
        return analysis

    def check_all(self) -> None:
        self.pending = None
        for uri in list(self.workspace.text_documents):
            self.check(uri)

    def check_later(self) -> None:
        if self.pending is not None:
            self.pending.cancel()
        self.pending = asyncio.get_running_loop().call_later(DEBOUNCE_SECONDS, self.check_all)

    def lookup(self, uri: str, position: lsp.Position) -> Found | None:
        """What the name under the cursor declares: a `?variable` or a manifest key from
        the current text, any other name from the last Task that checked."""
        task = self.tasks.get(uri)
        line = self.line(uri, position.line)
        if line is None:
            return None
        path = Path(to_fs_path(uri)).resolve()
        word = word_at(line, position.character)
        if is_manifest(path) or (word and word[0].startswith("?")):
            found = self.lookup_in_index(uri, position, task)
            if found is not None or is_manifest(path):
                return found
        return None if task is None else find(task, line, position.line, position.character)

    def lookup_in_index(self, uri: str, position: lsp.Position, task: Task | None
                        ) -> Found | None:
        index = self.index(uri)
        path = Path(to_fs_path(uri)).resolve()
        declared = [] if index is None else \
            declarations(index, path, position.line, position.character)
        if not declared:
            return None
        place = declared[0]
        symbol = place.symbol
        location = Location(place.file, place.span)
        if symbol.kind == "variable":
            binder = index.binders[symbol]
            return Found("variable", place.text, f"{place.text} - {binder.type}, "
                         f"{binder.description}", location)
        found = LOOKUPS[symbol.kind](task, symbol.name) if task else None
        if found is None:
            return Found(symbol.kind, place.text, f"{symbol.kind} {place.text}", location)
        # from the manifest, the way back is to the PDDL only
        return Found(found.kind, found.name, found.detail, location, None, found.geometry)

    def index(self, uri: str) -> Index | None:
        """Every name of the domain, problems and manifests `uri` belongs to, as they are
        in the editor now."""
        buffers = self.buffers()
        group = file_group(Path(to_fs_path(uri)), buffers, self.domain_setting)
        return None if group is None else build_index(*group, buffers)

    def line(self, uri: str, number: int) -> str | None:
        lines = self.workspace.get_text_document(uri).lines
        return lines[number].rstrip("\r\n") if number < len(lines) else None


server = TampddlServer()


@server.feature(lsp.INITIALIZE)
def initialize(ls: TampddlServer, params: lsp.InitializeParams) -> None:
    options = params.initialization_options or {}
    domain = options.get("domain") if isinstance(options, dict) else None
    if domain:
        root = Path(to_fs_path(params.root_uri)) if params.root_uri else Path.cwd()
        ls.domain_setting = (root / domain).resolve()


@server.feature(lsp.TEXT_DOCUMENT_DID_OPEN)
def did_open(ls: TampddlServer, params: lsp.DidOpenTextDocumentParams) -> None:
    ls.check(params.text_document.uri)


@server.feature(lsp.TEXT_DOCUMENT_DID_CHANGE)
def did_change(ls: TampddlServer, params: lsp.DidChangeTextDocumentParams) -> None:
    ls.check_later()


@server.feature(lsp.TEXT_DOCUMENT_DID_SAVE)
def did_save(ls: TampddlServer, params: lsp.DidSaveTextDocumentParams) -> None:
    ls.check_later()


@server.feature(lsp.TEXT_DOCUMENT_DID_CLOSE)
def did_close(ls: TampddlServer, params: lsp.DidCloseTextDocumentParams) -> None:
    ls.tasks.pop(params.text_document.uri, None)
    ls.text_document_publish_diagnostics(lsp.PublishDiagnosticsParams(
        uri=params.text_document.uri, diagnostics=[]))


@server.feature(lsp.TEXT_DOCUMENT_HOVER)
def hover(ls: TampddlServer, params: lsp.HoverParams) -> lsp.Hover | None:
    found = ls.lookup(params.text_document.uri, params.position)
    if found is None:
        return None
    text = f"```pddl\n{found.detail}\n```"
    if found.geometry:
        text += "\n\n" + found.geometry.replace("\n", "  \n")
    return lsp.Hover(contents=lsp.MarkupContent(kind=lsp.MarkupKind.Markdown, value=text))


@server.feature(lsp.TEXT_DOCUMENT_DEFINITION)
def definition(ls: TampddlServer, params: lsp.DefinitionParams) -> list[lsp.Location]:
    found = ls.lookup(params.text_document.uri, params.position)
    if found is None:
        return []
    places = [p for p in (found.location, found.manifest) if p is not None and p.span]
    return [lsp.Location(uri=from_fs_path(str(p.file)), range=to_range(p.span)) for p in places]


@server.feature(lsp.TEXT_DOCUMENT_REFERENCES)
def find_references(ls: TampddlServer, params: lsp.ReferenceParams) -> list[lsp.Location]:
    index = ls.index(params.text_document.uri)
    if index is None:
        return []
    path, position = Path(to_fs_path(params.text_document.uri)).resolve(), params.position
    return [to_location(o) for o in references(index, path, position.line, position.character,
                                               params.context.include_declaration)]


@server.feature(lsp.TEXT_DOCUMENT_PREPARE_RENAME)
def prepare_rename(ls: TampddlServer, params: lsp.PrepareRenameParams
                   ) -> lsp.PrepareRenamePlaceholder:
    position = params.position
    try:
        index, path, line = rename_input(ls, params.text_document.uri, position)
        occurrence = renamable(index, path, position.line, position.character, line)
    except RenameRefused as refusal:
        raise refused(refusal) from None
    return lsp.PrepareRenamePlaceholder(range=to_range(occurrence.span),
                                        placeholder=occurrence.text)


@server.feature(lsp.TEXT_DOCUMENT_RENAME, lsp.RenameOptions(prepare_provider=True))
def rename_symbol(ls: TampddlServer, params: lsp.RenameParams) -> lsp.WorkspaceEdit:
    position = params.position
    try:
        index, path, line = rename_input(ls, params.text_document.uri, position)
        edits = rename(index, path, position.line, position.character, line, params.new_name)
    except RenameRefused as refusal:
        raise refused(refusal) from None
    return lsp.WorkspaceEdit(changes={
        from_fs_path(str(file)): [lsp.TextEdit(range=to_range(span), new_text=text)
                                  for span, text in places]
        for file, places in edits.items()})


def rename_input(ls: TampddlServer, uri: str, position: lsp.Position
                 ) -> tuple[Index, Path, str]:
    """The index, the document's path and the cursor's line, for a rename."""
    index, line = ls.index(uri), ls.line(uri, position.line)
    if index is None or line is None:
        raise RenameRefused("no domain found for this file: nothing to rename")
    return index, Path(to_fs_path(uri)).resolve(), line


def refused(refusal: RenameRefused) -> JsonRpcException:
    """The request's error, whose message the editor shows."""
    return JsonRpcException(str(refusal), code=REFUSED)


@server.feature(lsp.TEXT_DOCUMENT_COMPLETION,
                lsp.CompletionOptions(trigger_characters=["(", "?", "-", " "]))
def completion(ls: TampddlServer, params: lsp.CompletionParams) -> lsp.CompletionList:
    uri, position = params.text_document.uri, params.position
    task, line = ls.tasks.get(uri), ls.line(uri, position.line)
    if task is None or line is None:
        return lsp.CompletionList(is_incomplete=False, items=[])
    items = [lsp.CompletionItem(label=f.name, kind=COMPLETION_KINDS.get(f.kind), detail=f.detail)
             for f in completions(task, line, position.character, position.line)]
    return lsp.CompletionList(is_incomplete=False, items=items)


@server.feature(lsp.TEXT_DOCUMENT_DOCUMENT_SYMBOL)
def document_symbols(ls: TampddlServer, params: lsp.DocumentSymbolParams
                     ) -> list[lsp.DocumentSymbol]:
    uri = params.text_document.uri
    task = ls.tasks.get(uri)
    if task is None:
        return []
    path = Path(to_fs_path(uri)).resolve()
    return [lsp.DocumentSymbol(name=f.name, detail=f.detail, kind=KINDS[f.kind],
                               range=to_range(f.location.span),
                               selection_range=to_range(f.location.span))
            for f in symbols(task, path)]


@server.feature(lsp.TEXT_DOCUMENT_CODE_ACTION,
                lsp.CodeActionOptions(code_action_kinds=[lsp.CodeActionKind.QuickFix]))
def code_actions(ls: TampddlServer, params: lsp.CodeActionParams) -> list[lsp.CodeAction]:
    """"Replace with `visited`" for each suggestion of the diagnostics in the request."""
    uri = params.text_document.uri
    return [action for found in params.context.diagnostics
            for action in quick_fixes(uri, found)]


def quick_fixes(uri: str, found: lsp.Diagnostic) -> list[lsp.CodeAction]:
    """The diagnostic's suggestions as edits, the closest one preferred."""
    data = found.data if isinstance(found.data, dict) else {}
    fixes = []
    for rank, suggestion in enumerate(data.get("suggestions") or ()):
        replacement = suggestion.get("replacement")
        place = suggestion.get("range")
        if not isinstance(replacement, str) or not isinstance(place, dict):
            continue  # not ours, or changed on the way
        edit = lsp.TextEdit(range=SERVER_CONVERTER.structure(place, lsp.Range),
                            new_text=replacement)
        fixes.append(lsp.CodeAction(title=f"Replace with `{replacement}`",
                                    kind=lsp.CodeActionKind.QuickFix, diagnostics=[found],
                                    is_preferred=rank == 0,
                                    edit=lsp.WorkspaceEdit(changes={uri: [edit]})))
    return fixes


@server.feature(lsp.TEXT_DOCUMENT_FORMATTING)
def formatting(ls: TampddlServer, params: lsp.DocumentFormattingParams) -> list[lsp.TextEdit]:
    """The whole document in `tampddl fmt`'s layout; nothing when it has a syntax error."""
    from tampddl.format.source import format_source

    document = ls.workspace.get_text_document(params.text_document.uri)
    if not document.uri.endswith(".pddl"):
        return []
    formatted, _errors = format_source(document.source, document.path)
    if formatted is None or not formatted.changed:
        return []
    end = lsp.Position(line=len(document.lines), character=0)
    return [lsp.TextEdit(range=lsp.Range(start=lsp.Position(line=0, character=0), end=end),
                         new_text=formatted.text)]


def to_location(occurrence: Occurrence) -> lsp.Location:
    return lsp.Location(uri=from_fs_path(str(occurrence.file)), range=to_range(occurrence.span))


def to_range(span: Span | None) -> lsp.Range:
    """Our 1-based, end-exclusive spans as LSP's 0-based ranges; a whole-file finding at the
    start. Columns count characters; LSP counts UTF-16 units, which differ only for
    characters outside the Basic Multilingual Plane."""
    if span is None:
        return lsp.Range(start=lsp.Position(line=0, character=0),
                         end=lsp.Position(line=0, character=0))
    return lsp.Range(start=lsp.Position(line=span.line - 1, character=span.column - 1),
                     end=lsp.Position(line=span.end_line - 1, character=span.end_column - 1))


def to_lsp(diagnostic: Diagnostic) -> lsp.Diagnostic:
    link = None
    if diagnostic.code and DOCS.is_file():
        link = lsp.CodeDescription(href=f"{DOCS.as_uri()}#{diagnostic.code.lower()}")
    notes = [note.message for note in diagnostic.notes]
    return lsp.Diagnostic(range=to_range(diagnostic.span),
                          message="\n".join([diagnostic.message, *notes]),
                          severity=SEVERITIES[diagnostic.severity],
                          code=diagnostic.code or None, code_description=link,
                          source="tampddl", data=suggestion_data(diagnostic))


def suggestion_data(diagnostic: Diagnostic) -> dict | None:
    """The diagnostic's suggestions, carried in its `data`: the client hands the
    diagnostic back with a code action request, so the quick fix needs no state here."""
    if not diagnostic.suggestions:
        return None
    return {"suggestions": [{"replacement": s.replacement,
                             "range": SERVER_CONVERTER.unstructure(to_range(s.span))}
                            for s in diagnostic.suggestions]}


class QuietRefusals(logging.Filter):
    """A refused rename is an answer to the user, not a failure of the server: keep its
    traceback out of the log the editor shows."""

    def filter(self, record: logging.LogRecord) -> bool:
        error = record.exc_info[1] if record.exc_info else None
        return not (isinstance(error, JsonRpcException) and error.code == REFUSED)


def serve() -> int:
    logging.getLogger("pygls.protocol.json_rpc").addFilter(QuietRefusals())
    server.start_io()
    return 0
