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

from tampddl.frontend import load
from tampddl.lsp.analysis import analyse
from tampddl.lsp.navigation import completions, find, word_at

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
        self.next_id += 1
        self.send({"id": self.next_id, "method": method, "params": params})
        answer = self.wait(lambda m: m.get("id") == self.next_id and "method" not in m)
        assert "error" not in answer, answer
        return answer["result"]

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
