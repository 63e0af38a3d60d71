"""The `problem.py` of a PDDLStream folder: the problem's data as Python literals, the stream
procedures (tampddl's motion layer on the copied map) and a `main` that solves with
`pddlstream.algorithms.meta.solve` and writes the plan and paths as `tampddl solve` does."""

from __future__ import annotations

import pprint

HEADER = '''#!/usr/bin/env python3
"""{name}: a PDDLStream problem written by `tampddl convert --to pddlstream`
from {domain_file}
and  {problem_file} ({encoding} encoding).

    PDDLSTREAM_HOME=/path/to/pddlstream python problem.py [--algorithm adaptive]
        [--max-time 60] [--plan-file PLAN] [--paths-file PATHS.json] [--stats-file S.json]

Needs tampddl (its motion layer plans the paths) and PDDLStream (`make pddlstream` in
tampddl's source tree builds it). This folder holds everything else: domain.pddl,
stream.pddl, this file, and {map_files} (copies of the problem's map).
Each run works in a fresh temporary folder (PDDLStream writes temp/ and statistics/ into its
working directory and reuses them across runs). Exit status: 0 plan found, 23 none found
before --max-time ran out, 12 PDDLStream gave up earlier (not a proof of unsolvability),
2 PDDLStream not importable.
"""
'''

RUNTIME = r'''
import argparse
import functools
import json
import os
import shutil
import sys
import tempfile
import time
from pathlib import Path
from typing import NamedTuple

HERE = Path(__file__).resolve().parent
DEFAULT_HOME = Path.home() / ".local" / "share" / "tampddl" / "pddlstream"
ALGORITHMS = ("adaptive", "incremental", "focused", "binding")
COUNTS = {"motion_calls": 0, "motion_failures": 0, "motion_time": 0.0, "tests": 0,
          "test_time": 0.0}


class Trajectory(NamedTuple):
    """A stream output: the movable, what it carries and its dense path (hashable, so equal
    paths merge)."""

    movable: str
    poses: tuple
    carried: tuple = ()

    def __repr__(self) -> str:  # PDDLStream prints plans; a path has hundreds of poses
        return f"path({self.movable}, {len(self.poses)} poses)"


# ---------------------------------------------------------------- geometry


@functools.lru_cache(maxsize=None)
def workspace():
    from tampddl.manifest.model import MapWorkspace, MeshWorkspace

    path = HERE / WORKSPACE["file"]
    if WORKSPACE["kind"] == "mesh":
        return MeshWorkspace(path, tuple(map(tuple, WORKSPACE["bounds"])))
    from tampddl.diagnostics import DiagnosticSink
    from tampddl.manifest.rosmap import load_map_yaml

    sink = DiagnosticSink()
    metadata, grid = load_map_yaml(path, sink)
    if grid is None:
        raise SystemExit(f"{path}: " + "; ".join(d.message for d in sink.items))
    return MapWorkspace(path, metadata, grid)


@functools.lru_cache(maxsize=None)
def geometry(movable: str):
    from tampddl.manifest.model import Geometry, MotionSpec

    spec = MOVABLES[movable]
    motion = MotionSpec(*spec["motion"]) if spec["motion"] else None
    footprint = tuple(map(tuple, spec["footprint"])) if spec["footprint"] else None
    mesh = HERE / spec["mesh"] if spec["mesh"] else None
    grasp = tuple(spec["grasp"]) if spec.get("grasp") else None
    return Geometry(footprint, mesh, motion, grasp)


@functools.lru_cache(maxsize=None)
def body(movable: str, carried: tuple = ()):
    """The moving body: the mover with each carried footprint at its grasp."""
    from tampddl.motion.bodies import carrying_body

    return carrying_body(geometry(movable), tuple(geometry(c) for c in carried))


def pose(configuration: str) -> tuple:
    return tuple(float(v) for v in CONFIGURATIONS[configuration])


def obstacle(movable: str, configuration: str):
    from tampddl.motion.types import Obstacle

    return Obstacle(movable, geometry(movable), pose(configuration))


@functools.lru_cache(maxsize=None)
def checker(movable: str, obstacles: tuple = (), carried: tuple = ()):
    from tampddl.motion.checkers import make_checker

    return make_checker(workspace(), body(movable, carried), [obstacle(*o) for o in obstacles])


# ---------------------------------------------------------------- stream procedures


def plan_motion(movable: str, confs: tuple, obstacles: tuple, time_limit: float, seed: int,
                carried: tuple = ()):
    from tampddl.motion.planning import plan
    from tampddl.motion.types import MotionQuery

    query = MotionQuery(movable, body(movable, carried), pose(confs[0]),
                        tuple(pose(c) for c in confs[1:]),
                        tuple(obstacle(*o) for o in obstacles))
    began = time.perf_counter()
    result = plan(query, checker(movable, obstacles, carried), time_limit=time_limit,
                  seed=seed, simplify=True, interpolate=True)
    COUNTS["motion_calls"] += 1
    COUNTS["motion_failures"] += not result.solved
    COUNTS["motion_time"] += time.perf_counter() - began
    if not result.solved:
        return None
    return Trajectory(movable, tuple(map(tuple, result.path)), carried)


@functools.lru_cache(maxsize=None)
def prover():
    from tampddl.motion.answer import MotionAnswerer

    return MotionAnswerer(workspace())


def proven_impossible(movable: str, confs: tuple, carried: tuple = ()) -> bool:
    """tampddl's disconnection proof (2D maps): no path exists even on the fixed map."""
    from tampddl.motion.types import MotionQuery

    query = MotionQuery(movable, body(movable, carried), pose(confs[0]),
                        tuple(pose(c) for c in confs[1:]))
    return prover().prove(query) is not None


def split_inputs(motion: dict, inputs: tuple) -> tuple | None:
    """(mover, carried, configurations) of a motion stream's inputs; None when the mover is
    among the carried or one is carried twice (no such body)."""
    count = len(motion["carried_types"])
    movable, carried, confs = inputs[0], tuple(inputs[1:1 + count]), inputs[1 + count:]
    if len({movable, *carried}) < 1 + count:
        return None
    return movable, carried, confs


def motion_candidates(motion: dict, time_limit: float, seed: int, proofs: bool):
    """Derived encoding: paths on the fixed map alone, a new seed for each candidate; after
    a failure the time limit doubles. A motion proven impossible has no candidates."""

    def candidates(*inputs):
        split = split_inputs(motion, inputs)
        if split is None:
            return
        movable, carried, confs = split
        if proofs and proven_impossible(movable, confs, carried):
            return
        limit, attempt = time_limit, 0
        while True:
            found = plan_motion(movable, confs, (), limit, seed + attempt, carried)
            attempt += 1
            if found is None:
                limit *= 2
            yield None if found is None else (found,)

    return candidates


def fluent_motion(motion: dict, time_limit: float, seed: int):
    """Fluent encoding: one path around the obstacles where the fluents say they stand."""

    def plan_around(*inputs, fluents=()):
        split = split_inputs(motion, inputs)
        if split is None:
            return None
        movable, carried, confs = split
        obstacles = tuple(sorted(set(fluent_obstacles(motion, (movable, *carried),
                                                      fluents))))
        found = plan_motion(movable, confs, obstacles, time_limit, seed, carried)
        return None if found is None else (found,)

    return plan_around


def fluent_obstacles(motion: dict, moving: tuple, fluents):
    for fact in fluents:
        name, *args = fact
        for entry in motion["obstacles"]:
            if name != entry["predicate"] or len(args) != len(entry["args"]) + 1:
                continue
            if any(want != "?" and want != got for want, got in zip(entry["args"], args)):
                continue
            who = entry["movable"] or args[entry["movable_slot"]]
            if who not in moving and set(entry["types"]) <= set(TYPES.get(who, ())):
                yield (who, args[-1])


def clear_of(trajectory: Trajectory, movable: str, configuration: str) -> bool:
    """The path is clear of `movable` at `configuration` (a movable never blocks itself,
    nor the path that carries it)."""
    if movable == trajectory.movable or movable in trajectory.carried:
        return True
    from tampddl.motion.answer import is_clear

    began = time.perf_counter()
    clear = is_clear(checker(trajectory.movable, ((movable, configuration),),
                             trajectory.carried), list(trajectory.poses))
    COUNTS["tests"] += 1
    COUNTS["test_time"] += time.perf_counter() - began
    return clear


def stream_map(args):
    from pddlstream.language.generator import from_fn, from_gen_fn, from_test

    streams = {}
    for motion in MOTIONS:
        if ENCODING == "fluent":
            streams[motion["stream"]] = from_fn(
                fluent_motion(motion, args.motion_timeout, args.seed))
        else:
            streams[motion["stream"]] = from_gen_fn(motion_candidates(
                motion, args.motion_timeout, args.seed, args.motion_proofs == "on"))
        for test, _, _ in motion["tests"]:
            streams[test] = from_test(clear_of)
    return streams


# ---------------------------------------------------------------- solving


def import_pddlstream() -> bool:
    home = Path(os.environ.get("PDDLSTREAM_HOME") or DEFAULT_HOME)
    if str(home) not in sys.path:
        sys.path.insert(0, str(home))
    try:
        import pddlstream.algorithms.meta  # noqa: F401
    except ImportError:
        return False
    return True


def pddl_problem(args):
    from pddlstream.language.constants import PDDLProblem

    init = [tuple(fact) for fact in INIT]
    if COSTS:
        init.append(("=", ("total-cost",), 0))
    return PDDLProblem((HERE / "domain.pddl").read_text(), CONSTANT_MAP,
                       (HERE / "stream.pddl").read_text(), stream_map(args), init, goal(GOAL))


def goal(node):
    """The goal as PDDLStream's formula tuples."""
    if isinstance(node, str):
        return node
    if node and node[0] in ("exists", "forall") and isinstance(node[1], list):
        return (node[0], tuple(node[1]), goal(node[2]))
    return tuple(goal(x) for x in node)


def steps_and_paths(plan):
    """PDDLStream's actions back to the original names and arguments, with their paths."""
    steps, paths = [], {}
    for index, action in enumerate(plan):
        info = ACTIONS[action.name.lower()]
        steps.append((info["name"], tuple(str(a) for a in action.args[:info["arity"]])))
        found = [list(action.args[i].poses) for i in info["paths"]]
        if found:
            paths[index] = found
    return steps, paths


def write_outputs(args, steps, paths) -> None:
    from tampddl import plan_files

    for line in plan_files.plan_lines(steps):
        print(line)
    if args.plan_file:
        plan_files.write_plan(args.plan_file, steps)
    if args.paths_file:
        plan_files.write_paths(args.paths_file, steps, paths)


def parse(argv):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--algorithm", choices=ALGORITHMS,
                        default="incremental" if ENCODING == "derived" else "adaptive")
    parser.add_argument("--max-time", type=float, default=60.0,
                        help="PDDLStream's max_time in seconds (checked between its "
                        "iterations only: not a hard limit)")
    parser.add_argument("--motion-timeout", type=float, default=1.0,
                        help="first time limit of one motion query in seconds")
    parser.add_argument("--seed", type=int, default=0, help="seed of the motion planner")
    parser.add_argument("--motion-proofs", choices=["on", "off"], default="on",
                        help="skip motions tampddl proves impossible on the fixed map")
    parser.add_argument("--plan-file", type=Path)
    parser.add_argument("--paths-file", type=Path)
    parser.add_argument("--stats-file", type=Path)
    parser.add_argument("--verbose", action="store_true", help="PDDLStream's own output")
    args = parser.parse_args(argv)
    for name in ("plan_file", "paths_file", "stats_file"):
        if getattr(args, name) is not None:
            setattr(args, name, getattr(args, name).resolve())
    return args


def main(argv=None) -> int:
    from tampddl.exit_codes import (EXIT_INPUT_ERROR, EXIT_OUT_OF_TIME, EXIT_SUCCESS,
                                    EXIT_UNSOLVED_INCOMPLETE)

    args = parse(argv)
    if not import_pddlstream():
        print("problem.py: PDDLStream is not importable; build it with `make pddlstream` in "
              "tampddl's source tree and set PDDLSTREAM_HOME to the folder it names",
              file=sys.stderr)
        return EXIT_INPUT_ERROR
    from pddlstream.algorithms.meta import solve

    began = time.perf_counter()
    scratch = Path(tempfile.mkdtemp(prefix="pddlstream-"))
    previous = os.getcwd()
    os.chdir(scratch)  # PDDLStream's temp/ and statistics/: one fresh folder per run
    try:
        solution = solve(pddl_problem(args), algorithm=args.algorithm, max_time=args.max_time,
                         unit_costs=not COSTS, success_cost=float("inf"),
                         verbose=args.verbose)
    finally:
        os.chdir(previous)
        shutil.rmtree(scratch, ignore_errors=True)
    plan = solution[0]
    if args.stats_file:
        args.stats_file.write_text(json.dumps(
            {"solved": plan is not None, "algorithm": args.algorithm, "encoding": ENCODING,
             "solve_time": time.perf_counter() - began, **COUNTS}, indent=2) + "\n")
    if plan is None:
        spent = time.perf_counter() - began
        print(f"no plan found ({args.algorithm}, {spent:.1f} s of {args.max_time:g} s)")
        return EXIT_OUT_OF_TIME if spent >= args.max_time else EXIT_UNSOLVED_INCOMPLETE
    steps, paths = steps_and_paths(plan)
    write_outputs(args, steps, paths)
    return EXIT_SUCCESS


if __name__ == "__main__":
    sys.exit(main())
'''


def literal(name: str, value) -> str:
    return f"{name} = {pprint.pformat(value, width=96, sort_dicts=False)}\n"


def problem_script(name: str, data: dict) -> str:
    """The text of problem.py for the data of a `PddlStreamProblem`."""
    workspace = data["workspace"]
    map_files = {"map": f"{workspace.get('file')} and {workspace.get('metadata', {}).get('image')}",
                 "mesh": workspace.get("file"), "none": "no map"}[workspace.get("kind", "none")]
    header = HEADER.format(name=name, domain_file=data["domain_file"],
                           problem_file=data["problem_file"], encoding=data["encoding"],
                           map_files=map_files)
    constants = {c: c for c in data["constants"]}
    actions = {a: info for a, info in data["actions"].items()}
    body = "".join([
        literal("ENCODING", data["encoding"]),
        literal("WORKSPACE", workspace),
        literal("CONFIGURATIONS", data["configurations"]),
        literal("MOVABLES", data["movables"]),
        literal("TYPES", data["types"]),
        literal("CONSTANT_MAP", constants),
        literal("INIT", data["init"]),
        literal("GOAL", to_plain(data["goal"])),
        literal("COSTS", data["costs"]),
        literal("ACTIONS", actions),
        literal("MOTIONS", data["motions"]),
    ])
    return header + RUNTIME.replace("\nHERE = ", "\n" + body + "\nHERE = ", 1)


def to_plain(node):
    """Sexp with `Value`s as plain strings and lists (pprint prints them as literals)."""
    if isinstance(node, str):
        return str(node)
    return [to_plain(x) for x in node]
