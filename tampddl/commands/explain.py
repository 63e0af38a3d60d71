"""`tampddl explain DOMAIN PROBLEM [STATS]`: why no plan exists, from the map and the task
alone (no search), or why an earlier `solve` run ended as it did, from its `--stats-file`."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from tampddl.commands.common import report_to_stderr
from tampddl.exit_codes import EXIT_INPUT_ERROR, EXIT_SUCCESS, EXIT_UNSOLVABLE
from tampddl.processes import command_seconds
from tampddl.sources import InputRefused, read_input_text

UNDECIDED = "the map and the task alone do not decide it: no proof that no plan exists " \
            "(solve searches for one)"


def add_parser(commands, help_line: str) -> None:
    explain = commands.add_parser(
        "explain", help=help_line,
        description="Without STATS: the proof that no plan exists whatever the planner, from "
        "the fixed map and the task alone (no search), or one line saying they do not decide "
        "it. With STATS (a `solve --stats-file` of this problem): that run's report, what it "
        "learned, its last abstract plan and the motion that broke it, where its time went. "
        "Exit status: 11 when proven unsolvable (without STATS), 0 when nothing is proven or "
        "the report of STATS is printed, 2 on an input error.")
    explain.add_argument("domain", type=Path, help="domain file")
    explain.add_argument("problem", type=Path, help="problem file")
    explain.add_argument("stats", type=Path, nargs="?",
                         help="statistics of an earlier run (`solve --stats-file`)")
    explain.add_argument("--format", choices=["text", "json"], default="text",
                         help="the report in words or as JSON, on standard output "
                         "(default: text)")
    explain.add_argument("--picture", type=Path, metavar="PNG",
                         help="also draw it on the map: FILE.png (2D maps)")
    explain.add_argument("--force", action="store_true", help="replace PNG if it exists")
    explain.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    from tampddl.frontend import load

    refused = picture_problem(args.picture, args.force)
    if refused:
        print(f"tampddl: {refused}", file=sys.stderr)
        return EXIT_INPUT_ERROR
    document = None
    if args.stats is not None:
        document = read_statistics(args.stats)
        if isinstance(document, str):
            print(f"tampddl: {document}", file=sys.stderr)
            return EXIT_INPUT_ERROR
    result = load(args.domain, [args.problem])
    report_to_stderr(result.diagnostics)
    if result.has_errors or not result.tasks:
        return EXIT_INPUT_ERROR
    task = result.tasks[0]
    if document is None:
        document = proof_statistics(task)
        if isinstance(document, str):
            print(f"tampddl: {document}", file=sys.stderr)
            return EXIT_INPUT_ERROR
        if "proof" not in document:
            return undecided(args, task, document)
    return report(args, task, document)


def picture_problem(picture: Path | None, force: bool) -> str | None:
    from tampddl.outputs import unwritable

    if picture is None:
        return None
    if picture.suffix.lower() != ".png":
        return f"--picture {picture}: writes FILE.png"
    problem = unwritable(picture, force)
    return f"--picture {picture}: {problem}" if problem else None


def read_statistics(path: Path) -> dict | str:
    """The statistics document, or why it cannot be read."""
    try:
        document = json.loads(read_input_text(path, "utf-8"))
    except InputRefused as refused:
        return str(refused)
    except OSError as error:
        return f"{path}: cannot be read ({error.strerror or error})"
    except UnicodeDecodeError:
        return f"{path}: not a text file"
    except json.JSONDecodeError as error:
        return f"{path}:{error.lineno}:{error.colno}: not JSON ({error.msg})"
    if not isinstance(document, dict) or "outcome" not in document:
        return f"{path}: not a statistics file of `tampddl solve --stats-file` (no outcome)"
    return document


def proof_statistics(task) -> dict | str:
    """The statistics document of a run that only tried the proof (with "proof" when it
    holds), or why the problem cannot be lowered."""
    from tampddl.lower.up import LoweringError, lower_to_up
    from tampddl.outputs import statistics_document
    from tampddl.abstraction.geometry import MapParts
    from tampddl.abstraction.no_plan import NoPlanProver
    from tampddl.solve.result import Outcome, Statistics

    try:
        problem = lower_to_up(task).problem
    except LoweringError as error:
        report_to_stderr(error.sink.items)
        return "the problem cannot be lowered to UP, so nothing can be proven"
    workspace = task.manifest.workspace if task.manifest is not None else None
    prover = NoPlanProver(problem, MapParts(workspace) if workspace is not None else None)
    proof = prover.prove()
    statistics = Statistics(no_plan_checks=1, no_plan_check_time=prover.seconds,
                            total_time=command_seconds())
    outcome = Outcome.UNSOLVABLE.value if proof is not None else "undecided"
    return statistics_document(outcome, statistics, "none", "all", 0, proof)


def undecided(args, task, document: dict) -> int:
    """Nothing proven: one line (the picture still shows the map's parts)."""
    if args.format == "json":
        print(json.dumps({"outcome": "undecided", "headline": UNDECIDED, "lines": [UNDECIDED]},
                         indent=2))
    else:
        print(UNDECIDED)
    return draw(args, task, document) or EXIT_SUCCESS


def report(args, task, document: dict) -> int:
    from tampddl.explain import NotStatistics, explanation_document

    try:
        explained = explanation_document(document)
    except NotStatistics as error:
        print(f"tampddl: {args.stats}: {error}", file=sys.stderr)
        return EXIT_INPUT_ERROR
    if args.format == "json":
        print(json.dumps(explained, indent=2))
    else:
        print("\n".join(explained["lines"]))
    proven = args.stats is None and explained["proof"] is not None
    return draw(args, task, document) or (EXIT_UNSOLVABLE if proven else EXIT_SUCCESS)


def draw(args, task, document: dict) -> int | None:
    """`--picture`: None when drawn or not asked for, else the exit status of the failure
    (a 3D world is said in one line, and is no failure)."""
    from tampddl.explain import draw_explanation
    from tampddl.render import RenderError

    if args.picture is None:
        return None
    try:
        draw_explanation(task, document, args.picture)
    except RenderError as error:
        print(f"tampddl: --picture {args.picture}: {error}", file=sys.stderr)
    except KeyError as error:
        print(f"tampddl: --picture {args.picture}: {error} is not in the problem "
              "(statistics of another problem?)", file=sys.stderr)
        return EXIT_INPUT_ERROR
    return None
