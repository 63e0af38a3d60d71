"""The lark path of the parser: the grammar's LALR parser, its syntax errors as
diagnostics, and the builder from lark's parse tree to the AST (the same AST the fast path,
`descent`, builds). `parser.parse_text` comes here for what the fast path declines."""

from __future__ import annotations

import functools
from dataclasses import dataclass
from importlib import resources

import lark
from lark import Lark, Token, Transformer, v_args

from tampddl.diagnostics import DiagnosticSink, Span, Suggestion
from tampddl.suggestions import did_you_mean
from tampddl.syntax import ast
from tampddl.syntax.scan import enclosing_form


@functools.cache
def pddl_parser() -> Lark:
    """The LALR parser, built once per process from the grammar shipped with the package."""
    text = resources.files("tampddl.grammar").joinpath("pddl.lark").read_text()
    return Lark(text, parser="lalr", propagate_positions=True, maybe_placeholders=False)


def parse_with_lark(text: str, file: str, sink: DiagnosticSink
                    ) -> list[ast.Domain | ast.Problem]:
    """The reference path: the grammar's LALR parser and the tree-to-AST builder."""
    try:
        tree = pddl_parser().parse(text)
    except lark.exceptions.UnexpectedInput as error:
        report_syntax_error(error, text, file, sink)
        return []
    builder = AstBuilder(file, sink)
    definitions = builder.transform(tree).children
    return list(definitions)


# ------------------------------------------------------------------ lark errors

TERMINAL_NAMES = {
    "LPAR": "`(`", "RPAR": "`)`", "NAME": "a name", "VARIABLE": "a variable such as `?x`",
    "NUMBER": "a number", "STRING": 'a quoted file name such as `"map.yaml"`',
    "MINUS": "`-`", "REQUIREMENT": "a requirement such as `:typing`",
    "EQUALS": "`=`", "COMPARISON": "a comparison (`<`, `<=`, `>`, `>=`)",
    "ARITH": "an operator (`+`, `*`, `/`)", "ASSIGN_OP": "`assign`, `increase`, `decrease`, ...",
    "OPTIMIZATION": "`minimize` or `maximize`", "$END": "the end of the file",
}


# Plain words the grammar reads as keywords; a `NAME_KW` terminal is the keyword `:name`.
WORD_KEYWORDS = frozenset({"DEFINE", "DOMAIN", "PROBLEM", "AND", "OR", "NOT", "IMPLY",
                           "EXISTS", "FORALL", "WHEN", "EITHER"})

# What is listed first when several things may follow: sections in the order files write
# them, then the openings of forms and words; `)` and the end of the file come last.
LIKELY_ORDER = (
    "DEFINE", "DOMAIN", "PROBLEM", "DOMAIN_KW", "REQUIREMENTS_KW", "TYPES_KW",
    "CONSTANTS_KW", "PREDICATES_KW", "FUNCTIONS_KW", "ACTION_KW", "DURATIVE_ACTION_KW",
    "DERIVED_KW", "PARAMETERS_KW", "DURATION_KW", "PRECONDITION_KW", "CONDITION_KW",
    "EFFECT_KW", "MAP_KW", "OBJECTS_KW", "INIT_KW", "GOAL_KW", "METRIC_KW", "CARRY_KW",
    "AVOID_KW", "REQUIREMENT", "LPAR", "NAME", "VARIABLE", "MINUS", "NUMBER", "STRING",
)
LAST = ("RPAR", "$END")
MAX_LISTED = 8  # more than that is no guide: the list ends with `...`


def keyword_spelling(name: str) -> str | None:
    """How the keyword terminal `name` is written (`:durative-action`); None for others."""
    if name.endswith("_KW"):
        return ":" + name[:-3].lower().replace("_", "-")
    return name.lower() if name in WORD_KEYWORDS else None


def describe_terminal(name: str) -> str:
    if name in TERMINAL_NAMES:
        return TERMINAL_NAMES[name]
    return f"`{keyword_spelling(name) or name.lower()}`"


def likeliness(name: str) -> tuple[int, str]:
    if name in LAST:
        return (len(LIKELY_ORDER) + 1 + LAST.index(name), name)
    if name in LIKELY_ORDER:
        return (LIKELY_ORDER.index(name), name)
    return (len(LIKELY_ORDER), name)


def expected_here(error: lark.exceptions.UnexpectedInput) -> list[str]:
    """The terminals that can follow in this context, most likely first. lark's own
    `expected` is the LALR state's lookahead set, which merges every context a rule is
    used in (after an action's name it offers `-`, `:avoid`, `:duration`, ...);
    `accepts()` tries each on a copy of the parser, so only what really shifts remains."""
    parser = getattr(error, "interactive_parser", None)
    names = parser.accepts() if parser is not None else set()
    if not names:  # lark could not rebuild the parser: its own, wider, set
        names = set(getattr(error, "expected", None) or getattr(error, "allowed", None) or ())
    return sorted((n for n in names if not n.startswith("__")), key=likeliness)


def describe_expected(names: list[str]) -> str:
    described = list(dict.fromkeys(describe_terminal(n) for n in names))
    if len(described) > MAX_LISTED:
        return ", ".join(described[:MAX_LISTED]) + ", ..."
    if len(described) > 1:
        return ", ".join(described[:-1]) + " or " + described[-1]
    return "".join(described)


def keyword_suggestion(word: str, span: Span, names: list[str]
                       ) -> tuple[str, tuple[Suggestion, ...]]:
    """"did you mean `:precondition`?" for a misspelled keyword, from the keywords that
    can stand here."""
    keywords = [k for k in map(keyword_spelling, names) if k is not None]
    return did_you_mean(word, span, keywords)


def report_syntax_error(error: lark.exceptions.UnexpectedInput, text: str, file: str,
                        sink: DiagnosticSink) -> None:
    where = enclosing_form(text, error.pos_in_stream or 0)
    context = f" in `{where}`" if where else ""
    if isinstance(error, lark.exceptions.UnexpectedCharacters):
        char = text[error.pos_in_stream]
        sink.add(file, Span.point(error.line, error.column), "S001",
                 f"unexpected character `{char}`{context}; expected "
                 f"{describe_expected(expected_here(error))}")
    elif isinstance(error, lark.exceptions.UnexpectedToken) and error.token.type != "$END":
        token = error.token
        span = Span(token.line, token.column, token.end_line or token.line,
                    token.end_column or token.column + len(token))
        names = expected_here(error)
        tail, suggestions = keyword_suggestion(str(token), span, names)
        if len(names) == 1:  # "expected `define`" says it already
            tail = ""
        sink.add(file, span, "S004", f"unexpected `{token}`{context}; expected "
                 f"{describe_expected(names)}{tail}", suggestions=suggestions)
    else:
        lines = text.rstrip().splitlines() or [""]
        sink.add(file, Span.point(len(lines), len(lines[-1]) + 1), "S005",
                 "unexpected end of file: a `(define ...)` form is incomplete")


# ------------------------------------------------------------------ tree to AST


def span_of(meta) -> Span:
    return Span(meta.line, meta.column, meta.end_line, meta.end_column)


def token_span(token: Token) -> Span:
    return Span(token.line, token.column, token.end_line, token.end_column)


@dataclass(frozen=True)
class TypeMarker:
    type: ast.TypeRef


@dataclass(frozen=True)
class Section:
    keyword: ast.Name
    value: object


def strip_keywords(children: list) -> list:
    """Drop keyword tokens (`and`, `:effect`, ...) but keep variables, numbers, strings."""
    kept = ("VARIABLE", "NUMBER", "STRING", "REQUIREMENT", "COMPARISON", "ARITH",
            "ASSIGN_OP", "OPTIMIZATION", "EQUALS")
    return [c for c in children if not isinstance(c, Token) or c.type in kept]


@v_args(meta=True)
class AstBuilder(Transformer):
    """Builds AST nodes bottom-up; typed lists are grouped here, reporting stray `-`."""

    def __init__(self, file: str, sink: DiagnosticSink):
        super().__init__()
        self.file = file
        self.sink = sink

    # names, types, typed lists
    def name(self, meta, children) -> ast.Name:
        return ast.Name(str(children[0]), token_span(children[0]))

    def either_type(self, meta, children) -> ast.TypeRef:
        return ast.TypeRef(tuple(strip_keywords(children)), span_of(meta), either=True)

    def type_marker(self, meta, children) -> TypeMarker:
        (type_,) = children
        if isinstance(type_, ast.Name):
            type_ = ast.TypeRef((type_,), type_.span)
        return TypeMarker(type_)

    def group_typed(self, items: list) -> tuple[ast.Typed, ...]:
        result: list[ast.Typed] = []
        pending: list[ast.Name] = []
        for item in items:
            if isinstance(item, TypeMarker):
                if not pending:
                    self.sink.add(self.file, item.type.span, "S004",
                                  "a type after `-` must follow the names it types")
                result.extend(ast.Typed(n, item.type) for n in pending)
                pending = []
            elif isinstance(item, Token):
                pending.append(ast.Name(str(item), token_span(item)))
            else:
                pending.append(item)
        result.extend(ast.Typed(n, None) for n in pending)
        return tuple(result)

    def typed_names(self, meta, children):
        return self.group_typed(children)

    def typed_vars(self, meta, children):
        return self.group_typed(children)

    # terms and numeric expressions
    def constant(self, meta, children) -> ast.Constant:
        return ast.Constant(children[0])

    def variable(self, meta, children) -> ast.Variable:
        token = children[0]
        return ast.Variable(ast.Name(str(token), token_span(token)))

    def function_term(self, meta, children) -> ast.FunctionTerm:
        name, *args = children
        parenthesized = span_of(meta) != name.span
        return ast.FunctionTerm(name, tuple(args), span_of(meta), parenthesized)

    def number(self, meta, children) -> ast.Number:
        token = children[0]
        return ast.Number(float(token), str(token), token_span(token))

    def time_tick(self, meta, children) -> ast.TimeTick:
        return ast.TimeTick(token_span(children[0]))

    def arith(self, meta, children) -> ast.Arithmetic:
        op, *args = children
        return ast.Arithmetic(str(op), tuple(args), span_of(meta))

    def arith_minus(self, meta, children) -> ast.Arithmetic:
        return ast.Arithmetic("-", tuple(children), span_of(meta))

    # goal descriptions
    def atom(self, meta, children) -> ast.Atom:
        name, *args = children
        return ast.atom(name, tuple(args), span_of(meta))

    def avoid_atom(self, meta, children) -> ast.PathAtom:
        name, *args, (carried, carry_span, obstacles, avoid_span) = children
        return ast.PathAtom(name, tuple(args), obstacles, avoid_span, span_of(meta),
                            carried, carry_span)

    def path_options(self, meta, children):
        """(carried, carry span, obstacles, avoid span) of `:carry` and `:avoid`."""
        carried, carry_span, obstacles, avoid_span = (), None, (), None
        for kind, items, span in children:
            if kind == "carry":
                carried, carry_span = items, span
            else:
                obstacles, avoid_span = items, span
        return carried, carry_span, obstacles, avoid_span

    def carry(self, meta, children):
        return "carry", tuple(strip_keywords(children)), span_of(meta)

    def avoid(self, meta, children):
        return "avoid", tuple(strip_keywords(children)), span_of(meta)

    def obstacle(self, meta, children) -> ast.Obstacle:
        movable, configuration = children
        return ast.Obstacle(movable, configuration, (), span_of(meta))

    def obstacle_forall(self, meta, children) -> ast.Obstacle:
        variables, inner = strip_keywords(children)
        return ast.obstacle_forall(variables, inner, span_of(meta))

    def obstacle_when(self, meta, children) -> ast.Obstacle:
        condition, inner = strip_keywords(children)
        return ast.obstacle_when(condition, inner, span_of(meta))

    def empty(self, meta, children):
        return None

    def gd_and(self, meta, children) -> ast.And:
        return ast.And(tuple(strip_keywords(children)), span_of(meta))

    def gd_or(self, meta, children) -> ast.Or:
        return ast.Or(tuple(strip_keywords(children)), span_of(meta))

    def gd_not(self, meta, children) -> ast.Not:
        return ast.Not(strip_keywords(children)[0], span_of(meta))

    def gd_imply(self, meta, children) -> ast.Imply:
        left, right = strip_keywords(children)
        return ast.Imply(left, right, span_of(meta))

    def gd_exists(self, meta, children) -> ast.Quantified:
        variables, body = strip_keywords(children)
        return ast.Quantified("exists", variables, body, span_of(meta))

    def gd_forall(self, meta, children) -> ast.Quantified:
        variables, body = strip_keywords(children)
        return ast.Quantified("forall", variables, body, span_of(meta))

    def gd_timed(self, meta, children) -> ast.Timed:
        specifier, part = children
        return ast.Timed(time_of(specifier), part, span_of(meta))

    def gd_compare(self, meta, children) -> ast.Comparison:
        op, left, right = children
        return ast.Comparison(str(op), left, right, span_of(meta))

    # effects
    def eff_and(self, meta, children) -> ast.AndEffect:
        parts = [wrap_effect(c) for c in strip_keywords(children)]
        return ast.AndEffect(tuple(parts), span_of(meta))

    def eff_forall(self, meta, children) -> ast.ForallEffect:
        variables, body = strip_keywords(children)
        return ast.ForallEffect(variables, wrap_effect(body), span_of(meta))

    def eff_when(self, meta, children) -> ast.WhenEffect:
        condition, body = strip_keywords(children)
        return ast.WhenEffect(condition, wrap_effect(body), span_of(meta))

    def eff_not(self, meta, children) -> ast.DeleteEffect:
        return ast.DeleteEffect(strip_keywords(children)[0], span_of(meta))

    def eff_numeric(self, meta, children) -> ast.NumericEffect:
        op, head, value = children
        return ast.NumericEffect(str(op).lower(), head, value, span_of(meta))

    def eff_timed(self, meta, children) -> ast.TimedEffect:
        specifier, body = children
        return ast.TimedEffect(time_of(specifier), wrap_effect(body), span_of(meta))

    # domain
    def requirements(self, meta, children) -> Section:
        keyword, *reqs = children
        items = tuple(ast.Requirement(str(r), token_span(r)) for r in reqs)
        return Section(keyword_name(keyword), items)

    def types_def(self, meta, children) -> Section:
        return Section(keyword_name(children[0]), children[1])

    constants_def = types_def
    objects_def = types_def

    def predicate_skeleton(self, meta, children) -> ast.Signature:
        name, parameters = children
        return ast.Signature(name, parameters, span_of(meta))

    function_skeleton = predicate_skeleton

    def predicates_def(self, meta, children) -> Section:
        keyword, *signatures = children
        return Section(keyword_name(keyword), tuple(signatures))

    def functions_def(self, meta, children) -> Section:
        return Section(keyword_name(children[0]), children[1])

    def function_items(self, meta, children) -> tuple[ast.Signature, ...]:
        """`(f ?x) (g) - number (h) - t` types every skeleton before each marker."""
        result: list[ast.Signature] = []
        pending: list[ast.Signature] = []
        for item in children:
            if isinstance(item, TypeMarker):
                if not pending:
                    self.sink.add(self.file, item.type.span, "S004",
                                  "a function type after `-` must follow a function")
                result.extend(ast.Signature(s.name, s.parameters, s.span, item.type)
                              for s in pending)
                pending = []
            else:
                pending.append(item)
        result.extend(pending)
        return tuple(result)

    def parameters(self, meta, children) -> Section:
        return Section(keyword_name(children[0]), children[1])

    def precondition(self, meta, children) -> Section:
        return Section(keyword_name(children[0]), children[1] if len(children) > 1 else None)

    effect_part = precondition

    def action_def(self, meta, children) -> ast.Action:
        _keyword, name, *sections = children
        values = section_values(sections)
        effect = values.get(":effect")
        return ast.Action(
            name=name,
            parameters=values.get(":parameters", ()),
            precondition=values.get(":precondition"),
            effect=wrap_effect(effect) if effect is not None else None,
            span=span_of(meta),
            sections=tuple(s.keyword for s in sections),
        )

    duration_part = precondition
    condition_part = precondition

    def durative_action_def(self, meta, children) -> ast.DurativeAction:
        _keyword, name, *sections = children
        values = section_values(sections)
        effect = values.get(":effect")
        return ast.DurativeAction(
            name=name, parameters=values.get(":parameters", ()),
            duration=values.get(":duration"), condition=values.get(":condition"),
            effect=wrap_effect(effect) if effect is not None else None,
            span=span_of(meta), sections=tuple(s.keyword for s in sections))

    def derived_def(self, meta, children) -> Section:
        keyword, name, variables, body = children
        head = ast.Signature(name, variables, name.span)
        return Section(keyword_name(keyword), ast.Derived(head, body, span_of(meta)))

    def domain(self, meta, children) -> ast.Domain:
        name, *sections = strip_keywords(children)
        grouped = group_sections(sections)
        return ast.Domain(
            name=name, file=self.file, span=span_of(meta),
            requirements=grouped.first(":requirements", ()),
            types=grouped.all(":types"), constants=grouped.all(":constants"),
            predicates=grouped.all(":predicates"), functions=grouped.all(":functions"),
            actions=tuple(s for s in sections
                          if isinstance(s, (ast.Action, ast.DurativeAction))),
            derived=tuple(s.value for s in sections
                          if isinstance(s, Section) and s.keyword.key == ":derived"),
            sections=grouped.keywords,
        )

    # problem
    def problem_domain(self, meta, children) -> Section:
        return Section(keyword_name(children[0]), children[1])

    def init_def(self, meta, children) -> Section:
        keyword, *elements = children
        return Section(keyword_name(keyword), tuple(elements))

    def init_not(self, meta, children) -> ast.InitNot:
        return ast.InitNot(strip_keywords(children)[0], span_of(meta))

    def init_assign(self, meta, children) -> ast.InitAssign:
        _equals, head, value = children
        return ast.InitAssign(head, value, span_of(meta))

    def init_timed(self, meta, children) -> ast.TimedInit:
        _at, time, element = children
        number = ast.Number(float(time), str(time), token_span(time))
        return ast.TimedInit(number, element, span_of(meta))

    def timed_change(self, meta, children) -> ast.InitAssign:
        _op, head, value = children
        return ast.InitAssign(head, value, span_of(meta))

    def goal_def(self, meta, children) -> Section:
        return Section(keyword_name(children[0]), children[1] if len(children) > 1 else None)

    def metric_def(self, meta, children) -> Section:
        keyword, direction, expression = children
        metric = ast.Metric(str(direction).lower(), expression, span_of(meta))
        return Section(keyword_name(keyword), metric)

    def map_def(self, meta, children) -> Section:
        keyword, string = children
        return Section(keyword_name(keyword), ast.MapRef(str(string)[1:-1], token_span(string)))

    def problem(self, meta, children) -> ast.Problem:
        name, *sections = strip_keywords(children)
        grouped = group_sections(sections)
        return ast.Problem(
            name=name, file=self.file, span=span_of(meta),
            domain_name=grouped.first(":domain"),
            requirements=grouped.first(":requirements", ()),
            objects=grouped.all(":objects"), init=grouped.all(":init"),
            goal=grouped.first(":goal"), metric=grouped.first(":metric"),
            map=grouped.first(":map"), sections=grouped.keywords,
        )


def time_of(specifier: Token) -> str:
    """`at start`, `at end`, `over all` (any spacing or case) as start, end, all."""
    return str(specifier).split()[-1].lower()


def keyword_name(token: Token) -> ast.Name:
    return ast.Name(str(token), token_span(token))


def section_values(sections: list[Section]) -> dict[str, object]:
    """An action's sections by keyword; the first of a repeated one counts."""
    values: dict[str, object] = {}
    for section in sections:
        values.setdefault(section.keyword.key, section.value)
    return values


def wrap_effect(node):
    """An atom in effect position is an add effect."""
    return ast.AddEffect(node) if isinstance(node, ast.Atom) else node


@dataclass
class GroupedSections:
    sections: list[Section]

    @property
    def keywords(self) -> tuple[ast.Name, ...]:
        return tuple(s.keyword for s in self.sections)

    def first(self, key: str, default=None):
        for section in self.sections:
            if section.keyword.key == key:
                return section.value
        return default

    def all(self, key: str) -> tuple:
        """Concatenate repeated sections; the checker reports the repetition itself."""
        values: list = []
        for section in self.sections:
            if section.keyword.key == key:
                values.extend(section.value)
        return tuple(values)


def group_sections(items: list) -> GroupedSections:
    return GroupedSections([s for s in items if isinstance(s, Section)])
