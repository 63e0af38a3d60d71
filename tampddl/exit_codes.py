"""Every exit code of every command, defined once, with what it means.

The numbers are Fast Downward's (`driver/returncodes.py`) wherever they mean the same thing,
so that Downward Lab's parsers read our runs as they read Fast Downward's: 0-9 a run that
ended as it should, 10-19 no plan, 20-29 out of a resource, 2 and 3 errors. A run stopped by
a signal exits 128 + the signal's number, as a shell reports it. `docs/solving.md` lists them
for users; `tampddl.solve.result.Outcome.exit_code` maps a solve's outcome to its code.
"""

from __future__ import annotations

EXIT_SUCCESS = 0  # lint: no findings; solve: a plan found and validated; other commands: done
EXIT_FINDINGS = 1  # lint: findings at or above the threshold; fmt --check: a file would
# change; validate: the plan or a path is shown wrong
EXIT_INPUT_ERROR = 2  # unusable input: syntax, names, manifest, files, an unsupported problem
EXIT_INTERNAL_ERROR = 3  # a bug in tampddl or a planner's failure, never the user's input
EXIT_UNSOLVABLE = 11  # proven: no plan exists
EXIT_UNSOLVED_INCOMPLETE = 12  # no plan found, and the search proves nothing (or only for a
# manifest region's draws so far: `commands/draws.py`); validate: a
# motion's path not found within its time limit (not shown valid, not shown wrong either)
EXIT_OUT_OF_MEMORY = 22
EXIT_OUT_OF_TIME = 23
SIGNALLED = 128  # + the signal's number: stopped by SIGTERM, SIGINT or SIGHUP

MEANINGS: dict[int, str] = {
    EXIT_SUCCESS: "success (lint: no findings; solve: a plan found and validated)",
    EXIT_FINDINGS: "findings (lint: a finding at or above the threshold; fmt --check: a file "
                   "would change; validate: the plan or a path is wrong)",
    EXIT_INPUT_ERROR: "input error, or a problem the chosen planner does not support",
    EXIT_INTERNAL_ERROR: "internal error (a bug in tampddl, or a planner that failed)",
    EXIT_UNSOLVABLE: "unsolvable: proven that no plan exists",
    EXIT_UNSOLVED_INCOMPLETE: "no plan found by a search that proves nothing (not a proof; "
                              "validate: a motion's path not found in time, not shown valid)",
    EXIT_OUT_OF_MEMORY: "out of memory",
    EXIT_OUT_OF_TIME: "out of time (--timeout)",
}


def signalled(signum: int) -> int:
    """The exit code of a run stopped by signal `signum`."""
    return SIGNALLED + signum
