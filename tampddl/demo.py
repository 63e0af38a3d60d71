"""`make demo`: lint the shipped Doors example, solve it, print the plan, draw it.

The same commands a user types; the demo's own outputs go to `out/` (git-ignored) and are
replaced on every run.
"""

from __future__ import annotations

import sys
from pathlib import Path

from tampddl.cli import main as tampddl

EXAMPLE = Path(__file__).resolve().parent.parent / "examples" / "doors"
OUTPUT = Path("out")


def main() -> int:
    domain, problem = EXAMPLE / "domain.pddl", EXAMPLE / "doors-2.pddl"
    files = {name: OUTPUT / name for name in ("doors-2.plan", "doors-2.paths.json",
                                              "doors-2.stats.json", "doors-2.png")}
    OUTPUT.mkdir(exist_ok=True)
    for path in files.values():
        path.unlink(missing_ok=True)  # the demo's own files from an earlier run
    run("lint", str(domain), str(problem))
    status = run("solve", str(domain), str(problem), "--timeout", "120",
                 "--plan-file", str(files["doors-2.plan"]),
                 "--paths-file", str(files["doors-2.paths.json"]),
                 "--stats-file", str(files["doors-2.stats.json"]),
                 "--render", str(files["doors-2.png"]))
    if status == 0:
        print("\nwrote " + ", ".join(str(p) for p in files.values()))
    return status


def run(*args: str) -> int:
    print("\n$ tampddl " + " ".join(relative(a) for a in args), flush=True)
    return tampddl(list(args))


def relative(argument: str) -> str:
    try:
        return str(Path(argument).resolve().relative_to(Path.cwd()))
    except ValueError:
        return argument


if __name__ == "__main__":
    sys.exit(main())
