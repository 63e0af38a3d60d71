"""Did you mean `X`?: the names in scope closest to a misspelled one.

One rule for every stage (syntax keywords, requirements, types, predicates, functions,
objects, actions, variables, plan steps): the optimal-string-alignment Damerau-Levenshtein
distance (a swap of two neighbours is one edit, as in `visted`/`visietd`), compared without
case since PDDL names are case-insensitive, within rustc's threshold of a third of the
name's length (at least 1). The closest name is offered, and a second one only when it
is as close (`oo` for `o0` or `o1`).

Suggestions are made only for a name already reported as unknown, at most once per name
and file, so their cost is paid only by files with errors.
"""

from __future__ import annotations

from typing import Iterable

from tampddl.diagnostics import Span, Suggestion

MAX_SUGGESTIONS = 2


def threshold(word: str) -> int:
    """The largest distance still worth suggesting for `word` (rustc's rule)."""
    return max(1, len(word) // 3)


def distance(a: str, b: str, limit: int) -> int:
    """The optimal-string-alignment distance of `a` and `b`, or `limit + 1` when the
    lengths alone put it past `limit`."""
    if abs(len(a) - len(b)) > limit:
        return limit + 1
    return aligned(masks(a), len(a), b)


def masks(word: str) -> dict[str, int]:
    """For each letter of `word`, the bits of the positions it holds."""
    found: dict[str, int] = {}
    for position, char in enumerate(word):
        found[char] = found.get(char, 0) | 1 << position
    return found


def aligned(letters: dict[str, int], length: int, other: str) -> int:
    """Hyyrö's bit-parallel optimal string alignment (2003): one column of the distance
    table per letter of `other`, as integer operations on bit vectors: five times quicker
    in Python than filling the table cell by cell. `letters` is `masks(word)`."""
    if not length:
        return len(other)
    full, top = (1 << length) - 1, 1 << (length - 1)
    vp, vn, d0, previous, score = full, 0, 0, 0, length
    for char in other:
        pm = letters.get(char, 0)
        tr = ((~d0 & pm) << 1) & previous  # a swap of two neighbours
        d0 = ((((pm & vp) + vp) ^ vp) | pm | vn | tr) & full
        hp = (vn | ~(d0 | vp)) & full
        hn = d0 & vp
        score += (hp & top != 0) - (hn & top != 0)
        x = (hp << 1 | 1) & full
        vn = x & d0
        vp = ((hn << 1) | ~(x | d0)) & full
        previous = pm
    return score


def closest(word: str, candidates: Iterable[str]) -> list[str]:
    """The candidates nearest `word`: the closest, and up to `MAX_SUGGESTIONS` as close
    (in alphabetical order); none when every one is too far or would replace it whole."""
    key = word.lower()
    limit, size, letters = threshold(word), len(key), masks(key)
    scored: dict[str, tuple[int, str]] = {}
    for candidate in candidates:
        if abs(len(candidate) - size) > limit:
            continue  # most names, dropped before any other work
        lowered = candidate.lower()
        if lowered == key or lowered in scored:
            continue
        found = aligned(letters, size, lowered)
        if found <= limit and found < max(size, len(lowered)):
            scored[lowered] = (found, candidate)
    ranked = sorted(scored.values(), key=lambda item: (item[0], item[1].lower()))
    best = ranked[0][0] if ranked else 0
    return [candidate for found, candidate in ranked[:MAX_SUGGESTIONS] if found == best]


def did_you_mean(word: str, span: Span, candidates: Iterable[str]
                 ) -> tuple[str, tuple[Suggestion, ...]]:
    """The message's ending (`; did you mean `visited`?`, or empty) and the suggestions
    for `word` at `span`, for a diagnostic's text and its structured field alike."""
    names = closest(word, candidates)
    if not names:
        return "", ()
    return "; " + phrase(names), tuple(Suggestion(name, span) for name in names)


def hint(word: str, candidates: Iterable[str]) -> str:
    """The message's ending alone, for errors that are not diagnostics (a plan's steps)."""
    names = closest(word, candidates)
    return "; " + phrase(names) if names else ""


def phrase(names: list[str]) -> str:
    """`did you mean `a`?` or `did you mean `a` or `b`?`."""
    return "did you mean " + " or ".join(f"`{name}`" for name in names) + "?"
