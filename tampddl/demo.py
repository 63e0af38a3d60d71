"""`make demo`: lint the shipped Doors example, lower it to unified-planning, draw it.

Until the solver exists this is what the toolchain does end to end: every file is read,
checked against its map manifest, and turned into a UP problem with the TAMP classes.
"""

from __future__ import annotations

import sys
from pathlib import Path

from tampddl.frontend import load
from tampddl.lower.up import LoweringError, lower_to_up
from tampddl.render import render_problem
from tampddl.report.formatters import format_text, summary

EXAMPLE = Path(__file__).resolve().parent.parent / "examples" / "doors"
OUTPUT = Path("out")  # the demo's own folder (git-ignored): rewritten on every run


def main() -> int:
    domain, problem = EXAMPLE / "domain.pddl", EXAMPLE / "doors-2.pddl"
    print(f"$ tampddl lint {relative(domain)} {relative(problem)}")
    result = load(domain, [problem])
    sys.stdout.write(format_text(result.diagnostics))
    print(summary(result.diagnostics) if result.diagnostics else "no findings")
    if result.has_errors:
        return 1
    task = result.tasks[0]
    print(f"\n$ tampddl convert {relative(domain)} {relative(problem)} --to up")
    try:
        lowered = lower_to_up(task)
    except LoweringError as error:
        sys.stdout.write(format_text(error.sink.items))
        return 1
    print(lowered.problem)
    describe(task, lowered)
    picture = render_problem(task, OUTPUT / "doors-2.png")
    print(f"picture of the problem: {relative(picture)}")
    return 0


def describe(task, lowered) -> None:
    problem = lowered.problem
    motion_actions = [a.name for a in problem.actions if getattr(a, "motion_constraints", ())]
    print("\nfound:")
    print(f"  {len(problem.user_types)} types, {len(list(problem.all_objects))} objects")
    print(f"  {len(problem.fluents)} fluents, {len(problem.actions)} actions "
          f"({', '.join(motion_actions)} with motion constraints)")
    manifest = task.manifest
    if manifest is not None:
        print(f"  map manifest {relative(Path(manifest.file))}: "
              f"{len(manifest.configurations)} configurations")
    print("solving is not implemented yet: see the README's status")


def relative(path: Path) -> str:
    try:
        return str(path.relative_to(Path.cwd()))
    except ValueError:
        return str(path)


if __name__ == "__main__":
    sys.exit(main())
