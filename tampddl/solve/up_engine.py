"""The meta-engine as a real UP MetaEngine: `OneshotPlanner(name="tamp[enhsp]")`.

`register()` adds `tamp` to UP's factory, which then offers `tamp[<engine>]` for every
installed oneshot planner that can take the abstract (motion-free) problem, directly or once
object fluents are compiled away. The plan's motion actions carry their paths
(`ActionInstance.motion_paths`).
"""

from __future__ import annotations

from typing import IO, Callable, Optional, Type

import unified_planning as up
from unified_planning.engines import (
    Engine, LogLevel, LogMessage, OptimalityGuarantee, PlanGenerationResult,
    PlanGenerationResultStatus as Status,
)
from unified_planning.engines.meta_engine import MetaEngine
from unified_planning.engines.mixins.oneshot_planner import OneshotPlannerMixin
from unified_planning.model import ProblemKind
from unified_planning.model import tamp
from unified_planning.model.problem_kind_versioning import LATEST_PROBLEM_KIND_VERSION
from unified_planning.plans import ActionInstance, SequentialPlan

from tampddl.solve.meta import meta_solve
from tampddl.solve.result import Outcome, SolveResult
from tampddl.solve.task_planner import TaskPlanner

STATUS = {Outcome.SOLVED: Status.SOLVED_SATISFICING, Outcome.UNSOLVABLE: Status.UNSOLVABLE_PROVEN,
          Outcome.UNSOLVED: Status.UNSOLVABLE_INCOMPLETELY,
          Outcome.TIMEOUT: Status.TIMEOUT, Outcome.UNSUPPORTED: Status.UNSUPPORTED_PROBLEM,
          Outcome.ERROR: Status.INTERNAL_ERROR}


def register(environment=None) -> None:
    factory = up.environment.get_environment(environment).factory
    if "tamp" not in factory._meta_engines:  # the factory has no public membership test
        factory.add_meta_engine("tamp", __name__, "TampMetaEngine")
    if "tampest" not in factory.engines:
        factory.add_engine("tampest", __name__, "TampestEngine")


def register_kairos(environment=None) -> None:
    """Kairos, a temporal planner, registers itself only when asked (`up_kairos.register`);
    absent, the registry says how to install it."""
    try:
        import up_kairos
    except ImportError:
        return
    up_kairos.register(up.environment.get_environment(environment))


class TampMetaEngine(MetaEngine, OneshotPlannerMixin):
    """Algorithms 1 and 2 over the wrapped engine; options through `params`."""

    def __init__(self, *args, refinements: str = "all", motion_planner: str | None = None,
                 motion_timeout: float = 1.0, seed: int = 0, **kwargs):
        MetaEngine.__init__(self, *args, **kwargs)
        OneshotPlannerMixin.__init__(self)
        self.refinements, self.motion_planner = refinements, motion_planner
        self.motion_timeout, self.seed = motion_timeout, seed
        self.last_result: SolveResult | None = None

    @property
    def name(self) -> str:
        return f"tamp[{self.engine.name}]"

    @staticmethod
    def satisfies(optimality_guarantee: OptimalityGuarantee) -> bool:
        return optimality_guarantee == OptimalityGuarantee.SATISFICING

    @staticmethod
    def is_compatible_engine(engine: Type[Engine]) -> bool:
        kind = ProblemKind({"ACTION_BASED", "FLAT_TYPING"}, version=LATEST_PROBLEM_KIND_VERSION)
        return engine.is_oneshot_planner() and engine.supports(kind)  # type: ignore

    @staticmethod
    def _supported_kind(engine: Type[Engine]) -> ProblemKind:
        """What the engine takes, plus motion and the object fluents compiled away for it."""
        kind = ProblemKind(engine.supported_kind().features, version=LATEST_PROBLEM_KIND_VERSION)
        kind.set_problem_class("TAMP")
        kind.set_fluents_type("OBJECT_FLUENTS")
        kind.set_effects_kind("FLUENTS_IN_OBJECT_ASSIGNMENTS")
        kind.set_conditions_kind("EQUALITIES")
        kind.set_conditions_kind("DISJUNCTIVE_CONDITIONS")
        kind.set_conditions_kind("NEGATIVE_CONDITIONS")
        return kind

    @staticmethod
    def _supports(problem_kind: ProblemKind, engine: Type[Engine]) -> bool:
        return problem_kind <= TampMetaEngine._supported_kind(engine)

    def _solve(self, problem: "up.model.AbstractProblem",
               heuristic: Optional[Callable] = None, timeout: Optional[float] = None,
               output_stream: Optional[IO[str]] = None) -> PlanGenerationResult:
        from tampddl.solve.motion_oracle import UpMotionOracle

        oracle = UpMotionOracle(problem, self.motion_planner, self.refinements, self.seed)
        planner = TaskPlanner(self.engine.name, engine=self.engine)
        result = meta_solve(problem, planner, oracle, timeout, self.motion_timeout)
        self.last_result = result
        plan = with_motion_paths(problem, result) if result.plan is not None else None
        return PlanGenerationResult(STATUS[result.outcome], plan, self.name,
                                    metrics=statistics_metrics(result),
                                    log_messages=log_messages(result))


def with_motion_paths(problem, result: SolveResult) -> SequentialPlan:
    """The plan over `problem`'s own actions, each motion action with its paths."""
    actions = []
    for step, instance in enumerate(result.plan.actions):
        action = problem.action(instance.action.name)
        constraints = list(getattr(action, "motion_constraints", ()) or ())
        paths = result.paths.get(step, [])
        motion_paths = {c: as_up_path(p) for c, p in zip(constraints, paths)} or None
        actions.append(ActionInstance(action, instance.actual_parameters,
                                      motion_paths=motion_paths))
    return SequentialPlan(actions, problem.environment)


def as_up_path(poses) -> tamp.Path:
    if len(poses[0]) == 7:
        return tamp.path.SE3Path([tuple(p) for p in poses])
    return tamp.path.SE2Path([tuple(p) for p in poses])


def statistics_metrics(result: SolveResult) -> dict[str, str]:
    return {name: str(value) for name, value in vars(result.statistics).items()}


def log_messages(result: SolveResult) -> list[LogMessage]:
    """Why the run ended as it did: the proof that no plan exists, line by line (the whole
    `NoPlanProof` is the engine's `last_result.proof`), or the run's message."""
    lines = result.proof.lines() if result.proof is not None else \
        [result.message] if result.message else []
    return [LogMessage(LogLevel.INFO, line) for line in lines]


class TampestEngine(Engine, OneshotPlannerMixin):
    """TAMPEST (Algorithm 3) as a UP oneshot planner: `OneshotPlanner(name="tampest")`."""

    def __init__(self, refinements: str = "all", motion_planner: str | None = None,
                 motion_timeout: float = 1.0, seed: int = 0, horizon: int | None = None):
        Engine.__init__(self)
        OneshotPlannerMixin.__init__(self)
        from tampddl.solve.tampest import DEFAULT_HORIZON

        self.refinements, self.motion_planner = refinements, motion_planner
        self.motion_timeout, self.seed = motion_timeout, seed
        self.horizon = horizon or DEFAULT_HORIZON
        self.last_result: SolveResult | None = None

    @property
    def name(self) -> str:
        return "tampest"

    @staticmethod
    def satisfies(optimality_guarantee: OptimalityGuarantee) -> bool:
        return optimality_guarantee == OptimalityGuarantee.SATISFICING

    @staticmethod
    def supported_kind() -> ProblemKind:
        kind = ProblemKind(version=LATEST_PROBLEM_KIND_VERSION)
        kind.set_problem_class("ACTION_BASED")
        kind.set_problem_class("TAMP")
        kind.set_typing("FLAT_TYPING")
        kind.set_typing("HIERARCHICAL_TYPING")
        kind.set_fluents_type("OBJECT_FLUENTS")
        kind.set_fluents_type("INT_FLUENTS")
        kind.set_fluents_type("REAL_FLUENTS")
        kind.set_numbers("BOUNDED_TYPES")
        kind.set_problem_type("SIMPLE_NUMERIC_PLANNING")
        kind.set_problem_type("GENERAL_NUMERIC_PLANNING")
        for condition in ("NEGATIVE_CONDITIONS", "DISJUNCTIVE_CONDITIONS", "EQUALITIES",
                          "EXISTENTIAL_CONDITIONS", "UNIVERSAL_CONDITIONS"):
            kind.set_conditions_kind(condition)
        for effect in ("INCREASE_EFFECTS", "DECREASE_EFFECTS", "FLUENTS_IN_OBJECT_ASSIGNMENTS",
                       "FLUENTS_IN_NUMERIC_ASSIGNMENTS", "FLUENTS_IN_BOOLEAN_ASSIGNMENTS",
                       "STATIC_FLUENTS_IN_OBJECT_ASSIGNMENTS",
                       "STATIC_FLUENTS_IN_NUMERIC_ASSIGNMENTS",
                       "STATIC_FLUENTS_IN_BOOLEAN_ASSIGNMENTS"):
            kind.set_effects_kind(effect)
        return kind

    @staticmethod
    def supports(problem_kind: ProblemKind) -> bool:
        return problem_kind <= TampestEngine.supported_kind()

    def _solve(self, problem: "up.model.AbstractProblem",
               heuristic: Optional[Callable] = None, timeout: Optional[float] = None,
               output_stream: Optional[IO[str]] = None) -> PlanGenerationResult:
        from tampddl.solve.motion_oracle import UpMotionOracle
        from tampddl.solve.tampest.search import tampest_solve

        oracle = UpMotionOracle(problem, self.motion_planner, self.refinements, self.seed)
        result = tampest_solve(problem, oracle, timeout, self.motion_timeout, self.horizon)
        self.last_result = result
        plan = with_motion_paths(problem, result) if result.plan is not None else None
        return PlanGenerationResult(STATUS[result.outcome], plan, self.name,
                                    metrics=statistics_metrics(result),
                                    log_messages=log_messages(result))