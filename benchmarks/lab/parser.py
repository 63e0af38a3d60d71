"""Lab parser of one `tampddl solve` run: its stats file (`stats.json`), the exit line it
prints (`tampddl: solved (exit code 0)`) and Lab's own wall-clock and memory records.
Properties: outcome, coverage (1 when solved), error (Lab's name for how the run ended),
total_time (from the stats file, else the wall clock), plan_length, task_planner_calls,
refinements_learned, motion_queries."""

import json
import re
from pathlib import Path

from lab.parser import Parser

EXIT_LINE = re.compile(r"^tampddl: (?P<outcome>[\w -]+) \(exit code (?P<code>\d+)\)$", re.M)
STATS = ("task_planner_calls", "refinements_learned", "motion_queries", "task_planning_time",
         "motion_planning_time", "total_time")


def read_stats(content: str, props: dict) -> None:
    stats = Path("stats.json")
    if stats.is_file():
        try:
            data = json.loads(stats.read_text())
        except json.JSONDecodeError:
            data = {}
        props.update({key: data[key] for key in STATS if key in data})
        if "plan_length" in data:
            props["plan_length"] = data["plan_length"]
        props.setdefault("outcome", data.get("outcome"))


def read_exit_line(content: str, props: dict) -> None:
    match = None
    for match in EXIT_LINE.finditer(content):
        pass
    if match:
        props["outcome"] = match["outcome"]
        props["exit_code"] = int(match["code"])
    steps = re.search(r"^Plan length: (\d+) step", content, re.M)
    if steps:
        props["plan_length"] = int(steps.group(1))


def summarise(content: str, props: dict) -> None:
    outcome = props.get("outcome")
    props["coverage"] = int(outcome == "solved")
    if outcome is None:  # killed by Lab's limit before the summary, or a crash
        props["outcome"] = "killed" if props.get("solve_wall_clock_time") else "crashed"
    props["error"] = "success" if props["coverage"] else str(props["outcome"]).replace(" ", "-")
    if "total_time" not in props and "solve_wall_clock_time" in props:
        props["total_time"] = props["solve_wall_clock_time"]


def make_parser() -> Parser:
    """The parser `experiment.py` gives Lab (Lab 8 takes a Parser, not a script)."""
    parser = Parser()
    parser.add_function(read_stats, file="run.log")
    parser.add_function(read_exit_line, file="run.log")
    parser.add_function(summarise, file="run.log")
    return parser
