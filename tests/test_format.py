"""`tampddl fmt`: the canonical layout keeps every token and comment, is idempotent, never
changes what a file means (the lowered UP problem is the same), and writes nothing unless
asked (`--write`); `--check` exits 1 when a file would change.

The whole corpus is formatted in the default run (tokens and idempotence, about 2 s); its
meaning is compared on a few pairs here and on all 166 under `-m slow`.
"""

from __future__ import annotations

from pathlib import Path

import pytest
from unified_planning.environment import Environment

from corpus import SKIP_REASON, corpus_pairs, corpus_root
from tampddl.cli import main
from tampddl.format.layout import Form, format_text, read_items
from tampddl.frontend import load
from tampddl.lower.up import lower_to_up
from up_equivalence import compare_problems

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
EXAMPLE_FILES = sorted(EXAMPLES.rglob("*.pddl"))
UNFORMATTED = """; header
(define (problem p) (:domain d)   ; which domain
  (:objects a b
     c - t)

  (:init (on a b)
  ; the second fact
  (on b c))
  (:goal (and (on a b) (on b c))))
"""
FORMATTED = """; header
(define (problem p)
  (:domain d) ; which domain
  (:objects a b c - t)

  (:init
    (on a b)
    ; the second fact
    (on b c))
  (:goal (and (on a b) (on b c))))
"""


def tokens(text: str) -> list[str]:
    """Every bracket, atom and comment of `text`, in order."""
    def walk(items) -> list[str]:
        out: list[str] = []
        for item in items:
            if isinstance(item, Form):
                out += ["(", *walk(item.children), ")"]
            else:
                out.append(item.text)
        return out
    return walk(read_items(text))


def run(capsys, *argv) -> tuple[int, str, str]:
    status = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return status, out, err


def test_layout_of_a_small_problem() -> None:
    assert format_text(UNFORMATTED) == FORMATTED


@pytest.mark.parametrize("text", [
    "(define (domain d) (:predicates (p) ; last\n))",
    "(define (domain d)\n; only a comment\n)",
    "(and (p) ; one\n ; two\n (q))",
    "(:objects a ; first\n b - t ; typed\n c)",
])
def test_comments_keep_their_place_and_a_second_run_changes_nothing(text: str) -> None:
    once = format_text(text)
    assert tokens(once) == tokens(text)
    assert format_text(once) == once
    for comment in (t for t in tokens(text) if t.startswith(";")):
        assert comment in once


def test_long_lines_are_filled_without_splitting_a_typed_name() -> None:
    names = " ".join(f"object{i}" for i in range(40))
    text = format_text(f"(define (problem p) (:objects {names} - thing))")
    lines = text.splitlines()
    assert len(lines) > 3 and all(len(line) <= 100 for line in lines)
    assert lines[-1].endswith("object39 - thing))")


@pytest.mark.parametrize("path", EXAMPLE_FILES, ids=lambda p: f"{p.parent.name}/{p.name}")
def test_examples_keep_tokens_and_are_idempotent(path: Path) -> None:
    text = path.read_text(encoding="utf-8")
    once = format_text(text)
    assert tokens(once) == tokens(text)
    assert format_text(once) == once


def test_every_shipped_example_passes_check(capsys) -> None:
    """A new user's first `tampddl fmt --check examples/...` finds nothing to change."""
    status, out, err = run(capsys, "fmt", "--check", *EXAMPLE_FILES)
    assert (status, out, err) == (0, "", "")


def lowered(domain: Path, problem: Path):
    result = load(domain, [problem])
    assert not result.has_errors, result.diagnostics[:3]
    return lower_to_up(result.tasks[0], Environment()).problem


def formatted_copy(source: Path, folder: Path) -> Path:
    target = folder / source.name
    target.write_text(format_text(source.read_text(encoding="utf-8-sig")), encoding="utf-8")
    return target


def test_formatting_the_examples_keeps_their_meaning(workspace) -> None:
    ws = workspace.copy("doors")
    before = lowered(ws.path("domain.pddl"), ws.path("doors-2.pddl"))
    assert main(["fmt", "--write", str(ws.path("domain.pddl")), str(ws.path("doors-2.pddl"))]) == 0
    after = lowered(ws.path("domain.pddl"), ws.path("doors-2.pddl"))
    assert compare_problems(after, before) == []
    assert ws.read("domain.pddl") == format_text(ws.read("domain.pddl"))


def test_default_prints_and_writes_nothing(capsys, tmp_path: Path) -> None:
    source = tmp_path / "p.pddl"
    source.write_text(UNFORMATTED, encoding="utf-8")
    status, out, _ = run(capsys, "fmt", source)
    assert status == 0 and out == FORMATTED
    assert source.read_text(encoding="utf-8") == UNFORMATTED


def test_check_then_write_then_check(capsys, tmp_path: Path) -> None:
    source = tmp_path / "p.pddl"
    source.write_text(UNFORMATTED, encoding="utf-8")
    status, out, err = run(capsys, "fmt", "--check", source)
    assert (status, out) == (1, "") and f"would reformat {source}" in err
    assert source.read_text(encoding="utf-8") == UNFORMATTED
    assert run(capsys, "fmt", "--write", source)[0] == 0
    assert source.read_text(encoding="utf-8") == FORMATTED
    assert run(capsys, "fmt", "--check", source)[:2] == (0, "")


def test_diff_shows_the_change(capsys, tmp_path: Path) -> None:
    source = tmp_path / "p.pddl"
    source.write_text(UNFORMATTED, encoding="utf-8")
    status, out, _ = run(capsys, "fmt", "--diff", source)
    assert status == 0 and "-  (:objects a b\n" in out and "+  (:objects a b c - t)\n" in out


def test_a_file_with_a_syntax_error_is_reported_and_left_alone(capsys, tmp_path: Path) -> None:
    source = tmp_path / "bad.pddl"
    source.write_text("(define (domain d)\n  (:predicates (p)\n", encoding="utf-8")
    status, out, err = run(capsys, "fmt", "--write", source, tmp_path / "missing.pddl")
    assert status == 2 and out == ""
    assert "S002" in err and "X001" in err
    assert source.read_text(encoding="utf-8") == "(define (domain d)\n  (:predicates (p)\n"


def test_standard_input(capsys, monkeypatch) -> None:
    import io

    monkeypatch.setattr("sys.stdin", io.StringIO(UNFORMATTED))
    assert run(capsys, "fmt", "-")[:2] == (0, FORMATTED)


# ------------------------------------------------------------------ the corpus


@pytest.mark.skipif(corpus_root() is None, reason=SKIP_REASON)
def test_whole_corpus_keeps_tokens_and_is_idempotent() -> None:
    problems = []
    for pair_id, domain, problem in corpus_pairs():
        for path in (domain, problem):
            text = path.read_text(encoding="utf-8-sig")
            once = format_text(text)
            if tokens(once) != tokens(text):
                problems.append(f"{pair_id}/{path.name}: tokens changed")
            elif format_text(once) != once:
                problems.append(f"{pair_id}/{path.name}: a second run changes it")
    assert len(corpus_pairs()) >= 166 and not problems, problems[:20]


def check_meaning(pairs, tmp_path: Path) -> list[str]:
    problems = []
    for pair_id, domain, problem in pairs:
        folder = tmp_path / pair_id.replace("/", "_")
        folder.mkdir()
        before = lowered(domain, problem)
        after = lowered(formatted_copy(domain, folder), formatted_copy(problem, folder))
        problems += [f"{pair_id}: {line}" for line in compare_problems(after, before)]
    return problems


@pytest.mark.skipif(corpus_root() is None, reason=SKIP_REASON)
def test_formatting_keeps_the_meaning_of_a_corpus_sample(tmp_path: Path) -> None:
    sample = corpus_pairs()[::40]  # every 40th pair: 5 domains of different kinds
    assert check_meaning(sample, tmp_path) == []


@pytest.mark.slow
@pytest.mark.skipif(corpus_root() is None, reason=SKIP_REASON)
def test_formatting_keeps_the_meaning_of_the_whole_corpus(tmp_path: Path) -> None:
    assert check_meaning(corpus_pairs(), tmp_path) == []


def write_then_check(capsys, pairs, tmp_path: Path) -> tuple[int, int, str]:
    """Copies of the pairs' files through `fmt --write`, then `fmt --check`."""
    copies = []
    for pair_id, domain, problem in pairs:
        folder = tmp_path / pair_id.replace("/", "_")
        folder.mkdir()
        for source in (domain, problem):
            copies.append(folder / source.name)
            copies[-1].write_bytes(source.read_bytes())
    written = run(capsys, "fmt", "--write", *copies)[0]
    checked, out, err = run(capsys, "fmt", "--check", *copies)
    return written, checked, out + err


@pytest.mark.skipif(corpus_root() is None, reason=SKIP_REASON)
def test_check_is_clean_after_write_on_a_corpus_sample(capsys, tmp_path: Path) -> None:
    assert write_then_check(capsys, corpus_pairs()[5::40], tmp_path) == (0, 0, "")


@pytest.mark.slow
@pytest.mark.skipif(corpus_root() is None, reason=SKIP_REASON)
def test_check_is_clean_after_write_on_the_whole_corpus(capsys, tmp_path: Path) -> None:
    assert write_then_check(capsys, corpus_pairs(), tmp_path) == (0, 0, "")
