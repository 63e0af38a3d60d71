"""Every pair of the shared competition corpus parses and checks with no error, and lowers
to the same UP problem as UP 1.3's own PDDLReader builds (compared structurally).

Ours are built in a private UP environment (`lower_to_up(task, Environment())`), so the
Python API's environment argument is exercised on every construct of the corpus; PDDLReader
builds its own in the default one.

PDDLReader needs about a minute for the corpus, so the pairs are spread over one worker
process per core. Skips where ../shared is absent, as on a user's machine.
"""

from __future__ import annotations

import os
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import pytest

from corpus import SKIP_REASON, corpus_pairs, corpus_root


def check_pair(pair: tuple[str, Path, Path]) -> list[str]:
    """Problems found for one pair, as readable lines (empty when it all matches)."""
    from unified_planning.environment import Environment
    from unified_planning.io import PDDLReader
    from up_equivalence import compare_problems

    from tampddl.frontend import load
    from tampddl.lower.up import lower_to_up

    pair_id, domain, problem = pair
    result = load(domain, [problem])
    errors = [f"{pair_id}: {d.file}:{d.span.line if d.span else '-'}: {d.code} {d.message}"
              for d in result.diagnostics if d.is_error]
    if errors:
        return errors
    ours = lower_to_up(result.tasks[0], Environment()).problem
    theirs = PDDLReader().parse_problem(str(domain), str(problem))
    return [f"{pair_id}: {line}" for line in compare_problems(ours, theirs)]


@pytest.mark.skipif(corpus_root() is None, reason=SKIP_REASON)
def test_whole_corpus_checks_clean_and_lowers_like_pddl_reader() -> None:
    pairs = corpus_pairs()
    workers = max(1, min(2, os.cpu_count() or 1))
    with ProcessPoolExecutor(max_workers=workers) as pool:
        # largest files first, so the slowest pairs do not end up last on one worker
        ordered = sorted(pairs, key=lambda p: -p[2].stat().st_size)
        problems = [line for lines in pool.map(check_pair, ordered) for line in lines]
    assert len(pairs) >= 166
    assert not problems, f"{len(problems)} problems:\n" + "\n".join(problems[:50])
