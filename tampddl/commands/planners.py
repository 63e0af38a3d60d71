"""`tampddl planners [DOMAIN PROBLEM]`: the task planners, installed or not (and what to
install), what each takes; with a problem, which of them take it, why the others do not,
and which one `solve` picks without `--planner`."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from tampddl.exit_codes import EXIT_INPUT_ERROR, EXIT_SUCCESS


def add_parser(commands, help_line: str) -> None:
    planners = commands.add_parser("planners", help=help_line)
    planners.add_argument("domain", type=Path, nargs="?",
                          help="with PROBLEM: say which planners take it, and why not")
    planners.add_argument("problem", type=Path, nargs="?", help="problem file, with DOMAIN")
    planners.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    if args.domain is None:
        return print_registry()
    if args.problem is None:
        print("tampddl: planners takes a domain and a problem, or neither", file=sys.stderr)
        return EXIT_INPUT_ERROR
    return print_fits(args.domain, args.problem)


def yes(value: bool | None) -> str:
    return "?" if value is None else "yes" if value else "no"


WIDTH = 100


def table(rows: list[list[str]]) -> list[str]:
    """Columns two spaces apart; a long last column wraps under itself."""
    import textwrap

    widths = [max(len(row[i]) for row in rows) for i in range(len(rows[0]) - 1)]
    indent = sum(widths) + 2 * len(widths)
    lines = []
    for row in rows:
        start = "  ".join(cell.ljust(width) for cell, width in zip(row, widths)) + "  "
        last = textwrap.wrap(row[-1], max(WIDTH - indent, 40), break_on_hyphens=False,
                             break_long_words=False) or [""]
        lines.append((start + last[0]).rstrip())
        lines.extend(" " * indent + more for more in last[1:])
    return lines


def label(name: str) -> str:
    from tampddl.solve.planners import DEFAULT_PLANNER

    return f"{name} (default)" if name == DEFAULT_PLANNER else name


def print_registry() -> int:
    from tampddl.solve.planners import CAPABILITIES, EXTERNAL, PLANNERS, UP

    heads = {"numeric fluents": "numeric", "conditional effects": "conditional",
             "action costs": "costs"}
    rows = [["planner", "installed", *(heads.get(c, c) for c in CAPABILITIES),
             "proves unsolvable", "optimal"]]
    absent = []
    for planner in PLANNERS:
        missing = None if planner.runs == EXTERNAL else planner.missing()
        if missing:
            absent.append(f"{planner.name}: {missing}")
        known = planner.capabilities()
        rows.append([label(planner.name), "-" if planner.runs == EXTERNAL else yes(not missing),
                     *(yes(None if known is None else c in known) for c in CAPABILITIES),
                     yes(planner.proves_unsolvable), yes(planner.optimal)])
    print("\n".join(table(rows)))
    print()
    print("\n".join(table([[p.name, p.description] for p in PLANNERS])))
    print()
    others = [p.usage for p in PLANNERS if p.runs != UP and p.usage != f"--planner {p.name}"]
    paragraph("solve takes --planner NAME (or tamp[NAME] for the UP planners), "
              + ", ".join(others[:-1]) + f" or {others[-1]}.")
    if absent:
        print()
        print("not installed:")
        for line in absent:
            paragraph(line, "  ", "    ")
    print()
    shown = "; ".join(f"{heads.get(c, c)}: {' or '.join(features)}"
                      for c, features in CAPABILITIES.items())
    paragraph(f"What each takes is what its UP engine's supported_kind() declares ({shown}); "
              "PDDLStream's is what its conversion takes (docs/pddlstream.md); ? where it is "
              "unknown. `solve` takes no temporal problem yet, whatever the planner. Optimal: "
              "for the problem the task planner is given, with the refinements learned so far "
              "(docs/solving.md, Which planners).")
    return EXIT_SUCCESS


def paragraph(text: str, first: str = "", rest: str = "") -> None:
    import textwrap

    print(textwrap.fill(text, WIDTH - 8, initial_indent=first, subsequent_indent=rest,
                        break_on_hyphens=False, break_long_words=False))


def print_fits(domain: Path, problem: Path) -> int:
    from tampddl.frontend import load
    from tampddl.lower.up import LoweringError, lower_to_up
    from tampddl.report.formatters import format_text
    from tampddl.solve.planners import PlannerKinds, default_choice, fits

    result = load(domain, [problem])
    if result.diagnostics:
        sys.stderr.write(format_text(result.diagnostics))
    if result.has_errors or not result.tasks:
        return EXIT_INPUT_ERROR
    task = result.tasks[0]
    try:
        lowered = lower_to_up(task, define_costs=True)
    except LoweringError as error:
        sys.stderr.write(format_text(error.sink.items))
        return EXIT_INPUT_ERROR
    print(f"problem {task.problem_name} of domain {task.domain_name}")
    kinds = PlannerKinds(lowered.problem)
    found = fits(task, kinds)
    rows = [["planner", "fits", "why not, or a note"]]
    for each in found:
        why = (["not installed"] if each.missing else []) + list(each.why_not)
        rows.append([label(each.planner.name), yes(each.fits), "; ".join(why) or each.note])
    print("\n".join(table(rows)))
    absent = [each for each in found if each.missing]
    if absent:
        print()
        print("not installed:")
        for each in absent:
            paragraph(f"{each.planner.name}: {each.missing}", "  ", "    ")
    print()
    chosen, why = default_choice(kinds)
    if chosen is None:
        paragraph(f"`solve` without --planner refuses it: {why}")
    else:
        paragraph(f"`solve` without --planner runs {chosen}" + (f" ({why})" if why else ""))
    return EXIT_SUCCESS
