"""The task planners tampddl can solve with: what each is, whether it is installed (and
what to install otherwise), what it takes, whether it proves unsolvability, whether it is
optimal; and the choice `solve` makes among them (the default, the fallbacks, the one-line
refusals).

What a planner takes comes from its UP engine's `supported_kind()` where the engine is
installed, never from a list written here; PDDLStream has no UP engine, and its limits are
those of `tampddl.lower.pddlstream` (docs/pddlstream.md). Whether a planner proves
unsolvability is what its engine returns on a problem without plans: Fast Downward (both
configurations), ENHSP (all three) and Kairos return UNSOLVABLE_PROVEN, which the meta-engine turns
into exit code 11; Tamer returns UNSOLVABLE_INCOMPLETELY, TAMPEST's horizon is a bound,
PDDLStream's "no plan" and an external planner's missing plan file are not proofs.

This module imports only the standard library at its top: UP's engines are imported, and z3
and PySAT looked for (never imported), inside the functions that need them. (Its package,
`tampddl.solve`, registers the `tamp` meta-engine with UP's factory when first imported,
which loads UP and its engines.)
"""

from __future__ import annotations

import importlib.util
import shutil
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

DEFAULT_PLANNER = "tamer"  # fastest of the three on the examples: docs/solving.md
# when the default cannot take a problem (Tamer has no type hierarchies), in this order
FALLBACK_PLANNERS = ("fast-downward", "enhsp")

# how a planner runs: a UP oneshot engine under the meta-engine, TAMPEST (Algorithm 3),
# PDDLStream on the converted problem, or an IPC planner binary (`--planner-cmd`)
UP, TAMPEST, PDDLSTREAM, EXTERNAL = "up", "tampest", "pddlstream", "external"

# what a planner takes, each the UP features any of which shows it
CAPABILITIES = {
    "classical": ("ACTION_BASED",),
    "numeric fluents": ("INT_FLUENTS", "REAL_FLUENTS"),
    "temporal": ("CONTINUOUS_TIME", "DISCRETE_TIME"),
    "conditional effects": ("CONDITIONAL_EFFECTS",),
    "action costs": ("ACTIONS_COST",),
}


@dataclass(frozen=True)
class Planner:
    """One task planner `solve` can be asked for."""

    name: str  # as `--planner` takes it (`external`: `--planner-cmd`)
    description: str  # one line
    runs: str  # UP, TAMPEST, PDDLSTREAM or EXTERNAL
    proves_unsolvable: bool  # a proof the meta-engine can return as exit code 11
    optimal: bool | None  # optimal plans of the problem it is given; None: up to the binary
    install: str  # what to install when it is missing
    engine: str | None = None  # its UP engine's name in the factory (what it takes)
    needs_java: bool = False
    modules: tuple[str, ...] = ()  # Python modules it needs importable
    stated: frozenset[str] | None = None  # what it takes, where no UP engine says it
    algorithms: tuple[str, ...] = ()  # `--planner pddlstream:ALGORITHM`

    @property
    def usage(self) -> str:
        if self.runs == EXTERNAL:
            return "--planner-cmd 'PLANNER {domain} {problem} {plan}'"
        if self.algorithms:
            return f"--planner {self.name}[:{'|'.join(self.algorithms)}]"
        return f"--planner {self.name}"

    def missing(self) -> str | None:
        """Why it cannot run here (with what to install), or None when it can. An external
        planner is whatever binary `--planner-cmd` names: never missing."""
        if self.runs == PDDLSTREAM:
            from tampddl.solve.pddlstream_run import missing_pddlstream

            return missing_pddlstream()
        absent = [m for m in self.modules if importlib.util.find_spec(m) is None]
        if absent:
            return f"{', '.join(absent)} not importable; {self.install}"
        if self.engine is not None and not engine_installed(self.engine):
            return f"its UP engine `{self.engine}` is not installed; {self.install}"
        if self.needs_java and shutil.which("java") is None:
            return f"`java` is not on PATH; {self.install}"
        return None

    def capabilities(self) -> frozenset[str] | None:
        """What it takes (keys of CAPABILITIES), from its UP engine's `supported_kind()`;
        None when that is unknown (the engine is not installed, or an external binary)."""
        if self.stated is not None:
            return self.stated
        if self.engine is None or not engine_installed(self.engine):
            return None
        from unified_planning.environment import get_environment

        features = get_environment().factory.engine(self.engine).supported_kind().features
        return capabilities_of(features)


def capabilities_of(features) -> frozenset[str]:
    return frozenset(name for name, shown_by in CAPABILITIES.items()
                     if any(feature in features for feature in shown_by))


ENHSP_INSTALL = "pip install up-enhsp, and Java 17 (`java` on PATH)"
FAST_DOWNWARD_INSTALL = "pip install up-fast-downward"

PLANNERS = (
    Planner("tamer", "Tamer: heuristic search on h_add (up-tamer); ignores action costs", UP,
            proves_unsolvable=False, optimal=False, install="pip install up-tamer",
            engine="tamer"),
    Planner("kairos", "Kairos: temporal and numeric planning (up-kairos)", UP,
            proves_unsolvable=True, optimal=False, install="pip install up-kairos",
            engine="kairos"),
    Planner("enhsp", "ENHSP: numeric heuristic search, GBFS on h_add (Java)", UP,
            proves_unsolvable=True, optimal=False, install=ENHSP_INSTALL, engine="enhsp",
            needs_java=True),
    Planner("enhsp-any", "ENHSP's anytime engine; as a oneshot planner it runs as enhsp "
            "(Java)", UP, proves_unsolvable=True, optimal=False, install=ENHSP_INSTALL,
            engine="enhsp-any", needs_java=True),
    Planner("enhsp-opt", "ENHSP, optimal: WA* on h_rmax (Java)", UP,
            proves_unsolvable=True, optimal=True, install=ENHSP_INSTALL, engine="enhsp-opt",
            needs_java=True),
    Planner("fast-downward", "Fast Downward, lama-first, on the grounded problem", UP,
            proves_unsolvable=True, optimal=False, install=FAST_DOWNWARD_INSTALL,
            engine="fast-downward"),
    Planner("fast-downward-opt", "Fast Downward, optimal: A* on LM-cut, on the grounded "
            "problem", UP, proves_unsolvable=True, optimal=True,
            install=FAST_DOWNWARD_INSTALL, engine="fast-downward-opt"),
    Planner("tampest", "TAMPEST: incremental SAT/SMT planning up to a horizon (Algorithm 3)",
            TAMPEST, proves_unsolvable=False, optimal=False,
            install="pip install z3-solver python-sat", engine="tampest", modules=("z3", "pysat")),
    Planner("pddlstream", "PDDLStream on the converted problem, in a process of its own",
            PDDLSTREAM, proves_unsolvable=False, optimal=False,
            install="make pddlstream, and PDDLSTREAM_HOME (docs/pddlstream.md)",
            stated=frozenset({"classical", "conditional effects", "action costs"}),
            algorithms=("adaptive", "incremental", "focused", "binding")),
    Planner("external", "any IPC planner binary, on the plain PDDL of `convert --to pddl`",
            EXTERNAL, proves_unsolvable=False, optimal=None,
            install="a planner binary, given with --planner-cmd"),
)
BY_NAME = {planner.name: planner for planner in PLANNERS}
# the planners `solve --planner` takes by their UP engine's name
SHORT_NAMES = {planner.name for planner in PLANNERS if planner.runs == UP}


def planner(name: str) -> Planner:
    return BY_NAME[name]


@lru_cache(maxsize=1)
def metric_features() -> frozenset[str]:
    """A planner that ignores the metric still finds valid plans (Tamer ignores action
    costs): these features never make a planner refuse a problem."""
    from unified_planning.model.problem_kind import FEATURES

    return frozenset(FEATURES["QUALITY_METRICS"]) | frozenset(FEATURES["ACTIONS_COST_KIND"])


def engine_installed(name: str) -> bool:
    from unified_planning.environment import get_environment

    return name in get_environment().factory.engines


def installed_short_names() -> set[str]:
    from unified_planning.environment import get_environment

    return SHORT_NAMES & set(get_environment().factory.engines)


def inner_planner(name: str) -> str:
    """`tamp[enhsp]` and `enhsp` both name ENHSP as the task planner."""
    if name.startswith("tamp[") and name.endswith("]"):
        return name[5:-1]
    return name


def make_planner(name: str, command: str | None = None, horizon: int | None = None,
                 solver: str = "auto"):
    """(the planner `solve` runs, "") for `--planner NAME` (or `--planner-cmd COMMAND`), or
    (None, why not) in one line."""
    from tampddl.solve.external import ExternalPlanner, PlannerCommandError, check_command
    from tampddl.solve.task_planner import TaskPlanner

    if command:
        try:
            check_command(command)
        except PlannerCommandError as error:
            return None, str(error)
        return ExternalPlanner(command), ""
    if name == "tampest":
        from tampddl.solve.tampest import DEFAULT_HORIZON, TampestPlanner

        return TampestPlanner(horizon or DEFAULT_HORIZON, solver), ""
    if not engine_installed(inner_planner(name)):
        return None, (f"unknown planner `{name}`; installed: tampest, "
                      + ", ".join(sorted(installed_short_names())))
    return TaskPlanner(inner_planner(name)), ""


def refusal(planner, kinds: PlannerKinds) -> str | None:
    """Why a UP task planner cannot take the problem, in one line, with the installed
    planners that can; None when it can (or is not a UP planner)."""
    from tampddl.solve.task_planner import TaskPlanner

    if kinds.temporal and not isinstance(planner, TaskPlanner):
        return (f"{getattr(planner, 'name', 'this planner')} plans sequentially and this "
                "problem needs a temporal planner (durative actions, timed initial "
                f"literals); planners that can: {', '.join(kinds.temporal_planners())}")
    if not isinstance(planner, TaskPlanner):
        return None
    missing = kinds.missing(planner.name)
    if not missing:
        return None
    able = [name for name in sorted(installed_short_names()) if not kinds.missing(name)]
    if kinds.temporal and TIME_FEATURES & set(missing):
        return (f"{planner.name} is a sequential planner and this problem needs a temporal "
                "one (durative actions, timed initial literals); planners that can: "
                + (", ".join(able) or "none installed"))
    made = " (made by compiling its object fluents away, too many to compile away in turn)" \
        if "CONDITIONAL_EFFECTS" in missing and kinds.conditional_effects_made() else ""
    return (f"{planner.name} cannot take this problem: it does not support "
            f"{', '.join(missing)}{made}; " + (f"planners that can: {', '.join(able)}" if able
                                               else "no installed planner can"))


def fallback(kinds: PlannerKinds):
    """(the first of FALLBACK_PLANNERS that takes the problem, the line that says so), or
    (None, "")."""
    from tampddl.solve.task_planner import TaskPlanner

    for name in FALLBACK_PLANNERS:
        if engine_installed(name) and not kinds.missing(name):
            return TaskPlanner(name), (
                f"the default planner, {DEFAULT_PLANNER}, does not support "
                f"{', '.join(kinds.missing(DEFAULT_PLANNER))}; solving with {name} instead")
    return None, ""


def default_choice(kinds: PlannerKinds) -> tuple[str | None, str]:
    """What `solve` without `--planner` does: (the planner it runs, the line it says so on
    standard error, or ""), or (None, its refusal)."""
    chosen, error = make_planner(DEFAULT_PLANNER)
    if chosen is None:
        return None, error
    refused = refusal(chosen, kinds)
    if not refused:
        return DEFAULT_PLANNER, ""
    replacement, note = fallback(kinds)
    if replacement is not None:
        return replacement.name, note
    return None, refused


SEQUENTIAL = "plans sequentially; the problem needs a temporal planner"
TIME_FEATURES = {"CONTINUOUS_TIME", "DISCRETE_TIME", "INTERMEDIATE_CONDITIONS_AND_EFFECTS",
                 "TIMED_EFFECTS", "TIMED_GOALS", "DURATION_INEQUALITIES",
                 "STATIC_FLUENTS_IN_DURATIONS", "FLUENTS_IN_DURATIONS"}
EXTERNAL_FIT = "up to the binary: it is given the grounded problem as plain PDDL"


@dataclass(frozen=True)
class Fit:
    """Whether `solve --planner NAME` takes one problem."""

    planner: Planner
    fits: bool | None  # None: not known here (an external binary)
    why_not: tuple[str, ...] = ()  # what in the problem it cannot take
    missing: str | None = None  # why it is not installed, with what to install
    note: str = ""  # what it makes of the problem when it takes it


def fits(task, kinds: PlannerKinds) -> list[Fit]:
    """For each planner, whether it takes `task` (checked; `kinds` of its UP problem lowered
    with `define_costs=True`, as `solve` lowers it) and why not: not installed, a UP
    feature its engine lacks, a temporal task for a sequential engine, what PDDLStream's
    conversion cannot express."""
    return [fit(planner, kinds, task) for planner in PLANNERS]


def fit(planner: Planner, kinds: PlannerKinds, task) -> Fit:
    if planner.runs == EXTERNAL:
        return Fit(planner, False, (SEQUENTIAL,)) if kinds.temporal else \
            Fit(planner, None, note=EXTERNAL_FIT)
    why = []
    missing = planner.missing()
    if kinds.temporal and planner.runs == TAMPEST:
        why.append(SEQUENTIAL)
    elif planner.runs == PDDLSTREAM:
        why.extend(pddlstream_limits(task))
    elif engine_installed(planner.engine):
        lacks = (kinds.missing(planner.engine) if planner.runs == UP
                 else kinds.missing_as_given(planner.engine))
        if kinds.temporal and TIME_FEATURES & set(lacks):
            why.append(SEQUENTIAL)
        elif lacks:
            why.append(f"does not support {', '.join(lacks)}"
                       + ("" if planner.runs == UP else
                          " (`solve` does not check this before it runs it)"))
    note = ""
    if not why and not missing and planner.engine is not None:
        from unified_planning.environment import get_environment
        from unified_planning.model.problem_kind import FEATURES

        engine = get_environment().factory.engine(planner.engine)
        lacking = (kinds.abstract.kind.features & metric_features()) \
            - engine.supported_kind().features
        metrics = sorted(lacking & set(FEATURES["QUALITY_METRICS"]))
        if metrics:
            note = f"ignores the metric ({', '.join(metrics)}); its plans stay valid"
        elif lacking:
            note = (f"its engine does not declare {', '.join(sorted(lacking))}; `solve` "
                    "runs it all the same")
    return Fit(planner, not why and not missing, tuple(why), missing, note)


def temporal_abstract(problem):
    """The temporal task planner's first problem; the problem itself when the temporal
    meta-engine refuses it (it says why when it runs)."""
    from tampddl.abstraction.problem import Refinements
    from tampddl.abstraction.temporal import (Durations, Exclusions, TemporalAbstraction,
                                              TemporalRefusal)

    try:
        return TemporalAbstraction(problem).for_planner(Refinements(), Durations(),
                                                        Exclusions())[0]
    except TemporalRefusal:
        return problem


def pddlstream_limits(task) -> list[str]:
    """What PDDLStream's conversion cannot express (L002), the first of it with where."""
    from tampddl.lower.pddlstream import lower_to_pddlstream
    from tampddl.lower.up import LoweringError

    try:
        lower_to_pddlstream(task)
    except LoweringError as error:
        found = error.sink.items
        if not found:
            return ["its conversion fails"]
        first = found[0]
        where = Path(first.file).name + (f":{first.span.line}:{first.span.column}"
                                         if first.span is not None else "")
        more = f" (and {len(found) - 1} more L002)" if len(found) > 1 else ""
        return [f"its conversion cannot express this: {first.code} at {where}: "
                f"{first.message}{more}"]
    return []


class PlannerKinds:
    """The abstract problem's kind, and its kind once object fluents are compiled away (as
    TaskPlanner does for planners without them), each computed once, when first asked."""

    def __init__(self, problem):
        self.problem = problem
        self._abstract = None
        self._compiled = None
        self._without_conditional = None

    @property
    def temporal(self) -> bool:
        from tampddl.abstraction.temporal import is_temporal

        return is_temporal(self.problem)

    def temporal_planners(self) -> list[str]:
        return [name for name in sorted(installed_short_names()) if not self.missing(name)]

    @property
    def abstract(self):
        if self._abstract is None:
            from tampddl.abstraction.problem import Refinements, abstract_problem

            if self.temporal:
                self._abstract = temporal_abstract(self.problem)
            else:
                self._abstract = abstract_problem(self.problem, Refinements())
        return self._abstract

    def compiled(self):
        if self._compiled is None:
            self._compiled = self.compiled_kind(conditional_effects=True)
        return self._compiled

    def compiled_without_conditional_effects(self):
        """The kind once conditional effects are compiled away too (as TaskPlanner does for
        planners without them, where few enough)."""
        if self._without_conditional is None:
            self._without_conditional = self.compiled_kind(conditional_effects=False)
        return self._without_conditional

    def compiled_kind(self, conditional_effects: bool):
        from unified_planning.exceptions import UPException

        from tampddl.solve.task_planner import TaskPlanner

        try:
            return TaskPlanner("").compile(self.abstract, conditional_effects)[0].kind
        except UPException:
            return self.abstract.kind

    def missing(self, name: str) -> list[str]:
        """What the UP engine `name` lacks for the problem, as given or with object fluents
        (and, for an engine without them, conditional effects) compiled away, metric
        features aside; [] when it takes it."""
        from unified_planning.environment import get_environment

        engine = get_environment().factory.engine(name)
        if engine.supports(self.abstract.kind) or engine.supports(self.compiled()):
            return []
        kind = self.compiled()
        if kind.has_conditional_effects() and not engine.supported_kind().has_conditional_effects():
            kind = self.compiled_without_conditional_effects()
            if engine.supports(kind):
                return []
        return sorted(kind.features - engine.supported_kind().features - metric_features())

    def conditional_effects_made(self) -> bool:
        """Whether compiling object fluents away made conditional effects the problem as
        written does not have (and there were too many of them to compile away)."""
        return self.compiled().has_conditional_effects() \
            and not self.abstract.kind.has_conditional_effects()

    def missing_as_given(self, name: str) -> list[str]:
        """What the UP engine `name` lacks for the abstract problem as it is (TAMPEST
        compiles nothing away), metric features aside."""
        from unified_planning.environment import get_environment

        engine = get_environment().factory.engine(name)
        return sorted(self.abstract.kind.features - engine.supported_kind().features
                      - metric_features())
