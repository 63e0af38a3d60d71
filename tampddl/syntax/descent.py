"""The fast path of the parser: one regex scan and recursive descent straight to the AST.

It follows `grammar/pddl.lark` rule by rule and builds the nodes (and spans) the lark path
builds, but it only answers when it is sure: anything it does not accept as written
(a syntax error, a token lark would split differently, a stray `-` in a typed list, very
deep nesting) makes `parse` return None, and the lark parser, which stays the reference,
reads the file and reports what is wrong. tests/test_descent.py checks both give the same.
"""

from __future__ import annotations

import gc
import re
from collections.abc import Iterator
from contextlib import contextmanager

from tampddl.diagnostics import Span
from tampddl.syntax import ast

Token = tuple[str, int, int]  # text, line, column (1-based, as lark counts them)

# Per line: brackets, a string, a comment, or a word (anything up to a delimiter). A lone
# `"` is a token too, so that nothing but lark's whitespace is ever skipped. Most lines
# have no comment: those are read without the comment alternative and its test.
TOKEN = re.compile(r'[()]|[^ \t\f\r();"]+|"[^"]*"|;.*|"')
UNCOMMENTED_TOKEN = re.compile(r'[()]|[^ \t\f\r();"]+|"[^"]*"|"')
NAME = re.compile(r"[a-zA-Z_][a-zA-Z0-9_\-]*").fullmatch
VARIABLE = re.compile(r"\?[a-zA-Z_][a-zA-Z0-9_\-]*").fullmatch
NUMBER = re.compile(r"-?[0-9]+(\.[0-9]+)?([eE][-+]?[0-9]+)?").fullmatch
REQUIREMENT = re.compile(r":[a-zA-Z][a-zA-Z0-9_\-]*").fullmatch

COMPARISONS = frozenset({"<=", ">=", "<", ">", "="})
ASSIGN_OPS = frozenset({"assign", "increase", "decrease", "scale-up", "scale-down"})
ARITH = frozenset({"+", "*", "/"})
# Nesting of formulas, effects and terms above which lark and the bracket check decide
# (the bracket check reports more than MAX_DEPTH open brackets; this leaves room for the
# few levels of `define` and sections around them).
MAX_NESTING = 100
# Tokens are read a window at a time, not all at once (the list of every token of a large
# problem was as large as its AST). Between two elements of a list (sections, `:init`
# atoms, conjuncts, typed names) the descent has at least this many tokens ahead; an
# element longer than that (none in the corpus) is left to lark.
WINDOW = 1 << 14


class Unsure(Exception):
    """The text is not one the fast path accepts: let the lark parser read it."""


def tokenize(text: str) -> list[Token]:
    return [token for chunk in token_chunks(text) for token in chunk]


def token_chunks(text: str) -> Iterator[list[Token]]:
    """The tokens of `text`, in lists of at least WINDOW tokens (but the last)."""
    tokens: list[Token] = []
    append = tokens.append
    plain, commented = UNCOMMENTED_TOKEN.finditer, TOKEN.finditer
    for number, line in enumerate(text.split("\n"), 1):
        if ";" in line:
            for match in commented(line):
                word = match[0]
                if word[0] != ";":
                    append((word, number, match.start() + 1))
        else:
            for match in plain(line):
                append((match[0], number, match.start() + 1))
        if len(tokens) >= WINDOW:
            yield tokens
            tokens = []
            append = tokens.append
    yield tokens


def parse(text: str, file: str) -> list[ast.Domain | ast.Problem] | None:
    """All `define` forms of the text, or None when lark should parse it instead."""
    with collection_paused():
        try:
            descent = Descent(token_chunks(text), file)
            return descent.definitions() if descent.tokens else None
        except (Unsure, IndexError, RecursionError):
            return None


@contextmanager
def collection_paused() -> Iterator[None]:
    """No cyclic garbage collection inside: the tokens, the AST and the checker's task
    hold no cycles, and collecting while they grow only rescans them (more than half of
    the parse time on large files). At the end, what was made meanwhile goes to the
    oldest generation unscanned (freeze, then unfreeze): one collection of all of it when
    collection resumes cost a twentieth of `load`, for no garbage. A cycle made meanwhile
    is collected by the next full collection."""
    collecting = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if collecting:
            gc.freeze()
            gc.unfreeze()
            gc.enable()


# Names and spans are most of what the parser allocates: names and terms are words that
# hold their line and column (no span object), spans of forms are named tuples made by
# tuple.__new__ without a call to their constructor, and nodes are slotted classes whose
# slots are filled in place (equal to what their constructors make).
new = object.__new__
new_tuple = tuple.__new__
Name, TightAtom, Constant, Variable = ast.Name, ast.TightAtom, ast.Constant, ast.Variable


def make_span(line: int, column: int, end_line: int, end_column: int) -> Span:
    return new_tuple(Span, (line, column, end_line, end_column))


def make_name(text: str, key: str, line: int, column: int) -> ast.Name:
    name = new(Name)
    name.text = text
    name.key = key
    name.line = line
    name.column = column
    return name


# What a word is, decided once per spelling
OTHER, IS_NAME, IS_VARIABLE = 0, ast.NAME_WORD, ast.VARIABLE_WORD


def spelled(text: str) -> tuple[str, str, int, ast.Spelling]:
    """A word's text, its lower-cased key (the same string when it is lower-case already,
    as most PDDL is), whether it is a name, a variable or neither, and its spelling in a
    tight atom."""
    key = text.lower()
    kind = (IS_NAME if NAME(text) is not None else
            IS_VARIABLE if VARIABLE(text) is not None else OTHER)
    key = text if key == text else key
    return text, key, kind, ast.spelling(text, key)


def word_span(token: Token) -> Span:
    text, line, column = token
    return new_tuple(Span, (line, column, line, column + len(text)))


def form_span(opened: Token, closed: Token) -> Span:
    return new_tuple(Span, (opened[1], opened[2], closed[1], closed[2] + 1))


def wrap_effect(node):
    """An atom in effect position is an add effect (as the lark builder does)."""
    return ast.AddEffect(node) if isinstance(node, ast.Atom) else node


class Descent:
    """Recursive descent over the token list; each method consumes one grammar rule."""

    def __init__(self, chunks: Iterator[list[Token]], file: str):
        self.chunks = chunks
        self.tokens = next(chunks)  # the window: tokens[pos] is the next one
        self.pos = 0
        self.refill_at = len(self.tokens) - WINDOW  # read ahead when pos reaches this
        self.file = file
        self.nesting = 0
        # each spelling once: `spelled(word)`, its strings shared by every name written so
        self.spellings: dict[str, tuple[str, str, int, ast.Spelling]] = {}

    def word_name(self, token: Token, kind: int = OTHER) -> ast.Name:
        """The name a word token stands for; Unsure unless the word is of `kind` (any
        word for OTHER). Inlined where it is hottest: `term`."""
        word, line, column = token
        known = self.spellings.get(word)
        if known is None:
            known = self.spellings[word] = spelled(word)
        text, key, is_kind, _spelling = known
        if kind and is_kind != kind:
            raise Unsure
        name = new(Name)
        name.text = text
        name.key = key
        name.line = line
        name.column = column
        return name

    # ------------------------------------------------------------ tokens

    def read_ahead(self) -> bool:
        """Called between the elements of a list once pos reaches refill_at: drop the
        tokens read (but the last) and read the next chunk. True, for the loops' tests."""
        tokens = self.tokens
        chunk = next(self.chunks, None)
        if not chunk:
            self.refill_at = len(tokens) + 1  # the end of the text is in the window
            return True
        del tokens[:max(self.pos - 1, 0)]
        self.pos = min(self.pos, 1)
        tokens.extend(chunk)
        self.refill_at = len(tokens) - WINDOW
        return True

    def more(self) -> bool:
        """Between two elements of a list: whether another one follows (not `)`)."""
        if self.pos >= self.refill_at:
            self.read_ahead()
        return self.tokens[self.pos][0] != ")"

    def take(self) -> Token:
        token = self.tokens[self.pos]
        self.pos += 1
        return token

    def peek(self) -> str:
        return self.tokens[self.pos][0]

    def open(self) -> Token:
        token = self.tokens[self.pos]
        self.pos += 1
        if token[0] != "(":
            raise Unsure
        return token

    def close(self) -> Token:
        token = self.tokens[self.pos]
        self.pos += 1
        if token[0] != ")":
            raise Unsure
        return token

    def keyword(self, *words: str) -> ast.Name:
        name = self.word_name(self.take())
        if name.key not in words:
            raise Unsure
        return name

    def name(self) -> ast.Name:
        token = self.tokens[self.pos]
        self.pos += 1
        return self.word_name(token, IS_NAME)

    def variable(self) -> ast.Name:
        return self.word_name(self.take(), IS_VARIABLE)

    def deeper(self) -> None:
        self.nesting += 1
        if self.nesting > MAX_NESTING:
            raise Unsure

    # ------------------------------------------------------------ definitions

    def definitions(self) -> list[ast.Domain | ast.Problem]:
        found = []
        while (self.pos < self.refill_at or self.read_ahead()) and self.pos < len(self.tokens):
            opened = self.open()
            self.keyword("define")
            self.open()
            kind = self.keyword("domain", "problem").key
            name = self.name()
            self.close()
            items = []
            while self.more():
                items.append(self.domain_item() if kind == "domain" else self.problem_item())
            span = form_span(opened, self.close())
            build = build_domain if kind == "domain" else build_problem
            found.append(build(name, self.file, span, items))
        return found

    def domain_item(self):
        opened = self.open()
        key = self.peek().lower()
        if key == ":action":
            return self.action(opened)
        keyword = self.keyword(":requirements", ":types", ":constants", ":predicates",
                               ":functions", ":derived")
        if key == ":requirements":
            return keyword, self.requirements()
        if key in (":types", ":constants"):
            value = self.typed_list(self.name)
        elif key == ":predicates":
            value = self.signatures()
        elif key == ":functions":
            value = self.function_items()
        else:
            value = self.derived(opened)
        self.close()
        return keyword, value

    def problem_item(self):
        opened = self.open()
        key = self.peek().lower()
        keyword = self.keyword(":domain", ":requirements", ":objects", ":init", ":goal",
                               ":metric", ":map")
        if key == ":requirements":
            return keyword, self.requirements()
        if key == ":domain":
            value = self.name()
        elif key == ":objects":
            value = self.typed_list(self.name)
        elif key == ":init":
            value = self.init()
        elif key == ":goal":
            value = self.gd_or_empty()
        elif key == ":metric":
            direction = self.keyword("minimize", "maximize").key
            expression = self.f_exp()
            return keyword, ast.Metric(direction, expression, form_span(opened, self.close()))
        else:
            token = self.take()
            if token[0][0] != '"' or len(token[0]) < 2:
                raise Unsure
            value = ast.MapRef(token[0][1:-1], word_span(token))
        self.close()
        return keyword, value

    def requirements(self) -> tuple[ast.Requirement, ...]:
        found = []
        while self.peek() != ")":
            token = self.take()
            if REQUIREMENT(token[0]) is None:
                raise Unsure
            found.append(ast.Requirement(token[0], word_span(token)))
        self.close()
        return tuple(found)

    def action(self, opened: Token) -> ast.Action:
        self.take()  # `:action`
        name = self.name()
        keywords: list[ast.Name] = []
        values: dict[str, object] = {}
        while self.peek() != ")":
            keyword = self.keyword(":parameters", ":precondition", ":effect")
            if keyword.key == ":parameters":
                self.open()
                value = self.typed_list(self.variable)
                self.close()
            elif keyword.key == ":precondition":
                value = self.gd_or_empty()
            else:
                value = self.effect_or_empty()
            keywords.append(keyword)
            values.setdefault(keyword.key, value)
        effect = values.get(":effect")
        return ast.Action(
            name=name, parameters=values.get(":parameters", ()),
            precondition=values.get(":precondition"),
            effect=wrap_effect(effect) if effect is not None else None,
            span=form_span(opened, self.close()), sections=tuple(keywords))

    def derived(self, opened: Token) -> ast.Derived:
        self.open()
        name = self.name()
        variables = self.typed_list(self.variable)
        self.close()
        body = self.gd()
        head = ast.Signature(name, variables, name.span)
        return ast.Derived(head, body, form_span(opened, self.tokens[self.pos]))

    # ------------------------------------------------------------ typed lists

    def typed_list(self, item) -> tuple[ast.Typed, ...]:
        """`a b - t c`: names (or variables) grouped before each `- TYPE`, up to `)`."""
        result: list[ast.Typed] = []
        pending: list[ast.Name] = []
        while True:
            if self.pos >= self.refill_at:
                self.read_ahead()
            text = self.peek()
            if text == ")":
                break
            if text[0] == "-":
                if not pending:  # lark's builder reports this one
                    raise Unsure
                type_ = self.type_marker()
                result.extend(ast.Typed(n, type_) for n in pending)
                pending = []
            else:
                pending.append(item())
        result.extend(ast.Typed(n, None) for n in pending)
        return tuple(result)

    def type_marker(self) -> ast.TypeRef:
        """`- t`, `- (either t u)`, or `-t` written as one word (lark reads `-` and `t`)."""
        text, line, column = self.take()
        if text != "-":
            if NAME(text, 1) is None:
                raise Unsure
            span = make_span(line, column + 1, line, column + len(text))
            return ast.TypeRef((make_name(*spelled(text[1:])[:2], line, column + 1),), span)
        if self.peek() != "(":
            name = self.name()
            return ast.TypeRef((name,), name.span)
        opened = self.open()
        self.keyword("either")
        names = [self.name()]
        while self.peek() != ")":
            names.append(self.name())
        return ast.TypeRef(tuple(names), form_span(opened, self.close()), either=True)

    def signatures(self) -> tuple[ast.Signature, ...]:
        found = []
        while self.more():
            found.append(self.signature())
        return tuple(found)

    def signature(self) -> ast.Signature:
        opened = self.open()
        name = self.name()
        parameters = self.typed_list(self.variable)
        return ast.Signature(name, parameters, form_span(opened, self.close()))

    def function_items(self) -> tuple[ast.Signature, ...]:
        """`(f ?x) (g) - number (h)` types every skeleton before each marker."""
        result: list[ast.Signature] = []
        pending: list[ast.Signature] = []
        while self.peek() != ")":
            if self.peek()[0] == "-":
                if not pending:  # lark's builder reports this one
                    raise Unsure
                type_ = self.type_marker()
                result.extend(ast.Signature(s.name, s.parameters, s.span, type_)
                              for s in pending)
                pending = []
            else:
                pending.append(self.signature())
        result.extend(pending)
        return tuple(result)

    # ------------------------------------------------------------ goal descriptions

    def empty(self) -> bool:
        """Consume `()`, which a precondition, an effect or a goal may be, when it is there."""
        if self.peek() == "(" and self.tokens[self.pos + 1][0] == ")":
            self.pos += 2
            return True
        return False

    def compound(self, form, opened: Token):
        """A form under its keyword (`and`, `forall`, `increase`, ...), one level deeper."""
        self.deeper()
        self.pos += 1
        node = form(self, opened)
        self.nesting -= 1
        return node

    def gd_or_empty(self):
        return None if self.empty() else self.gd()

    def gd(self):
        return self.form(GD_FORMS)

    def form(self, forms: dict):
        """A formula or an effect: a keyword form of `forms`, or an atom (maybe `:avoid`)."""
        opened = self.open()
        form = forms.get(self.peek().lower())
        if form is not None:
            return self.compound(form, opened)
        return self.atom(opened, avoid=True)

    def gd_list(self, opened: Token, node):
        parts = []
        while self.more():
            parts.append(self.gd())
        return node(tuple(parts), form_span(opened, self.close()))

    def gd_and(self, opened: Token) -> ast.And:
        return self.gd_list(opened, ast.And)

    def gd_or(self, opened: Token) -> ast.Or:
        return self.gd_list(opened, ast.Or)

    def gd_not(self, opened: Token) -> ast.Not:
        part = self.gd()
        return ast.Not(part, form_span(opened, self.close()))

    def gd_imply(self, opened: Token) -> ast.Imply:
        left = self.gd()
        right = self.gd()
        return ast.Imply(left, right, form_span(opened, self.close()))

    def quantified(self, opened: Token) -> ast.Quantified:
        kind = self.tokens[self.pos - 1][0].lower()
        variables = self.bracketed_variables()
        body = self.gd()
        return ast.Quantified(kind, variables, body, form_span(opened, self.close()))

    def bracketed_variables(self) -> tuple[ast.Typed, ...]:
        self.open()
        variables = self.typed_list(self.variable)
        self.close()
        return variables

    def comparison(self, opened: Token) -> ast.Comparison:
        op = self.tokens[self.pos - 1][0]
        left = self.f_exp()
        right = self.f_exp()
        return ast.Comparison(op, left, right, form_span(opened, self.close()))

    def atom(self, opened: Token, avoid: bool = False):
        """`(NAME TERM*)`, or with `avoid` also `(NAME TERM* [:carry (TERM*)] [:avoid
        OBSTACLE*])`."""
        tight = self.tight_atom(opened)
        if tight is not None:
            return tight
        name = self.name()
        args = []
        tokens = self.tokens
        while True:
            text = tokens[self.pos][0]  # (peek() inlined)
            if text == ")":
                return ast.SpacedAtom(name, tuple(args), form_span(opened, self.take()))
            if avoid and text[0] == ":" and text.lower() in (":avoid", ":carry"):
                return self.path_atom(opened, name, tuple(args))
            args.append(self.term())

    def tight_atom(self, opened: Token) -> ast.TightAtom | None:
        """The atom when it is written tight (`ast.TightAtom`: one line, one column between
        words, names and variables only), without making its names; else None, nothing read.
        Most of a large problem is such atoms."""
        tokens, spellings, pos = self.tokens, self.spellings, self.pos
        _, line, place = opened
        place += 1
        words = []
        while True:
            word, word_line, column = tokens[pos]
            if word == ")":  # against the last word
                if word_line != line or column != place - 1 or not words:
                    return None
                break
            if word_line != line or column != place:
                return None
            known = spellings.get(word)
            if known is None:
                known = spellings[word] = spelled(word)
            if known[2] != IS_NAME and (known[2] != IS_VARIABLE or not words):
                return None
            words.append(known[3])
            place += len(word) + 1
            pos += 1
        self.pos = pos + 1
        atom = new(TightAtom)
        atom.words = tuple(words)
        atom.line = line
        atom.column = opened[2]
        return atom

    def path_atom(self, opened: Token, name: ast.Name, args: tuple) -> ast.PathAtom:
        carried, carry_span = self.carry() if self.peek().lower() == ":carry" else ((), None)
        obstacles, avoid_span = self.avoid() if self.peek().lower() == ":avoid" else ((), None)
        return ast.PathAtom(name, args, obstacles, avoid_span, form_span(opened, self.close()),
                            carried, carry_span)

    def carry(self) -> tuple[tuple, Span]:
        """`:carry (TERM*)`: the terms and the span from the keyword to the `)`."""
        keyword = self.take()
        self.open()
        carried = []
        while self.more():
            carried.append(self.term())
        closed = self.close()
        return tuple(carried), make_span(keyword[1], keyword[2], closed[1], closed[2] + 1)

    def avoid(self) -> tuple[tuple, Span]:
        """`:avoid OBSTACLE*`: the obstacles and the span from the keyword to the last."""
        keyword = self.take()
        obstacles = []
        end = word_span(keyword)
        while self.peek() != ")":
            obstacles.append(self.obstacle())
            end = obstacles[-1].span
        return tuple(obstacles), make_span(keyword[1], keyword[2], end.end_line,
                                           end.end_column)

    def obstacle(self) -> ast.Obstacle:
        """`(TERM TERM)`, `(forall (VARS) OBSTACLE)` or `(when GD OBSTACLE)`."""
        opened = self.open()
        keyword = self.peek().lower()
        if keyword not in ("forall", "when"):
            movable = self.term()
            configuration = self.term()
            return ast.Obstacle(movable, configuration, (), form_span(opened, self.close()))
        self.deeper()
        self.pos += 1
        if keyword == "forall":
            variables = self.bracketed_variables()
            node = ast.obstacle_forall(variables, self.obstacle(), form_span(opened, self.close()))
        else:
            condition = self.gd()
            node = ast.obstacle_when(condition, self.obstacle(), form_span(opened, self.close()))
        self.nesting -= 1
        return node

    # ------------------------------------------------------------ terms and numbers

    def term(self):
        # take() and word_name() inlined: terms are most of the tokens
        token = self.tokens[self.pos]
        self.pos += 1
        word, line, column = token
        if word == "(":
            return self.function_term(token)
        known = self.spellings.get(word)
        if known is None:
            known = self.spellings[word] = spelled(word)
        text, key, kind, _spelling = known
        if kind == IS_NAME:
            leaf = new(Constant)
        elif kind == IS_VARIABLE:
            leaf = new(Variable)
        else:
            raise Unsure
        leaf.text = text
        leaf.key = key
        leaf.line = line
        leaf.column = column
        return leaf

    def function_term(self, opened: Token) -> ast.FunctionTerm:
        self.deeper()
        name = self.name()
        args = []
        while self.peek() != ")":
            args.append(self.term())
        self.nesting -= 1
        return ast.FunctionTerm(name, tuple(args), form_span(opened, self.take()))

    def f_head(self) -> ast.FunctionTerm:
        if self.peek() == "(":
            return self.function_term(self.take())
        name = self.name()
        return ast.FunctionTerm(name, (), name.span, parenthesized=False)

    def f_exp(self):
        text = self.peek()
        if text == "(":
            opened = self.take()
            op = self.peek()
            if op in ARITH or op == "-":
                return self.arithmetic(opened)
            return self.function_term(opened)
        if NUMBER(text) is not None:
            token = self.take()
            return ast.Number(float(text), text, word_span(token))
        return self.term()

    def arithmetic(self, opened: Token) -> ast.Arithmetic:
        self.deeper()
        op = self.take()[0]
        args = [self.f_exp()]
        while self.peek() != ")":
            args.append(self.f_exp())
        self.nesting -= 1
        return ast.Arithmetic(op, tuple(args), form_span(opened, self.take()))

    # ------------------------------------------------------------ effects

    def effect_or_empty(self):
        return None if self.empty() else self.effect()

    def effect(self):
        return self.form(EFFECT_FORMS)

    def eff_and(self, opened: Token) -> ast.AndEffect:
        parts = []
        while self.more():
            parts.append(wrap_effect(self.effect()))
        return ast.AndEffect(tuple(parts), form_span(opened, self.close()))

    def eff_forall(self, opened: Token) -> ast.ForallEffect:
        variables = self.bracketed_variables()
        body = wrap_effect(self.effect())
        return ast.ForallEffect(variables, body, form_span(opened, self.close()))

    def eff_when(self, opened: Token) -> ast.WhenEffect:
        condition = self.gd()
        body = wrap_effect(self.effect())
        return ast.WhenEffect(condition, body, form_span(opened, self.close()))

    def eff_not(self, opened: Token) -> ast.DeleteEffect:
        atom = self.atom(self.open())
        return ast.DeleteEffect(atom, form_span(opened, self.close()))

    def numeric_effect(self, opened: Token) -> ast.NumericEffect:
        op = self.tokens[self.pos - 1][0].lower()
        head = self.f_head()
        value = self.f_exp()
        return ast.NumericEffect(op, head, value, form_span(opened, self.close()))

    # ------------------------------------------------------------ problems

    def init(self) -> tuple:
        elements = []
        while self.more():
            opened = self.open()
            key = self.tokens[self.pos][0]
            if key == "not" or key.lower() == "not":
                self.pos += 1
                atom = self.atom(self.open())
                elements.append(ast.InitNot(atom, form_span(opened, self.close())))
            elif key == "=":
                self.pos += 1
                head = self.f_head()
                value = self.f_exp()
                elements.append(ast.InitAssign(head, value, form_span(opened, self.close())))
            else:
                elements.append(self.atom(opened))
        return tuple(elements)


GD_FORMS = {"and": Descent.gd_and, "or": Descent.gd_or, "not": Descent.gd_not,
            "imply": Descent.gd_imply, "exists": Descent.quantified,
            "forall": Descent.quantified, **{op: Descent.comparison for op in COMPARISONS}}
EFFECT_FORMS = {"and": Descent.eff_and, "forall": Descent.eff_forall,
                "when": Descent.eff_when, "not": Descent.eff_not,
                **{op: Descent.numeric_effect for op in ASSIGN_OPS}}


# ------------------------------------------------------------ sections to definitions


def build_domain(name: ast.Name, file: str, span: Span, items: list) -> ast.Domain:
    sections = [item for item in items if isinstance(item, tuple)]
    return ast.Domain(
        name=name, file=file, span=span,
        requirements=first(sections, ":requirements", ()),
        types=joined(sections, ":types"), constants=joined(sections, ":constants"),
        predicates=joined(sections, ":predicates"), functions=joined(sections, ":functions"),
        actions=tuple(item for item in items if isinstance(item, ast.Action)),
        derived=tuple(value for keyword, value in sections if keyword.key == ":derived"),
        sections=tuple(keyword for keyword, _value in sections))


def build_problem(name: ast.Name, file: str, span: Span, sections: list) -> ast.Problem:
    return ast.Problem(
        name=name, file=file, span=span, domain_name=first(sections, ":domain"),
        requirements=first(sections, ":requirements", ()),
        objects=joined(sections, ":objects"), init=joined(sections, ":init"),
        goal=first(sections, ":goal"), metric=first(sections, ":metric"),
        map=first(sections, ":map"), sections=tuple(keyword for keyword, _value in sections))


def first(sections: list[tuple[ast.Name, object]], key: str, default=None):
    return next((value for keyword, value in sections if keyword.key == key), default)


def joined(sections: list[tuple[ast.Name, object]], key: str) -> tuple:
    """Repeated sections concatenated; the checker reports the repetition itself."""
    return tuple(item for keyword, value in sections if keyword.key == key for item in value)
