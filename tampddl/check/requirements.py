"""PDDL requirements: which are known, what each implies, and which constructs need them."""

from __future__ import annotations

from dataclasses import dataclass, field

from tampddl.diagnostics import DiagnosticSink, Span

IMPLIES: dict[str, tuple[str, ...]] = {
    ":adl": (":strips", ":typing", ":negative-preconditions", ":disjunctive-preconditions",
             ":equality", ":quantified-preconditions", ":conditional-effects"),
    ":quantified-preconditions": (":existential-preconditions", ":universal-preconditions"),
    ":fluents": (":numeric-fluents", ":object-fluents"),
}

KNOWN = frozenset({
    ":strips", ":typing", ":negative-preconditions", ":disjunctive-preconditions",
    ":equality", ":existential-preconditions", ":universal-preconditions",
    ":quantified-preconditions", ":conditional-effects", ":fluents", ":numeric-fluents",
    ":object-fluents", ":adl", ":action-costs", ":derived-predicates",
    ":motion-constraints", ":durative-actions", ":duration-inequalities",
    ":timed-initial-literals", ":continuous-effects",
    # accepted so that real domains load; their constructs are rejected where used
    ":timed-initial-effects", ":preferences", ":constraints", ":goal-utilities",
    ":domain-axioms", ":expression-evaluation",
})

# A construct and the requirements that allow it (any one of them).
NEEDS: dict[str, tuple[str, ...]] = {
    "typing": (":typing",),
    "either": (":typing",),
    "negative-preconditions": (":negative-preconditions",),
    "disjunctive-preconditions": (":disjunctive-preconditions",),
    "equality": (":equality",),
    "existential-preconditions": (":existential-preconditions",),
    "universal-preconditions": (":universal-preconditions",),
    "conditional-effects": (":conditional-effects",),
    "numeric-fluents": (":numeric-fluents", ":action-costs"),
    "object-fluents": (":object-fluents",),
    "action-costs": (":action-costs", ":numeric-fluents"),
    "derived-predicates": (":derived-predicates",),
    "motion-constraints": (":motion-constraints",),
    "durative-actions": (":durative-actions",),
    "duration-inequalities": (":duration-inequalities",),
    "timed-initial-literals": (":timed-initial-literals",),
    "continuous-effects": (":continuous-effects",),
}

# Requirements whose omission changes how the file is read: an error, not a warning.
STRICT = frozenset({"motion-constraints", "object-fluents"})


def closure(declared: set[str]) -> frozenset[str]:
    result = set(declared)
    frontier = list(declared)
    while frontier:
        for implied in IMPLIES.get(frontier.pop(), ()):
            if implied not in result:
                result.add(implied)
                frontier.append(implied)
    return frozenset(result)


@dataclass
class FeatureLog:
    """The first use of each construct, reported once if its requirement is missing."""

    first_use: dict[str, Span | None] = field(default_factory=dict)

    def use(self, feature: str, span: Span | None, detail: str | None = None) -> None:
        if feature == "numeric-fluents" and detail == "total-cost":
            feature = "action-costs"
        self.first_use.setdefault(feature, span)

    def report(self, declared: frozenset[str], file: str, sink: DiagnosticSink) -> None:
        for feature, span in self.first_use.items():
            if any(r in declared for r in NEEDS[feature]):
                continue
            wanted = NEEDS[feature][0]
            if feature in STRICT:
                sink.add(file, span, "R001",
                         f"this needs the requirement `{wanted}`, which is not declared")
            else:
                sink.add(file, span, "R003", f"this uses `{wanted}` without declaring it "
                         "(accepted, as most planners do)")
