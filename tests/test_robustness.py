"""Seeded mutation testing of the front end: broken input gives diagnostics, never a traceback.

Each case takes one example (doors, maze, design), mutates one of its files (the PDDL, the
map manifest, the ROS map YAML, rarely the PNG) with one to three random edits (delete,
duplicate or swap characters, tokens or lines; insert a character; substitute one token by
another of the same file; indent or dedent a line; truncate or corrupt the image), and runs
`tampddl.frontend.load` on it. Invariants:

- `load` never raises;
- every diagnostic is a `Diagnostic` with a registered code and its registered severity, a
  file that exists, and (except the file-level X001) a span inside that file's lines;
- every formatter of `tampddl lint` can print them;
- a task that comes back without errors lowers to UP, or raises `LoweringError` (L001 only).

Case `i` of the run uses `random.Random(f"{SEED}:{i}")`, so any failure is reproduced
from its number alone (`mutated_case(i)`). The default run takes the first FAST cases; the
full run (`make test-slow`, or `pytest -m slow`) takes FULL.
"""

from __future__ import annotations

import difflib
import random
import re
import time
import traceback
from dataclasses import dataclass
from pathlib import Path

import pytest

from tampddl.check.task import Task
from tampddl.codes import CODES
from tampddl.diagnostics import Diagnostic
from tampddl.frontend import load
from tampddl.lower.up import LoweringError, lower_to_up
from tampddl.report.formatters import FORMATTERS, SourceCache

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
SEED = 20240611
FAST, FULL = 240, 2400


@dataclass(frozen=True)
class Example:
    folder: str
    domain: str
    problems: tuple[str, ...]
    mutable: tuple[str, ...]  # text files a case may mutate
    image: str


EXAMPLE_SETS = (
    Example("doors", "domain.pddl", ("doors-1.pddl",),
            ("domain.pddl", "doors-1.pddl", "doors-1.yaml", "doors-1.map.yaml"), "doors-1.png"),
    Example("maze", "domain.pddl", ("problem.pddl",),
            ("domain.pddl", "problem.pddl", "maze.yaml", "maze.map.yaml"), "maze.png"),
    Example("design", "doors-2.pddl", (),
            ("doors-2.pddl", "doors-2.yaml", "doors-2.map.yaml"), "doors-2.png"),
)


# ------------------------------------------------------------------ mutations

PDDL_TOKENS = re.compile(r';[^\n]*|"[^"\n]*"|\s+|[()]|[^\s()]+')
YAML_TOKENS = re.compile(r"#[^\n]*|\s+|[\[\]{},:]|[^\s\[\]{},:]+")
INSERTED = '()"?-:;#[]{},&*!|>%@\t\n 0.e'


def tokens(text: str, yaml: bool) -> list[str]:
    return (YAML_TOKENS if yaml else PDDL_TOKENS).findall(text)


def mutate_chars(text: str, rng: random.Random) -> str:
    if not text:
        return rng.choice(INSERTED)
    i = rng.randrange(len(text))
    kind = rng.choice(("delete", "duplicate", "swap", "insert"))
    if kind == "delete":
        return text[:i] + text[i + 1:]
    if kind == "duplicate":
        return text[:i] + text[i] + text[i:]
    if kind == "insert":
        return text[:i] + rng.choice(INSERTED) + text[i:]
    j = rng.randrange(len(text))
    i, j = min(i, j), max(i, j)
    return text if i == j else text[:i] + text[j] + text[i + 1:j] + text[i] + text[j + 1:]


def mutate_tokens(text: str, rng: random.Random, yaml: bool) -> str:
    parts = tokens(text, yaml)
    words = [k for k, part in enumerate(parts) if not part.isspace()]
    if not words:
        return mutate_chars(text, rng)
    i, j = rng.choice(words), rng.choice(words)
    kind = rng.choice(("delete", "duplicate", "swap", "substitute"))
    if kind == "delete":
        parts[i] = ""
    elif kind == "duplicate":
        parts[i] = parts[i] + " " + parts[i]
    elif kind == "swap":
        parts[i], parts[j] = parts[j], parts[i]
    else:
        parts[i] = parts[j]
    return "".join(parts)


def mutate_lines(text: str, rng: random.Random) -> str:
    lines = text.splitlines(keepends=True)
    if not lines:
        return mutate_chars(text, rng)
    i, j = rng.randrange(len(lines)), rng.randrange(len(lines))
    kind = rng.choice(("delete", "duplicate", "swap", "indent", "dedent"))
    if kind == "delete":
        del lines[i]
    elif kind == "duplicate":
        lines.insert(i, lines[i])
    elif kind == "swap":
        lines[i], lines[j] = lines[j], lines[i]
    elif kind == "indent":
        lines[i] = "  " + lines[i]
    else:
        lines[i] = lines[i][2:] if lines[i].startswith("  ") else lines[i].lstrip()
    return "".join(lines)


def mutate_text(text: str, rng: random.Random, yaml: bool) -> str:
    for _ in range(rng.choices((1, 2, 3), weights=(60, 25, 15))[0]):
        operator = rng.choices(("chars", "tokens", "lines"), weights=(4, 4, 2 if yaml else 1))[0]
        if operator == "chars":
            text = mutate_chars(text, rng)
        elif operator == "tokens":
            text = mutate_tokens(text, rng, yaml)
        else:
            text = mutate_lines(text, rng)
    return text


def mutate_image(data: bytes, rng: random.Random) -> bytes:
    if rng.random() < 0.5:
        return data[: rng.randrange(len(data))]
    i = rng.randrange(len(data))
    return data[:i] + bytes([data[i] ^ 0xFF]) + data[i + 1:]


@dataclass(frozen=True)
class Mutation:
    number: int
    example: Example
    file: str
    original: str | bytes
    mutated: str | bytes

    def diff(self) -> str:
        if isinstance(self.mutated, bytes):
            return f"{self.file}: {len(self.original)} bytes -> {len(self.mutated)} bytes"
        lines = difflib.unified_diff(self.original.splitlines(True), self.mutated.splitlines(True),
                                     f"a/{self.file}", f"b/{self.file}", n=1)
        return "".join(lines)


def mutated_case(number: int) -> Mutation:
    """Case `number` of the run: the same example, file and edits on every machine."""
    rng = random.Random(f"{SEED}:{number}")
    example = EXAMPLE_SETS[number % len(EXAMPLE_SETS)]
    if rng.random() < 0.03:
        original = (EXAMPLES / example.folder / example.image).read_bytes()
        return Mutation(number, example, example.image, original, mutate_image(original, rng))
    name = rng.choice(example.mutable)
    original = (EXAMPLES / example.folder / name).read_text(encoding="utf-8")
    for _ in range(10):  # a swap of equal tokens changes nothing: try again
        mutated = mutate_text(original, rng, yaml=name.endswith(".yaml"))
        if mutated != original:
            break
    return Mutation(number, example, name, original, mutated)


# ------------------------------------------------------------------ invariants


def line_count(file: str) -> int:
    return Path(file).read_text(encoding="utf-8", errors="replace").count("\n") + 1


def diagnostic_problems(diagnostics: list) -> list[str]:
    problems = []
    for d in diagnostics:
        if not isinstance(d, Diagnostic):
            problems.append(f"not a Diagnostic: {d!r}")
            continue
        if d.code not in CODES:
            problems.append(f"unregistered code: {d}")
        elif d.severity is not CODES[d.code].severity:
            problems.append(f"severity is not the registered one: {d}")
        if not d.file:
            problems.append(f"no file: {d}")
        if d.code == "X001":
            continue
        if not Path(d.file).is_file():
            problems.append(f"file does not exist: {d}")
        elif d.span is None:
            problems.append(f"no span: {d}")
        elif not (1 <= d.span.line <= d.span.end_line <= line_count(d.file)
                  and d.span.column >= 1 and d.span.end_column >= 1
                  and (d.span.end_line, d.span.end_column) >= (d.span.line, d.span.column)):
            problems.append(f"span outside the file ({line_count(d.file)} lines): {d}")
    return problems


@dataclass
class Tally:
    cases: int = 0
    clean: int = 0
    lowered: int = 0
    lowering_errors: int = 0
    seconds: float = 0.0


def summary(error: BaseException) -> str:
    frame = traceback.extract_tb(error.__traceback__)[-1]
    return f"{type(error).__name__}: {error} (at {Path(frame.filename).name}:{frame.lineno})"


def check_case(mutation: Mutation, folder: Path, tally: Tally) -> list[str]:
    """Run one mutated case in `folder` (a copy of its example); the broken invariants."""
    target = folder / mutation.file
    write(target, mutation.mutated)
    try:
        return run_case(mutation.example, folder, tally)
    finally:
        write(target, mutation.original)
        tally.cases += 1


def write(target: Path, content: str | bytes) -> None:
    if isinstance(content, bytes):
        target.write_bytes(content)
    else:
        target.write_text(content, encoding="utf-8")


def run_case(example: Example, folder: Path, tally: Tally) -> list[str]:
    try:
        result = load(folder / example.domain, [folder / p for p in example.problems])
    except Exception as error:
        return [f"load raised {summary(error)}"]
    problems = diagnostic_problems(result.diagnostics)
    for name, formatter in FORMATTERS.items():
        try:
            formatter(result.diagnostics, SourceCache())
        except Exception as error:
            problems.append(f"--format {name} raised {summary(error)}")
    if not result.has_errors:
        tally.clean += 1
        for task in result.tasks:
            problems += check_lowering(task, tally)
    return problems


def check_lowering(task: Task, tally: Tally) -> list[str]:
    try:
        lower_to_up(task)
        tally.lowered += 1
    except LoweringError as error:
        tally.lowering_errors += 1
        codes = {d.code for d in error.sink.items}
        if codes != {"L001"}:
            return [f"LoweringError with codes {sorted(codes)}"]
    except Exception as error:
        return [f"lower_to_up raised {summary(error)}"]
    return []


def run_mutations(count: int, tmp_path: Path) -> Tally:
    folders = {}
    for example in EXAMPLE_SETS:
        folder = tmp_path / example.folder
        folder.mkdir()
        for source in (EXAMPLES / example.folder).iterdir():
            if source.is_file():
                (folder / source.name).write_bytes(source.read_bytes())
        folders[example.folder] = folder
    tally, failures, seen = Tally(), [], set()
    start = time.perf_counter()
    for number in range(count):
        mutation = mutated_case(number)
        for problem in check_case(mutation, folders[mutation.example.folder], tally):
            kind = re.sub(r"'[^']*'|\d+", "_", problem)[:120]  # one report per kind
            if kind not in seen:
                seen.add(kind)
                failures.append(f"case {number} ({mutation.example.folder}): {problem}\n"
                                f"{mutation.diff()}")
    tally.seconds = time.perf_counter() - start
    print(f"\n{tally}")
    assert not failures, f"{len(failures)} kinds of failure:\n\n" + "\n\n".join(failures)
    assert tally.cases == count
    return tally


def test_mutations_fast_sample(tmp_path):
    tally = run_mutations(FAST, tmp_path)
    assert tally.clean > 0 and tally.lowered > 0  # the sample reaches the later stages too


@pytest.mark.slow
def test_mutations_full(tmp_path):
    tally = run_mutations(FULL, tmp_path)
    assert tally.clean > FULL // 20


def test_mutations_are_reproducible_and_varied():
    assert [mutated_case(n).mutated for n in range(30)] == \
        [mutated_case(n).mutated for n in range(30)]
    cases = [mutated_case(n) for n in range(FAST)]
    assert sum(c.mutated != c.original for c in cases) >= 0.95 * FAST
    assert {c.file for c in cases} >= {f for e in EXAMPLE_SETS for f in e.mutable}


# ------------------------------------------------------------------ deep nesting

DEPTH = 1000
DEEP = {
    "nested-and-in-effect": ("domain.pddl", "(visited ?to)))",
                             "(visited ?to) " + "(and " * DEPTH + ")" * DEPTH + "))"),
    "nested-not-in-precondition": ("domain.pddl", "(= (pose ?r) ?from)",
                                   "(not " * DEPTH + "(= (pose ?r) ?from)" + ")" * DEPTH),
    "nested-arithmetic-in-metric": ("doors-1.pddl", "(:goal (visited g))",
                                    "(:goal (visited g)) (:metric minimize "
                                    + "(+ 1 " * DEPTH + "1" + ")" * DEPTH + ")"),
    "nested-yaml-lists": ("doors-1.yaml", "version: 1", "version: " + "[" * DEPTH + "]" * DEPTH),
}


@pytest.mark.parametrize("change", DEEP.values(), ids=DEEP.keys())
def test_deep_nesting_gives_diagnostics_not_a_traceback(workspace, change):
    ws = workspace.copy("doors").edit(*change)
    result = ws.load("domain.pddl", "doors-1.pddl")  # must not raise
    assert result.has_errors
    assert diagnostic_problems(result.diagnostics) == []
    assert {d.code for d in result.diagnostics if d.is_error} <= {"S008", "M001"}
