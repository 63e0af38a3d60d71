"""The bracket scan shared by the parenthesis check, the cut of unsupported forms and the
syntax errors' messages (which form a position is in)."""

from __future__ import annotations

from collections.abc import Iterator


def scan_code(text: str) -> Iterator[tuple[int, int, int, str]]:
    """Yield (offset, line, column, char) for parentheses outside comments and strings;
    an unterminated string yields its opening quote."""
    line, line_start, i, n = 1, 0, 0, len(text)
    while i < n:
        char = text[i]
        if char == "\n":
            line, line_start = line + 1, i + 1
        elif char == ";":
            end = text.find("\n", i)
            i = n if end < 0 else end
            continue
        elif char == '"':
            end = text.find('"', i + 1)
            newline = text.find("\n", i + 1)
            if end < 0 or (0 <= newline < end):
                yield i, line, i - line_start + 1, '"'
                return
            i = end + 1
            continue
        elif char in "()":
            yield i, line, i - line_start + 1, char
        i += 1


def form_head(text: str, offset: int) -> str:
    """`(:action move` for the form opened at `offset`: the bracket and its first words."""
    words: list[str] = []
    rest = text[offset + 1: offset + 200]
    for word in rest.replace("(", " ( ").split():
        if word in "()" or word.startswith(";"):
            break
        words.append(word)
        if len(words) == 2:
            break
    return "(" + " ".join(words)


def enclosing_form(text: str, offset: int) -> str | None:
    stack: list[int] = []
    for position, _line, _column, char in scan_code(text[:offset]):
        if char == "(":
            stack.append(position)
        elif char == ")" and stack:
            stack.pop()
    return form_head(text, stack[-1]) if stack else None
