"""`tampddl lint DOMAIN [PROBLEM ...]`: every diagnostic, like a compiler."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from tampddl.exit_codes import EXIT_FINDINGS, EXIT_INPUT_ERROR, EXIT_SUCCESS
from tampddl.codes import Severity
from tampddl.diagnostics import Diagnostic
from tampddl.report.formatters import FORMATTERS, MAX_PER_FILE, SourceCache, format_capped, summary


def add_parser(commands, help_line: str) -> None:
    lint = commands.add_parser("lint", help=help_line)
    lint.add_argument("domain", type=Path, help="domain file (may also hold problems)")
    lint.add_argument("problems", type=Path, nargs="*", help="problem files")
    lint.add_argument("--format", choices=sorted(FORMATTERS), default="text",
                      help="how findings are printed (default: text)")
    lint.add_argument("--fail-on", choices=["error", "warning"], default="warning",
                      help="lowest severity that makes the exit status 1 (default: warning)")
    lint.add_argument("--max-findings", type=int, default=MAX_PER_FILE, metavar="N",
                      help="findings shown per file by the text and github formats, "
                      f"0 for all (default: {MAX_PER_FILE})")
    lint.add_argument("--no-maps", action="store_true",
                      help="skip loading map manifests (names and types only)")
    lint.add_argument("--no-proofs", action="store_true",
                      help="skip proving goals unreachable on the map (G003), which loads "
                      "the motion layer (about 0.5 s)")
    lint.set_defaults(run=run)


def unreachable_goals(result) -> list[Diagnostic]:
    """G003 for the goals of each problem with a map that the fixed map walls off."""
    found: list[Diagnostic] = []
    for task in result.tasks:
        if task.manifest is None or task.goal is None:
            continue
        from tampddl.lower.up import checking_environment, lower_to_up
        from tampddl.abstraction.no_plan import goal_findings

        found += goal_findings(task, lower_to_up(task, checking_environment()).problem)
    return found


def run(args: argparse.Namespace) -> int:
    from tampddl.frontend import load, lowering_diagnostics

    result = load(args.domain, args.problems, bind_maps=not args.no_maps)
    diagnostics = result.diagnostics
    if not args.no_maps:  # lowering needs the geometry the manifest gives
        lowered = lowering_diagnostics(result)
        if not lowered and not result.has_errors and not args.no_proofs:
            lowered = unreachable_goals(result)
        diagnostics = sorted(diagnostics + lowered, key=Diagnostic.sort_key)
    sys.stdout.write(format_capped(diagnostics, args.format, max(0, args.max_findings),
                                   SourceCache()))
    if args.format == "text":
        print(summary(diagnostics) if diagnostics else "no findings")
    if any(d.code.startswith("X") for d in diagnostics):
        return EXIT_INPUT_ERROR
    threshold = {Severity.ERROR} if args.fail_on == "error" else {Severity.ERROR,
                                                                  Severity.WARNING}
    return EXIT_FINDINGS if any(d.severity in threshold for d in diagnostics) else EXIT_SUCCESS
