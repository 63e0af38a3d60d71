"""`tampddl solve DOMAIN PROBLEM`: front end, meta-engine in a child process, validation,
outputs, and a final summary line that Downward Lab's parsers read."""

from __future__ import annotations

import argparse
import sys
import warnings
from pathlib import Path

from tampddl import outputs, plan_files
from tampddl.commands import progress
from tampddl.commands.child import Interrupted, run_in_child
from tampddl.exit_codes import EXIT_INPUT_ERROR, EXIT_INTERNAL_ERROR, signalled
from tampddl.processes import GRACE, command_seconds
from tampddl.solve.pddlstream_run import parse_planner
from tampddl.solve.planners import (
    DEFAULT_PLANNER, FALLBACK_PLANNERS, PlannerKinds, fallback, make_planner, refusal,
)
from tampddl.solve.result import Outcome, RunReport, Statistics

TAMPEST_SOLVERS = ("auto", "sat", "z3")  # `Tampest.new_steps`; named here, not imported:
# importing the solvers (z3, PySAT) would slow every command's start


def add_parser(commands, help_line: str) -> None:
    solve = commands.add_parser("solve", help=help_line)
    solve.add_argument("domain", type=Path, help="domain file")
    solve.add_argument("problem", type=Path, help="problem file")
    solve.add_argument("--planner", default=None,
                       help="task planner: tamer, enhsp, fast-downward, any tamp[ENGINE], or "
                       "tampest (the incremental SMT planner), or pddlstream[:ALGORITHM] "
                       "(PDDLStream on the converted problem; adaptive, incremental, focused, "
                       "binding; docs/pddlstream.md) "
                       f"(default: {DEFAULT_PLANNER}, or the first of "
                       f"{', '.join(FALLBACK_PLANNERS)} that takes the problem when it cannot)")
    solve.add_argument("--planner-cmd", help="an IPC planner binary instead: "
                       "'PLANNER {domain} {problem} {plan}'")
    solve.add_argument("--motion-planner", default="auto",
                       help="OMPL planner, e.g. rrtconnect, rrt, rrtstar, prm, kpiece1 "
                       "(default: auto, RRTConnect or RRT for Dubins cars)")
    solve.add_argument("--refinements", choices=["all", "reachable", "obstacles", "none"],
                       default="all",
                       help="what a failed motion teaches the task planner: all (the region "
                       "reached and the obstacles hit), reachable (every obstacle), obstacles "
                       "(the target only), none (default: all; docs/solving.md)")
    solve.add_argument("--motion-proofs", choices=["on", "off"], default="on",
                       help="prove impossible 2D motions from the map before any search, and "
                       "reuse paths across obstacle placements (default: on; off: the "
                       "paper's exact behaviour)")
    solve.add_argument("--motion-projection", choices=["on", "off"], default="on",
                       help="3D worlds that are prisms over a 2D layout: prove impossible "
                       "motions and route long ones on the 2D projection, with --motion-proofs "
                       "on (default: on; off: SE(3) search only; docs/motion.md)")
    solve.add_argument("--timeout", type=float, default=300.0,
                       help="wall-clock limit of the whole run in seconds (default: 300)")
    solve.add_argument("--max-draws", type=positive_count, default=None, metavar="N",
                       help="a manifest's regions: when a solve ends without a plan that "
                       "more draws could give, draw twice as many and solve again, up to N "
                       "per region (default: 4 times each region's count; docs/solving.md)")
    solve.add_argument("--motion-timeout", type=float, default=1.0,
                       help="first time limit of one motion query in seconds (default: 1)")
    solve.add_argument("--seed", type=int, default=0,
                       help="seeds OMPL before every motion query: the same seed, the same "
                       "plan and paths (default: 0)")
    solve.add_argument("--horizon", type=int, default=None,
                       help="--planner tampest: the largest number of steps (default: 100)")
    solve.add_argument("--tampest-solver", choices=TAMPEST_SOLVERS, default="auto",
                       help="--planner tampest: the solver of its encoding; auto: the SAT "
                       "solver (Glucose) where every changing fluent is finite, z3 else "
                       "(default: auto; docs/solving.md)")
    solve.add_argument("--plan-file", type=Path, help="write the plan (IPC format)")
    solve.add_argument("--paths-file", type=Path, help="write the motion paths (JSON)")
    solve.add_argument("--stats-file", type=Path, help="write statistics (JSON)")
    solve.add_argument("--render", type=Path,
                       help="write a picture of the plan with its paths: FILE.png (where it "
                       "ends) or FILE.gif (step by step, along the paths; a temporal plan "
                       "on its clock, a frame every 0.5 s of plan time)")
    solve.add_argument("--gantt", type=Path, metavar="FILE.png",
                       help="a temporal problem: write the plan's Gantt chart, a row per "
                       "movable moved, the makespan marked")
    solve.add_argument("--explain", type=Path, nargs="?", const=STANDARD_ERROR, metavar="FILE",
                       help="after the run, whatever its outcome, say on standard error why it "
                       "ended so: the proof that no plan exists; or what the run learned, the "
                       "last abstract plan, the motion that broke it and where the time went. "
                       "FILE.png also draws it on the map (the fixed map's parts of free space, "
                       "the walls between them, the last plan's motions), FILE.json also "
                       "writes it as JSON (docs/solving.md)")
    progress.add_options(solve)
    solve.add_argument("--force", action="store_true",
                       help="replace output files that already exist")
    solve.set_defaults(run=run)


def positive_count(text: str) -> int:
    if not text.strip().isdigit() or int(text) < 1:
        raise argparse.ArgumentTypeError(f"not a positive whole number: {text!r}")
    return int(text)


def run(args: argparse.Namespace) -> int:
    unwritable = outputs_problem(args)
    if unwritable:
        print(f"tampddl: {unwritable}", file=sys.stderr)
        return finish(RunReport(Outcome.ERROR, message="input error"), EXIT_INPUT_ERROR)
    loaded = load_and_lower(args)
    if isinstance(loaded, int):
        return loaded
    task, lowered = loaded
    if getattr(args, "gantt", None) is not None and not task.is_temporal:
        reason = (f"tampddl: --gantt {args.gantt}: {args.problem} is not a temporal problem; "
                  "its plans are sequential, without times to chart")
        return finish(RunReport(Outcome.ERROR, message="input error"), EXIT_INPUT_ERROR, reason)
    chosen = args.planner is not None
    args.planner = args.planner or DEFAULT_PLANNER
    algorithm = None if args.planner_cmd else parse_planner(args.planner)
    if algorithm is not None:
        failure = pddlstream_failure(algorithm)
        if failure:
            return finish(RunReport(Outcome.ERROR, message=failure), EXIT_INPUT_ERROR,
                          f"tampddl: {failure}")
        return solve_drawing_more(args, task, lowered, lambda task, lowered:
                                  solve_with_pddlstream(args, task, lowered, algorithm))
    planner = chosen_planner(args, lowered, chosen)
    if isinstance(planner, int):
        return planner
    return solve_drawing_more(args, task, lowered, lambda task, lowered:
                              solve_with_engine(args, task, lowered, planner))


def load_and_lower(args, draws: dict[str, int] | None = None, first: bool = True):
    """The task and its lowering, or the exit code of an input error (said on stderr).
    ``draws``: that many draws per manifest region (a later round of `draws.py`), whose
    warnings the first round said already."""
    from tampddl.frontend import load
    from tampddl.lower.up import LoweringError, lower_to_up
    from tampddl.report.formatters import format_text

    draw_count = None if draws is None else (lambda region: draws[region.name])
    result = load(args.domain, [args.problem], draw_count=draw_count)
    if result.diagnostics and (first or result.has_errors):
        sys.stderr.write(format_text(result.diagnostics))
    if result.has_errors or not result.tasks:
        return finish(RunReport(Outcome.ERROR, message="input error"), EXIT_INPUT_ERROR)
    task = result.tasks[0]
    try:
        return task, lower_to_up(task, define_costs=True)
    except LoweringError as error:
        sys.stderr.write(format_text(error.sink.items))
        return finish(RunReport(Outcome.ERROR, message="input error"), EXIT_INPUT_ERROR)


def chosen_planner(args, lowered, chosen: bool):
    """The task planner that takes the problem (a fallback when none was chosen), or the
    exit code of a refusal."""
    planner, error = make_planner(args.planner, args.planner_cmd,
                                  getattr(args, "horizon", None),
                                  getattr(args, "tampest_solver", "auto"))
    if planner is None:
        print(f"tampddl: {error}", file=sys.stderr)
        return EXIT_INPUT_ERROR
    kinds = PlannerKinds(lowered.problem)
    refused = refusal(planner, kinds)
    if refused and not chosen and not args.planner_cmd:
        replacement, note = fallback(kinds)
        if replacement is not None:
            print(f"tampddl: {note}", file=sys.stderr)
            planner, refused, args.planner = replacement, "", replacement.name
    if refused:
        print(f"tampddl: {refused}", file=sys.stderr)
        return finish(RunReport(Outcome.UNSUPPORTED), EXIT_INPUT_ERROR)
    return planner


def solve_drawing_more(args, task, lowered, solve_one) -> int:
    """Solve; while a manifest region's draws may be why no plan came and time is left,
    draw more and solve again (`draws.py`); then the outputs of the last round."""
    from tampddl.commands.draws import (
        counts_phrase, draw_rounds, draws_phrase, honest_ending, stuck,
    )

    rounds = draw_rounds(task.manifest, getattr(args, "max_draws", None))
    args.draw_record = rounds.record() if rounds is not None else {}
    report = solve_one(task, lowered)
    while (rounds is not None and isinstance(report, RunReport) and stuck(report)
           and rounds.can_draw_more() and solver_budget(args) > 0):
        asked = rounds.more()
        print(f"tampddl: no plan with {draws_phrase(rounds.drawn)}; drawing "
              f"{counts_phrase(asked)}", file=sys.stderr)
        reloaded = load_and_lower(args, asked, first=False)
        if isinstance(reloaded, int):
            return reloaded
        task, lowered = reloaded
        rounds.advance(asked, task.manifest)
        args.draw_record = rounds.record()
        report = solve_one(task, lowered)
    if isinstance(report, int):
        return report
    if rounds is not None and stuck(report):
        report = honest_ending(report, rounds)
        if report.proof is not None:  # said before the proof's lines, which end the output
            print(f"tampddl: {report.message}", file=sys.stderr)
    workspace = task.manifest.workspace if task.manifest is not None else None
    return report_and_write(args, task, lowered, workspace, report)


def solve_with_engine(args, task, lowered, planner) -> RunReport | int:
    """The meta-engine or TAMPEST in a forked child: its report, or the exit code of a
    run that ended before or without one."""
    workspace = task.manifest.workspace if task.manifest is not None else None
    budget = solver_budget(args)
    if budget <= 0:
        return ran_out_while_loading(args, task)
    preload_shared_modules()
    try:
        with progress.shown(args) as show:
            return run_in_child(lambda watch: solve_in_child(
                lowered.problem, planner, workspace, args, budget, watch), budget, show)
    except Interrupted as signal:
        code = signalled(signal.signum)
        print(f"tampddl: stopped by {signal}; the solver and its processes were killed "
              f"(exit code {code})", file=sys.stderr)
        write_statistics(args, "interrupted", signal.statistics, task=task)
        return code


def pddlstream_failure(algorithm: str) -> str | None:
    """Why `--planner pddlstream[:ALGORITHM]` cannot run, or None."""
    from tampddl.solve import pddlstream_run

    if algorithm and algorithm not in pddlstream_run.ALGORITHMS:
        return (f"unknown PDDLStream algorithm `{algorithm}`; one of "
                + ", ".join(pddlstream_run.ALGORITHMS))
    return pddlstream_run.missing_pddlstream()


def solve_with_pddlstream(args, task, lowered, algorithm: str) -> RunReport | int:
    """`--planner pddlstream[:ALGORITHM]`: the converted problem in a process of its own."""
    from tampddl.lower.pddlstream import lower_to_pddlstream
    from tampddl.lower.up import LoweringError
    from tampddl.report.formatters import format_text
    from tampddl.solve import pddlstream_run

    try:
        converted = lower_to_pddlstream(task)
    except LoweringError as error:
        sys.stderr.write(format_text(error.sink.items))
        return finish(RunReport(Outcome.ERROR, message="input error"), EXIT_INPUT_ERROR)
    if solver_budget(args) <= 0:
        return ran_out_while_loading(args, task)
    workspace = task.manifest.workspace if task.manifest is not None else None
    proven = prove_no_plan(lowered.problem, workspace, args)
    if proven is not None:  # PDDLStream's own answer would be "no relaxed solution"
        return proven
    return pddlstream_run.run_pddlstream(converted, algorithm, solver_budget(args),
                                         args.motion_timeout, args.seed,
                                         getattr(args, "motion_proofs", "on"))


def prove_no_plan(problem, workspace, args) -> RunReport | None:
    """For a planner in a process of its own: the proof that no plan exists, before it
    starts (`solve/no_plan.py`; the meta-engine and TAMPEST check it themselves)."""
    from tampddl.abstraction.no_plan import NoPlanProver
    from tampddl.solve.motion_oracle import UpMotionOracle
    from tampddl.solve.no_plan import no_plan_result

    oracle = UpMotionOracle(problem, given_workspace=workspace,
                            proofs=getattr(args, "motion_proofs", "on") == "on")
    statistics = Statistics()
    result = no_plan_result(NoPlanProver(problem, oracle), statistics)
    if result is None:
        return None
    return RunReport(result.outcome, statistics=statistics, message=result.message,
                     proof=result.proof)


ENDING = 0.5  # seconds kept of --timeout for killing the solver's processes and exiting


def solver_budget(args) -> float:
    """What is left of `--timeout` for the solver: the limit counts from the command's start
    (the process's: loading and lowering are part of it), the solver's report may come
    `GRACE` late, and killing its processes and exiting take `ENDING`."""
    return args.timeout - command_seconds() - GRACE - ENDING


def ran_out_while_loading(args, task) -> int:
    """`--timeout` spent before a solver could start: a time-out, with its statistics file."""
    write_statistics(args, Outcome.TIMEOUT.value, Statistics(), task=task)
    return finish(RunReport(Outcome.TIMEOUT), Outcome.TIMEOUT.exit_code,
                  f"tampddl: the time limit of {args.timeout:g}s ran out while loading")


def preload_shared_modules() -> None:
    """Import before the fork what both the child (the engines, the motion layer) and the
    parent afterwards (validation, on the motion layer too) need: the child inherits them,
    and the parent does not import OMPL and scipy a second time after the child ran."""
    import tampddl.solve.engines  # noqa: F401
    import tampddl.solve.motion_oracle  # noqa: F401
    import tampddl.validate  # noqa: F401


OUTPUT_OPTIONS = ("plan_file", "paths_file", "stats_file", "render", "gantt", "explain")
STANDARD_ERROR = Path("-")  # --explain without FILE: the words only, on standard error
EXPLAIN_SUFFIXES = (".png", ".json")


def outputs_problem(args) -> str | None:
    """Why an output file cannot be written, checked before the solve starts; or None."""
    explain = getattr(args, "explain", None)
    if explain not in (None, STANDARD_ERROR) and explain.suffix.lower() not in EXPLAIN_SUFFIXES:
        return (f"--explain {explain}: writes FILE.png or FILE.json (without FILE, the words "
                "on standard error)")
    gantt = getattr(args, "gantt", None)
    if gantt is not None and gantt.suffix.lower() != ".png":
        return f"--gantt {gantt}: the chart is written as FILE.png"
    seen: dict[Path, str] = {}
    for option in OUTPUT_OPTIONS:
        path, flag = getattr(args, option, None), "--" + option.replace("_", "-")
        if path is None or path == STANDARD_ERROR:
            continue
        problem = outputs.unwritable(path, getattr(args, "force", False))
        if problem is None and path.resolve() in seen:
            problem = f"also given to {seen[path.resolve()]}"
        if problem:
            return f"{flag} {path}: {problem}"
        seen[path.resolve()] = flag
    return None


def solve_in_child(problem, planner, workspace, args, budget: float, watch) -> RunReport:
    from unified_planning.environment import get_environment

    from tampddl.solve.engines import run_engine
    from tampddl.solve.motion_oracle import UpMotionOracle

    get_environment().credits_stream = None  # planners' banners are not our output
    warnings.filterwarnings("ignore", category=UserWarning)  # e.g. "Tamer does not support
    # timeout": the run's own wall clock is enforced from outside, by the parent process
    motion_planner = None if args.motion_planner == "auto" else args.motion_planner
    oracle = UpMotionOracle(problem, motion_planner, args.refinements, args.seed,
                            given_workspace=workspace,
                            proofs=getattr(args, "motion_proofs", "on") == "on",
                            projection=getattr(args, "motion_projection", "on") == "on")
    result = run_engine(problem, planner, oracle, budget, args.motion_timeout, watch)
    steps = [(a.action.name, tuple(str(p) for p in a.actual_parameters))
             for a in result.plan.actions] if result.plan is not None else []
    return RunReport(result.outcome, steps, result.paths, result.statistics, result.message,
                     proof=result.proof, schedule=result.schedule, times=result.times)


def report_and_write(args, task, lowered, workspace, report: RunReport) -> int:
    from tampddl.solve.metric import plan_metric
    from tampddl.validate import validate
    from tampddl.validate_timed import validate_timed

    code = report.outcome.exit_code
    problem = lowered.problem
    if report.outcome is Outcome.SOLVED:
        validation = validate_timed(problem, report.steps, report.schedule, report.paths,
                                    workspace) if report.schedule else \
            validate(problem, report.steps, report.paths, workspace)
        if not validation.valid:
            for line in validation.problems:
                print(f"tampddl: the plan found does not validate: {line}", file=sys.stderr)
            report = RunReport(Outcome.ERROR, statistics=report.statistics,
                               message="the plan found failed validation")
            return finish(report, EXIT_INTERNAL_ERROR)
        report.metric = plan_metric(problem, report.steps)
        # from here on the task's own actions and arguments (UP's may be renamed copies)
        report.steps = [lowered.task_step(name, args) for name, args in report.steps]
        for line in plan_lines(report):
            print(line)
        write_files(args, task, report)
    elif getattr(args, "explain", None) is not None:
        pass  # --explain says why, after the statistics are complete
    elif report.proof is not None:
        for line in report.proof.lines():
            print(f"tampddl: {line}", file=sys.stderr)
    elif report.message:
        print(f"tampddl: {report.message}", file=sys.stderr)
    write_statistics(args, report.outcome.value, report.statistics, report.proof, task)
    return finish(report, code)


def write_statistics(args, outcome: str, statistics, proof=None, task=None) -> None:
    """`--stats-file` and `--explain`, also for a run stopped by a signal: where its time
    went so far, and why no plan exists when that was proven."""
    statistics.total_time = command_seconds()
    document = outputs.statistics_document(outcome, statistics, args.planner_cmd or args.planner,
                                           args.refinements, args.seed, proof)
    document.update(getattr(args, "draw_record", {}))  # draw_rounds, draws: `draws.py`
    if args.stats_file is not None:
        outputs.write_json(args.stats_file, document)
    if getattr(args, "explain", None) is not None:
        explain_run(args.explain, task, document)


def explain_run(target: Path, task, document: dict) -> None:
    """`--explain`: the words on standard error; FILE.json or FILE.png as well."""
    from tampddl.explain import draw_explanation, explanation_document
    from tampddl.render import RenderError

    report = explanation_document(document)
    for line in report["lines"]:
        print(f"tampddl: {line}", file=sys.stderr)
    if target.suffix.lower() == ".json":
        outputs.write_json(target, report)
    elif target.suffix.lower() == ".png" and task is not None:
        try:
            draw_explanation(task, document, target)
        except RenderError as error:
            print(f"tampddl: --explain {target}: {error}", file=sys.stderr)


def plan_lines(report: RunReport) -> list[str]:
    """The plan as Fast Downward writes it, or in the IPC temporal format when timed."""
    if report.schedule:
        return plan_files.timed_plan_lines(timed_steps(report))
    return plan_files.plan_lines(report.steps, report.metric)


def timed_steps(report: RunReport) -> plan_files.TimedSteps:
    return [plan_files.TimedStep(start, name, args, duration)
            for (name, args), (start, duration) in zip(report.steps, report.schedule)]


def write_files(args, task, report: RunReport) -> None:
    if args.plan_file is not None:
        if report.schedule:
            plan_files.write_timed_plan(args.plan_file, timed_steps(report))
        else:
            plan_files.write_plan(args.plan_file, report.steps, report.metric)
    if args.paths_file is not None:
        if report.schedule:
            plan_files.write_timed_paths(args.paths_file, timed_steps(report), report.paths,
                                         report.times)
        else:
            plan_files.write_paths(args.paths_file, report.steps, report.paths)
    if args.render is not None or getattr(args, "gantt", None) is not None:
        write_pictures(args, task, report)  # imports the drawing only when asked


def write_pictures(args, task, report: RunReport) -> None:
    """`--render` and `--gantt`: a temporal plan on its clock, a sequential one by step."""
    from tampddl.render import RenderError

    try:
        draw_pictures(args, task, report)
    except RenderError as error:
        print(f"tampddl: {error}", file=sys.stderr)


def draw_pictures(args, task, report: RunReport) -> None:
    if report.schedule:
        from tampddl.render_timed import draw_plan_gantt, render_timed

        if args.render is not None:
            render_timed(task, args.render, timed_steps(report), report.paths, report.times)
        if getattr(args, "gantt", None) is not None:
            draw_plan_gantt(task, timed_steps(report), args.gantt)
    elif args.render is not None:
        from tampddl.render import render_problem

        render_problem(task, args.render, report.steps, report.paths)


def finish(report: RunReport, code: int, reason: str = "") -> int:
    """Fast Downward's summary lines, then ours (after `reason`, on standard error)."""
    if reason:
        print(reason, file=sys.stderr)
    stats = report.statistics
    solved_nothing = code == EXIT_INPUT_ERROR and stats == Statistics()
    stats.total_time = command_seconds()  # the whole process's, from its start
    summary = outputs.SUMMARY.get(report.outcome, "")
    if report.outcome is Outcome.ERROR and code == EXIT_INPUT_ERROR:
        summary = "Input error."
    print(summary)
    if report.outcome is Outcome.SOLVED:
        print(f"Plan length: {len(report.steps)} step(s).")
        if stats.makespan is not None:
            print(f"Makespan: {stats.makespan:.3f}s")
        print(f"Plan cost: {len(report.steps) if report.metric is None else report.metric}")
    if not solved_nothing:  # an input refused before any solving has no figures: zero
        # counts would only hide the diagnostics above them
        print(f"Task planner calls: {stats.task_planner_calls}")
        print(f"Refinements learned: {stats.refinements_learned}")
        print(f"Motion queries: {stats.motion_queries} ({stats.motion_proofs} proven "
              f"impossible, {stats.motion_failed_searches} failed "
              f"search{'' if stats.motion_failed_searches == 1 else 'es'}, "
              f"{stats.cache_hits} from the cache)")
        print(f"Total time: {stats.total_time:.2f}s")
    print(f"tampddl: {report.outcome.value} (exit code {code})")
    return code
