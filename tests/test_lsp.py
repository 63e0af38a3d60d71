"""`tampddl lsp` driven as an editor drives it: `python -m tampddl lsp` in a child process,
JSON-RPC messages with Content-Length framing on its standard input and output.

Open a problem with an error, get the diagnostic at its range, fix it, get an empty list;
hover and definition return the declarations in the PDDL and the entries in the manifest.
The unit tests at the end check the lookups on their own.
"""

from __future__ import annotations

import json
import queue
import subprocess
import sys
import threading
from pathlib import Path

import pytest

from corpus import SKIP_REASON, corpus_pairs, corpus_root
from tampddl.diagnostics import Span
from tampddl.frontend import load
from tampddl.lsp.analysis import analyse
from tampddl.lsp.navigation import completions, find, word_at
from tampddl.lsp.occurrences import Index, build_index
from tampddl.lsp.rename import MEANINGFUL_FUNCTIONS, rename
from tampddl.sources import editor_buffers

TIMEOUT = 60  # seconds for one answer; the first check imports the whole front end


class Client:
    """A minimal LSP client: requests get answers by id, notifications are queued."""

    def __init__(self) -> None:
        self.process = subprocess.Popen([sys.executable, "-m", "tampddl", "lsp"],
                                        stdin=subprocess.PIPE, stdout=subprocess.PIPE)
        self.messages: queue.Queue = queue.Queue()
        self.next_id = 0
        threading.Thread(target=self.read, daemon=True).start()

    def read(self) -> None:
        stream = self.process.stdout
        while True:
            length = None
            while True:
                header = stream.readline()
                if not header:
                    return
                if header in (b"\r\n", b"\n"):
                    break
                name, _, value = header.decode().partition(":")
                if name.lower() == "content-length":
                    length = int(value)
            self.messages.put(json.loads(stream.read(length)))

    def send(self, message: dict) -> None:
        body = json.dumps({"jsonrpc": "2.0", **message}).encode()
        self.process.stdin.write(b"Content-Length: %d\r\n\r\n" % len(body) + body)
        self.process.stdin.flush()

    def notify(self, method: str, params: dict) -> None:
        self.send({"method": method, "params": params})

    def request(self, method: str, params: dict) -> object:
        answer = self.answer(method, params)
        assert "error" not in answer, answer
        return answer["result"]

    def at(self, method: str, uri: str, text: str, marked: str, **more) -> object:
        """A request at the start of the word marked in `text` (see `range_of`)."""
        return self.request(method, {"textDocument": {"uri": uri},
                                     "position": range_of(text, marked)["start"], **more})

    def refusal(self, method: str, params: dict) -> dict:
        """The error a request is answered with (it must be one)."""
        answer = self.answer(method, params)
        assert "error" in answer, answer
        return answer["error"]

    def answer(self, method: str, params: dict) -> dict:
        self.next_id += 1
        self.send({"id": self.next_id, "method": method, "params": params})
        return self.wait(lambda m: m.get("id") == self.next_id and "method" not in m)

    def wait(self, wanted) -> dict:
        while True:
            message = self.messages.get(timeout=TIMEOUT)
            if wanted(message):
                return message

    def diagnostics(self, uri: str) -> list[dict]:
        message = self.wait(lambda m: m.get("method") == "textDocument/publishDiagnostics"
                            and m["params"]["uri"] == uri)
        return message["params"]["diagnostics"]

    def close(self) -> int:
        self.request("shutdown", {})
        self.notify("exit", {})
        return self.process.wait(timeout=TIMEOUT)


@pytest.fixture
def client(workspace):
    started = Client()
    started.request("initialize", {"processId": None, "capabilities": {},
                                   "rootUri": workspace.root.as_uri()})
    started.notify("initialized", {})
    yield started
    if started.process.poll() is None:
        started.process.kill()


def position_of(text: str, needle: str, offset: int = 0) -> dict:
    """The 0-based LSP position of `needle` (its `offset`-th character) in `text`."""
    index = text.index(needle) + offset
    line = text.count("\n", 0, index)
    return {"line": line, "character": index - (text.rfind("\n", 0, index) + 1)}


def range_of(text: str, marked: str) -> dict:
    """The LSP range of the word between « and » in `marked`, a piece of `text`."""
    start = position_of(text, marked.replace("«", "").replace("»", ""), marked.index("«"))
    length = marked.index("»") - marked.index("«") - 1
    return {"start": start, "end": {**start, "character": start["character"] + length}}


def open_document(client: Client, path: Path, text: str, version: int = 1) -> str:
    uri = path.resolve().as_uri()
    client.notify("textDocument/didOpen", {"textDocument": {
        "uri": uri, "languageId": "pddl", "version": version, "text": text}})
    return uri


def test_diagnostic_appears_and_goes_when_fixed(client, workspace) -> None:
    ws = workspace.copy("doors")
    text = ws.read("doors-1.pddl")
    broken = text.replace("(:goal (visited g))", "(:goal (visitd g))")
    uri = open_document(client, ws.path("doors-1.pddl"), broken)
    (found,) = client.diagnostics(uri)
    start = position_of(broken, "visitd")
    assert found["code"] == "N001" and found["severity"] == 1
    assert found["range"] == {"start": start,
                              "end": {**start, "character": start["character"] + 6}}
    assert found["codeDescription"]["href"].endswith("diagnostics.md#n001")
    client.notify("textDocument/didChange", {
        "textDocument": {"uri": uri, "version": 2}, "contentChanges": [{"text": text}]})
    assert client.diagnostics(uri) == []
    assert client.close() == 0


def test_a_misspelled_name_has_a_quick_fix(client, workspace) -> None:
    """`visitd` says "did you mean `visited`?"; the code action for that diagnostic
    replaces the word, and the fixed text checks clean."""
    ws = workspace.copy("doors")
    text = ws.read("doors-1.pddl")
    broken = text.replace("(:goal (visited g))", "(:goal (visitd g))")
    uri = open_document(client, ws.path("doors-1.pddl"), broken)
    (found,) = client.diagnostics(uri)
    assert found["message"].endswith("did you mean `visited`?")
    word = range_of(broken, "(«visitd» g)")
    actions = client.request("textDocument/codeAction", {
        "textDocument": {"uri": uri}, "range": word, "context": {"diagnostics": [found]}})
    (action,) = actions
    assert action["kind"] == "quickfix" and action["isPreferred"] is True
    assert action["title"] == "Replace with `visited`"
    assert action["diagnostics"] == [found]
    (edit,) = action["edit"]["changes"][uri]
    assert edit == {"range": word, "newText": "visited"}
    assert apply(broken, [edit]) == text
    client.notify("textDocument/didChange", {
        "textDocument": {"uri": uri, "version": 2},
        "contentChanges": [{"text": apply(broken, [edit])}]})
    assert client.diagnostics(uri) == []
    clean = client.request("textDocument/codeAction", {
        "textDocument": {"uri": uri}, "range": word, "context": {"diagnostics": []}})
    assert clean == []
    assert client.close() == 0


def test_hover_and_definition_in_the_pddl_and_the_manifest(client, workspace) -> None:
    ws = workspace.copy("doors")
    problem, domain = ws.read("doors-1.pddl"), ws.read("domain.pddl")
    uri = open_document(client, ws.path("doors-1.pddl"), problem)
    assert client.diagnostics(uri) == []
    document = {"uri": uri}

    at_s = position_of(problem, "(pose r1) s)", len("(pose r1) "))
    hover = client.request("textDocument/hover", {"textDocument": document, "position": at_s})
    assert "s - robot-conf" in hover["contents"]["value"]
    assert "coordinates: [3, 26, -1.5708]" in hover["contents"]["value"]
    places = client.request("textDocument/definition",
                            {"textDocument": document, "position": at_s})
    manifest = ws.read("doors-1.yaml")
    assert [p["uri"] for p in places] == [ws.path("doors-1.pddl").resolve().as_uri(),
                                          ws.path("doors-1.yaml").resolve().as_uri()]
    assert places[0]["range"]["start"] == position_of(problem, " s g", 1)
    assert places[1]["range"]["start"] == position_of(manifest, "\n  s:", 3)

    at_r1 = position_of(problem, "(pose r1)", len("(pose "))
    hover = client.request("textDocument/hover", {"textDocument": document, "position": at_r1})
    assert "footprint: [[-1, -0.5]" in hover["contents"]["value"]
    assert "motion: reeds-shepp, turning radius" in hover["contents"]["value"]

    at_pose = position_of(problem, "(pose r1)", 1)
    (place,) = client.request("textDocument/definition",
                              {"textDocument": document, "position": at_pose})
    assert place["uri"] == ws.path("domain.pddl").resolve().as_uri()
    assert place["range"]["start"] == position_of(domain, "(pose ?r - robot)", 1)
    assert client.close() == 0


def test_completion_and_symbols(client, workspace) -> None:
    ws = workspace.copy("doors")
    domain = ws.read("domain.pddl")
    uri = open_document(client, ws.path("domain.pddl"), domain)
    assert client.diagnostics(uri) == []
    document = {"uri": uri}
    symbols = client.request("textDocument/documentSymbol", {"textDocument": document})
    assert {"move", "open", "visited", "pose", "robot"} <= {s["name"] for s in symbols}
    inside = position_of(domain, "(visited ?to)", len("(vis"))
    items = client.request("textDocument/completion",
                           {"textDocument": document, "position": inside})
    assert [i["label"] for i in items["items"]] == ["visited"]
    assert client.close() == 0


def locations(answer: list[dict], ws) -> list[tuple[str, dict]]:
    """(file name, range) of each location of an answer."""
    names = {ws.path(p.name).resolve().as_uri(): p.name for p in ws.root.iterdir()}
    return [(names[place["uri"]], place["range"]) for place in answer]


def test_references_across_domain_problems_and_manifest(client, workspace) -> None:
    ws = workspace.copy("doors")
    problem, manifest, domain = ws.read("doors-1.pddl"), ws.read("doors-1.yaml"), \
        ws.read("domain.pddl")
    uri = open_document(client, ws.path("doors-1.pddl"), problem)
    assert client.diagnostics(uri) == []

    def references(text: str, marked: str, declaration: bool, document: str = uri):
        return locations(client.at("textDocument/references", document, text, marked,
                                   context={"includeDeclaration": declaration}), ws)

    s_declared = ("doors-1.pddl", range_of(problem, " «s» g b0"))
    s_used = [("doors-1.pddl", range_of(problem, "(pose r1) «s»)")),
              ("doors-1.yaml", range_of(manifest, "\n  «s»:"))]
    assert references(problem, "(pose r1) «s»)", True) == [s_declared, *s_used]
    assert references(problem, "(pose r1) «s»)", False) == s_used

    # a type: its declaration, the typed lists of the domain and of each problem, and the
    # `types:` entry of each manifest
    domain_uri = open_document(client, ws.path("domain.pddl"), domain)
    assert client.diagnostics(domain_uri) == []
    door = references(domain, "(forall (?d - «door»)", False, domain_uri)
    uses = [("domain.pddl", range_of(domain, line)) for line in (
        "(door-pose ?d - «door»)", "(open-pose ?d - «door»)", "(button ?d - «door»)",
        "(forall (?d - «door»)", "(?r - robot ?d - «door»)")]
    for name in ("doors-1", "doors-2", "doors-4"):
        text, yaml = ws.read(f"{name}.pddl"), ws.read(f"{name}.yaml")
        uses += [(f"{name}.pddl", range_of(text, " d0" + " d1" * (name != "doors-1")
                                           + " d2 d3" * (name == "doors-4") + " - «door»")),
                 (f"{name}.yaml", range_of(yaml, "\n  «door»:"))]
    assert door == sorted(uses, key=lambda u: (u[0], u[1]["start"]["line"]))
    assert ("domain.pddl", range_of(domain, "(:types robot «door» - movable")) in \
        references(domain, "(forall (?d - «door»)", True, domain_uri)

    # a predicate, from a problem: the domain and every problem
    visited = references(problem, "(:goal («visited» g)", True)
    assert visited[:2] == [("domain.pddl", range_of(domain, "(«visited» ?c")),
                           ("domain.pddl", range_of(domain, "(«visited» ?to)"))]
    assert [name for name, _ in visited[2:]] == ["doors-1.pddl", "doors-2.pddl",
                                                 "doors-4.pddl"]
    # an action parameter: its action only
    assert references(domain, "(= (pose ?r) «?from»)", True, domain_uri) == [
        ("domain.pddl", range_of(domain, "?r - robot «?from» ?to")),
        ("domain.pddl", range_of(domain, "(= (pose ?r) «?from»)")),
        ("domain.pddl", range_of(domain, "(path ?r «?from» ?to"))]
    assert client.close() == 0


def apply(text: str, edits: list[dict]) -> str:
    """`text` with LSP TextEdits applied (last first, so earlier ranges stay right)."""
    lines = text.split("\n")
    for edit in sorted(edits, key=lambda e: (e["range"]["start"]["line"],
                                             e["range"]["start"]["character"]), reverse=True):
        start, end = edit["range"]["start"], edit["range"]["end"]
        assert start["line"] == end["line"]
        line = lines[start["line"]]
        lines[start["line"]] = line[:start["character"]] + edit["newText"] + \
            line[end["character"]:]
    return "\n".join(lines)


def test_rename_across_files_keeps_the_problems_valid(client, workspace) -> None:
    ws = workspace.copy("doors")
    problem, manifest = ws.read("doors-1.pddl"), ws.read("doors-1.yaml")
    uri = open_document(client, ws.path("doors-1.pddl"), problem)
    assert client.diagnostics(uri) == []
    document = {"uri": uri}

    at_s = range_of(problem, "(pose r1) «s»)")
    prepared = client.request("textDocument/prepareRename",
                              {"textDocument": document, "position": at_s["start"]})
    assert prepared == {"range": at_s, "placeholder": "s"}
    edit = client.request("textDocument/rename", {"textDocument": document,
                                                  "position": at_s["start"],
                                                  "newName": "start"})
    changes = {ws.path(n).resolve().as_uri(): n for n in ("doors-1.pddl", "doors-1.yaml")}
    assert set(edit["changes"]) == set(changes)
    renamed = {name: apply(ws.read(name), edit["changes"][u]) for u, name in changes.items()}
    assert renamed["doors-1.yaml"] == manifest.replace("\n  s:", "\n  start:")
    assert renamed["doors-1.pddl"] == problem.replace(" s g", " start g").replace(
        "(pose r1) s)", "(pose r1) start)")
    buffers = {ws.path(name).resolve(): text for name, text in renamed.items()}
    assert analyse(ws.path("doors-1.pddl"), buffers).diagnostics == []

    # a predicate: the domain and each of its problems; each still checks clean
    at_visited = range_of(problem, "(:goal («visited» g)")["start"]
    edit = client.request("textDocument/rename", {"textDocument": document,
                                                  "position": at_visited, "newName": "Seen"})
    files = {Path(to_path(u)).name: apply(Path(to_path(u)).read_text(), e)
             for u, e in edit["changes"].items()}
    assert sorted(files) == ["domain.pddl", "doors-1.pddl", "doors-2.pddl", "doors-4.pddl"]
    assert files["domain.pddl"].count("(Seen ?") == 2 and "visited" not in files["domain.pddl"]
    buffers = {ws.path(name).resolve(): text for name, text in files.items()}
    for name in ("doors-1.pddl", "doors-2.pddl", "doors-4.pddl"):
        assert analyse(ws.path(name), buffers).diagnostics == []
    assert client.close() == 0


def to_path(uri: str) -> str:
    from urllib.parse import unquote, urlparse

    return unquote(urlparse(uri).path)


def test_rename_refuses_keywords_bad_names_and_clashes(client, workspace) -> None:
    ws = workspace.copy("doors")
    problem, domain = ws.read("doors-1.pddl"), ws.read("domain.pddl")
    uri = open_document(client, ws.path("doors-1.pddl"), problem)
    assert client.diagnostics(uri) == []
    domain_uri = open_document(client, ws.path("domain.pddl"), domain)
    assert client.diagnostics(domain_uri) == []

    def refused(document: str, text: str, marked: str, new_name: str | None = None) -> str:
        position = range_of(text, marked)["start"]
        if new_name is None:
            error = client.refusal("textDocument/prepareRename",
                                   {"textDocument": {"uri": document}, "position": position})
        else:
            error = client.refusal("textDocument/rename", {
                "textDocument": {"uri": document}, "position": position, "newName": new_name})
        assert error["code"] == -32803
        return error["message"]

    assert "`=` is a built-in" in refused(uri, problem, "(«=» (pose r1) s)")
    assert "`:typing` is a keyword" in refused(domain_uri, domain, "(:requirements «:typing»")
    assert "`path` is tampddl's motion constraint" in \
        refused(domain_uri, domain, "(«path» ?r")
    assert "`movable` is a built-in type" in refused(domain_uri, domain, "door - «movable»")
    assert "`2nd` is not a PDDL name" in refused(uri, problem, "(pose r1) «s»)", "2nd")
    assert "`and` is a keyword" in refused(uri, problem, "(pose r1) «s»)", "and")
    assert "only variables start with `?`" in refused(uri, problem, "(pose r1) «s»)", "?s")
    assert "`G` is already declared" in refused(uri, problem, "(pose r1) «s»)", "G")
    assert "a function `pose` is already declared" in \
        refused(uri, problem, "(:goal («visited» g)", "pose")
    assert "a type `robot-conf` is already declared" in \
        refused(domain_uri, domain, "(forall (?d - «door»)", "robot-conf")
    assert "`Movable` is a built-in type" in \
        refused(domain_uri, domain, "(forall (?d - «door»)", "Movable")
    assert "`?r` is already declared in this scope" in \
        refused(domain_uri, domain, "(forall («?d» - door)", "?r")
    # the unsaved text counts: a domain with a syntax error hides its names
    client.notify("textDocument/didChange", {
        "textDocument": {"uri": domain_uri, "version": 2},
        "contentChanges": [{"text": domain.replace("(visited ?to)))", "(visited ?to))")}]})
    assert "cannot rename while domain.pddl has errors (S002)" in \
        refused(uri, problem, "(:goal («visited» g)", "seen")
    assert client.close() == 0


def test_from_the_manifest_back_to_the_pddl(client, workspace) -> None:
    ws = workspace.copy("doors")
    problem, manifest, domain = ws.read("doors-1.pddl"), ws.read("doors-1.yaml"), \
        ws.read("domain.pddl")
    uri = open_document(client, ws.path("doors-1.yaml"), manifest)
    assert client.diagnostics(uri) == []
    document = {"uri": uri}

    def definition(marked: str) -> list[tuple[str, dict]]:
        return locations(client.at("textDocument/definition", uri, manifest, marked), ws)

    def hover(marked: str) -> str:
        return client.at("textDocument/hover", uri, manifest, marked)["contents"]["value"]

    assert definition("\n  «s»:") == [("doors-1.pddl",
                                       range_of(problem, " «s» g b0"))]
    assert "(:objects s - robot-conf)" in hover("\n  «s»:")
    assert "coordinates: [3, 26, -1.5708]" in hover("\n  «s»:")
    assert definition("\n  «r1»:") == [("doors-1.pddl", range_of(problem, "(:objects «r1»"))]
    assert "motion: reeds-shepp, turning radius 2" in hover("\n  «r1»:")
    assert definition("\n  «door»:") == [("domain.pddl",
                                          range_of(domain, "(:types robot «door» - movable"))]
    assert hover("\n  «door»:").startswith("```pddl\n(:types door - movable)")
    assert definition("  «map»: doors-1.map.yaml") == []
    # a rename started in the manifest changes the problem too
    at_g = range_of(manifest, "\n  «g»:")
    assert client.request("textDocument/prepareRename", {
        "textDocument": document, "position": at_g["start"]}) == {"range": at_g,
                                                                  "placeholder": "g"}
    edit = client.request("textDocument/rename", {"textDocument": document,
                                                  "position": at_g["start"], "newName": "goal"})
    assert {name: [e["range"] for e in edit["changes"][ws.path(name).resolve().as_uri()]]
            for name in ("doors-1.pddl", "doors-1.yaml")} == {
        "doors-1.pddl": [range_of(problem, "s «g» b0"), range_of(problem, "(visited «g»)")],
        "doors-1.yaml": [at_g]} and len(edit["changes"]) == 2
    assert client.close() == 0


QUANTIFIED = """(define (domain tidy)
  (:requirements :typing :universal-preconditions :existential-preconditions)
  (:types block)
  (:predicates (on ?a ?b - block) (clear ?a - block))
  (:action tidy
    :parameters (?b - block)
    :precondition (and (clear ?b)
                       (forall (?x - block) (exists (?y - block) (on ?x ?y)))
                       (exists (?x - block) (on ?x ?b)))
    :effect (clear ?b)))
"""


def test_quantifier_variables(client, tmp_path: Path) -> None:
    path = tmp_path / "domain.pddl"
    path.write_text(QUANTIFIED)
    uri = open_document(client, path, QUANTIFIED)
    assert client.diagnostics(uri) == []
    document = {"uri": uri}
    text = QUANTIFIED

    def ask(method: str, marked: str, **more) -> object:
        return client.at(method, uri, text, marked, **more)

    forall_x = range_of(text, "(forall («?x» - block)")
    used_x = range_of(text, "(on «?x» ?y)))")
    hover = ask("textDocument/hover", "(on «?x» ?y)))")
    assert hover["contents"]["value"] == "```pddl\n?x - block, bound by `forall`\n```"
    assert ask("textDocument/hover", "(on ?x «?y»)))")["contents"]["value"] == \
        "```pddl\n?y - block, bound by `exists`\n```"
    assert [p["range"] for p in ask("textDocument/definition", "(on «?x» ?y)))")] == [forall_x]
    # the other `?x`, bound by the second `exists`, is another variable
    assert [p["range"] for p in ask("textDocument/definition", "(on «?x» ?b)))")] == \
        [range_of(text, "(exists («?x» - block) (on ?x ?b)")]
    assert [p["range"] for p in ask("textDocument/references", "(on «?x» ?y)))",
                                    context={"includeDeclaration": True})] == [forall_x, used_x]
    edit = ask("textDocument/rename", "(forall («?x»", newName="z")
    assert [(e["range"], e["newText"]) for e in edit["changes"][uri]] == \
        [(forall_x, "?z"), (used_x, "?z")]
    for taken in ("?y", "?b"):
        position = forall_x["start"]
        error = client.refusal("textDocument/rename", {"textDocument": document,
                                                       "position": position, "newName": taken})
        assert f"`{taken}` is already" in error["message"]
    assert client.close() == 0


def test_inside_a_conditional_obstacle(client, workspace) -> None:
    """examples/carry: `(forall (?b - box) (when (not (holding ?r ?b)) (?b (box-pose ?b))))`."""
    ws = workspace.copy("carry")
    domain = ws.read("domain.pddl")
    uri = open_document(client, ws.path("domain.pddl"), domain)
    assert client.diagnostics(uri) == []

    def ask(method: str, marked: str, **more) -> object:
        return client.at(method, uri, domain, marked, **more)

    condition = "(when (not (holding ?r «?b»))"
    assert ask("textDocument/hover", condition)["contents"]["value"] == \
        "```pddl\n?b - box, bound by `forall`\n```"
    assert [p["range"] for p in ask("textDocument/definition", condition)] == \
        [range_of(domain, "(forall («?b» - box)\n")]
    assert "?r - robot" in ask("textDocument/hover", "(when (not (holding «?r» ?b))")[
        "contents"]["value"]
    (place,) = ask("textDocument/definition", "(when (not («holding» ?r ?b))")
    assert place["range"]["start"] == position_of(domain, "(holding ?r - robot", 1)
    inside = position_of(domain, "(when (not (holding", len("(when (not (hol"))
    items = client.request("textDocument/completion",
                           {"textDocument": {"uri": uri}, "position": inside})
    assert [i["label"] for i in items["items"]] == ["holding"]
    assert client.close() == 0


def test_inside_a_carry(client, workspace) -> None:
    """examples/fetch: `(path ?r ?from ?to :carry (?b) ...)`."""
    ws = workspace.copy("fetch")
    domain = ws.read("domain.pddl")
    uri = open_document(client, ws.path("domain.pddl"), domain)
    assert client.diagnostics(uri) == []
    marked = ":carry («?b»)"
    hover = client.at("textDocument/hover", uri, domain, marked)
    assert "?b - box" in hover["contents"]["value"]
    [place] = client.at("textDocument/definition", uri, domain, marked)
    assert place["range"] == range_of(domain, "(?r - robot «?b» - box ?from ?to - robot-conf)\n")
    assert client.close() == 0


# ------------------------------------------------------------------ the parts on their own


def test_a_problem_finds_its_domain_beside_it(workspace) -> None:
    ws = workspace.copy("doors")
    ws.path("domain.pddl").rename(ws.path("doors-domain.pddl"))
    analysis = analyse(ws.path("doors-1.pddl"), {})
    assert analysis.domain_file == ws.path("doors-domain.pddl").resolve()
    assert analysis.diagnostics == [] and analysis.task is not None


def test_a_manifest_is_checked_through_its_problem(workspace) -> None:
    ws = workspace.copy("doors")
    manifest = ws.path("doors-1.yaml")
    broken = ws.read("doors-1.yaml").replace("version: 1", "version: 7")
    analysis = analyse(manifest, {manifest.resolve(): broken})
    assert [d.code for d in analysis.diagnostics] and \
        all(Path(d.file).resolve() == manifest.resolve() for d in analysis.diagnostics)
    assert analyse(manifest, {}).diagnostics == []


def test_a_problem_without_a_domain_says_so(tmp_path: Path) -> None:
    problem = tmp_path / "p.pddl"
    problem.write_text("(define (problem p) (:domain nowhere) (:goal (and)))")
    (note,) = analyse(problem, {}).diagnostics
    assert "no domain found" in note.message


def test_lookups_by_context(examples_dir: Path) -> None:
    task = load(examples_dir / "doors" / "domain.pddl").domain
    line = "    :parameters (?r - robot ?from ?to - robot-conf)"
    assert word_at(line, line.index("robot-conf") + 3) == ("robot-conf", line.index("robot-conf"))
    assert find(task, line, 13, line.index("robot ?from")).kind == "type"
    assert find(task, line, 13, line.index("?from")).detail.startswith("?from - robot-conf")
    assert find(task, "(nothing)", 0, 3) is None
    assert {f.name for f in completions(task, "  (:types x - mo", 16, 0)} == {"movable"}



def test_a_quoted_manifest_key_is_renamed_inside_its_quotes(workspace) -> None:
    ws = workspace.copy("doors").edit("doors-1.yaml", "\n  s:", '\n  "s":')
    index = build_index(ws.path("domain.pddl").resolve(), [ws.path("doors-1.pddl")], {})
    problem = ws.read("doors-1.pddl")
    at_s = range_of(problem, "(pose r1) «s»)")["start"]
    edits = rename(index, ws.path("doors-1.pddl").resolve(), at_s["line"],
                   at_s["character"], "", "start")
    assert edits[ws.path("doors-1.yaml").resolve()] == [(Span(12, 4, 12, 5), "start")]

# ------------------------------------------------------------------ the index on the corpus

SUFFIXES = {"predicate": "-p", "function": "-f", "action": "-a", "type": "-t", "object": "-o"}


def renamed_everywhere(index: Index) -> dict[Path, str]:
    """Every file of the index with each declared name renamed by its kind (`on` -> `on-p`)
    and each variable by its binder (`?x` -> `?x-3`): a place the index missed, or a name it
    resolved to the wrong declaration or binder, makes the result fail to check."""
    binders = {symbol: n for n, symbol in enumerate(index.binders)}
    declared = {o.symbol for o in index.occurrences if o.declaration}
    edits: dict[Path, list[tuple]] = {}
    for o in index.occurrences:
        if o.symbol not in declared or o.symbol.name in MEANINGFUL_FUNCTIONS:
            continue
        suffix = f"-{binders[o.symbol]}" if o.symbol.kind == "variable" else \
            SUFFIXES[o.symbol.kind]
        edits.setdefault(o.file, []).append((o.span, o.text + suffix))
    texts = {}
    for file, places in edits.items():
        lines = file.read_text(encoding="utf-8-sig").split("\n")
        for span, text in sorted(places, key=lambda p: (p[0].line, p[0].column), reverse=True):
            line = lines[span.line - 1]
            lines[span.line - 1] = line[:span.column - 1] + text + line[span.end_column - 1:]
        texts[file.resolve()] = "\n".join(lines)
    return texts


def findings(domain: Path, problem: Path, buffers: dict[Path, str]) -> list[str]:
    with editor_buffers(buffers):
        return sorted(d.code for d in load(domain, [problem]).diagnostics)


def rename_check(pairs) -> list[str]:
    """The pairs whose findings change when every name is renamed through the index."""
    changed = []
    for pair_id, domain, problem in pairs:
        index = build_index(domain.resolve(), [problem], {})
        before = findings(domain, problem, {})
        after = findings(domain, problem, renamed_everywhere(index))
        if after != before:
            changed.append(f"{pair_id}: {before} -> {after}")
    return changed


def test_renaming_every_name_of_the_examples_keeps_them_valid(examples_dir: Path) -> None:
    pairs = [(p.stem, p.parent / "domain.pddl", p)
             for p in sorted(examples_dir.glob("*/*.pddl")) if p.name != "domain.pddl"]
    assert pairs and rename_check(pairs) == []
    index = build_index((examples_dir / "doors" / "domain.pddl").resolve(),
                        [examples_dir / "doors" / "doors-1.pddl"], {})
    manifest = (examples_dir / "doors" / "doors-1.yaml").resolve()
    renamed = renamed_everywhere(index)[manifest]
    assert "\n  s-o:  [3, 26" in renamed and "\n  door-t: {" in renamed and "\n  r1-o:" in renamed


@pytest.mark.skipif(corpus_root() is None, reason=SKIP_REASON)
def test_renaming_every_name_of_a_corpus_sample_keeps_its_findings() -> None:
    assert rename_check(corpus_pairs()[::20]) == []


@pytest.mark.slow
@pytest.mark.skipif(corpus_root() is None, reason=SKIP_REASON)
def test_renaming_every_name_of_the_whole_corpus_keeps_its_findings() -> None:
    assert rename_check(corpus_pairs()) == []
