"""What `solve` writes besides the plan files (`tampddl.plan_files`): the statistics JSON, and
the summary lines in Fast Downward's words; and the check that an output file can be created."""

from __future__ import annotations

import json
import os
from dataclasses import asdict
from pathlib import Path

from tampddl.solve.result import Outcome, Statistics

SUMMARY = {Outcome.SOLVED: "Solution found.",
           Outcome.UNSOLVABLE: "Search stopped without finding a solution.",
           Outcome.UNSOLVED: "Search stopped without finding a solution.",
           Outcome.TIMEOUT: "Time limit has been reached.",
           Outcome.UNSUPPORTED: "Unsupported problem.",
           Outcome.ERROR: "Planner error."}


def unwritable(path: Path, replace: bool = False) -> str | None:
    """Why `path` cannot be written, or None; an existing file is replaced only when
    `replace` (solve's --force), a folder never."""
    folder = path.parent
    if path.is_dir():
        return "is a folder"
    if path.exists() and not replace:
        return "exists; pass --force to replace it"
    if path.exists() and not os.access(path, os.W_OK):
        return "exists and is not writable"
    if not folder.exists():
        return f"the folder `{folder}` does not exist"
    if not folder.is_dir():
        return f"`{folder}` is not a folder"
    if not os.access(folder, os.W_OK | os.X_OK):
        return f"the folder `{folder}` is not writable"
    return None


def write_json(path: Path, document) -> None:
    path.write_text(json.dumps(document, indent=2) + "\n", encoding="utf-8")


def statistics_document(outcome: str, statistics: Statistics, planner: str,
                        refinements: str, seed: int, proof=None) -> dict:
    """`outcome`: an Outcome's value, or "interrupted" for a run stopped by a signal;
    `proof`: the NoPlanProof of an unsolvable run, when there is one."""
    document = {"outcome": outcome, "planner": planner, "refinement_mode": refinements,
                "seed": seed, **asdict(statistics)}
    if proof is not None:
        document["proof"] = proof.document()
    return document
