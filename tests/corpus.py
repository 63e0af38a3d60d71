"""Locate the shared PDDL reference corpus (read-only, absent on users' machines).

The corpus lives outside the project, at ``../shared/reference-data/pddl-corpus`` relative to
the project root, and must never be copied into it; tests that use it skip when it is missing.
"""

from __future__ import annotations

from pathlib import Path

# tests/ sits directly under the project root.
PROJECT_ROOT = Path(__file__).resolve().parents[1]
CORPUS_RELATIVE = Path("..") / "shared" / "reference-data" / "pddl-corpus"
SKIP_REASON = f"PDDL reference corpus not found at {CORPUS_RELATIVE} (relative to the project root)"


def corpus_root() -> Path | None:
    """The corpus directory, or None when it (or its index) is not there."""
    root = (PROJECT_ROOT / CORPUS_RELATIVE).resolve()
    # A directory without its index is as good as absent: we cannot enumerate it.
    return root if (root / "index.tsv").is_file() else None


def corpus_pairs() -> list[tuple[str, Path, Path]]:
    """``(id, domain, problem)`` for each row of ``index.tsv``; empty when the corpus is absent.

    The id is ``<corpus>/<group>``, which is unique and names the pair's folder.
    """
    root = corpus_root()
    if root is None:
        return []
    pairs: list[tuple[str, Path, Path]] = []
    lines = (root / "index.tsv").read_text(encoding="utf-8").splitlines()
    for line in lines[1:]:  # first line is the header: corpus, group, original_problem_file
        if not line.strip():
            continue
        corpus, group = line.split("\t")[:2]
        folder = root / corpus / group
        pairs.append((f"{corpus}/{group}", folder / "domain.pddl", folder / "problem.pddl"))
    return pairs
