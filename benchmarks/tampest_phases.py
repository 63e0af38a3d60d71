"""TAMPEST's phase times on given instances, and the old paths measured in the same run.

For each problem, in this process (this tree's code):
- grounding: UP's own grounder against ours (`tampddl.abstraction.grounding`) on the abstract
  problem, with a check that both give the same ground actions;
- encoding: the first H steps translated from the ground actions at every step (the old
  path) against step 1 translated once and renamed (`Encoding.step`), and the same steps
  as CNF for Glucose (`tampest_cnf.CnfSteps`: its template, then the mapped steps);
then, with `--solve`, one `tampddl solve --planner tampest` per `--tree` (default: this one),
one at a time, and the phases of its statistics: grounding, encoding, lemmas, z3, motion.

Usage: python benchmarks/tampest_phases.py DOMAIN PROBLEM [PROBLEM ...] [--steps H]
           [--solve] [--timeout 60] [--tree DIR ...] [--no-up]
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(HERE))

PHASES = ("grounding_time", "encoding_time", "lemma_time", "task_planning_time",
          "motion_planning_time", "total_time")


def motion_problem(domain: Path, problem: Path):
    from tampddl.frontend import load
    from tampddl.lower.up import lower_to_up

    task = load(domain, [problem]).tasks[0]
    return lower_to_up(task, define_costs=True).problem


def seconds(work):
    began = time.monotonic()
    result = work()
    return result, time.monotonic() - began


def compare_grounding(problem, with_up: bool) -> None:
    from tampddl.abstraction.problem import Refinements, abstract_problem
    from tampddl.abstraction.grounding import FastGrounder, up_ground_problem

    lifted = abstract_problem(problem, Refinements())
    (ours, _), ours_time = seconds(lambda: FastGrounder(lifted).run())
    line = f"  grounding: ours {ours_time:.2f} s, {len(ours.actions)} actions"
    if with_up:
        (theirs, _), up_time = seconds(lambda: up_ground_problem(lifted))
        same = [a.name for a in theirs.actions] == [a.name for a in ours.actions]
        line += (f"; UP {up_time:.2f} s ({up_time / ours_time:.1f}x), "
                 f"same actions: {'yes' if same else 'NO'}")
    print(line, flush=True)


def compare_encoding(problem, steps: int) -> None:
    from tampddl.abstraction.problem import Abstraction
    from tampddl.solve.tampest.search import Tampest
    from tampddl.solve.tampest.encoding import Encoding

    abstraction = Abstraction(problem, grounded=True)
    ground = abstraction.ground[0]
    tampest = Tampest.__new__(Tampest)  # only what the motion reads need
    tampest.problem, tampest.abstraction = problem, abstraction
    reads, reads_time = seconds(lambda: {a.name: tampest.reads_of_motions(a)
                                         for a in ground.actions})

    encoding = Encoding(ground, reads)
    encoding.initial()
    renamed = fresh = 0.0
    for t in range(1, steps + 1):
        renamed += seconds(encoding.step)[1]
        fresh += seconds(lambda: encoding.transition(t))[1]  # the old path, same terms
    print(f"  motion reads {reads_time:.2f} s; {steps} steps: translated at every step "
          f"{fresh:.2f} s, renamed {renamed:.2f} s ({fresh / renamed:.1f}x)", flush=True)
    compare_cnf(ground, reads, steps, renamed)


def compare_cnf(ground, reads, steps: int, z3_steps: float) -> None:
    """The CNF encoding (Glucose) of the same steps: its template, then the mapped steps,
    against z3's renamed steps."""
    from tampddl.solve.tampest.cnf import CnfSteps
    from tampddl.solve.tampest.encoding import Encoding, EncodingUnsupported

    try:
        cnf, template = seconds(lambda: CnfSteps(Encoding(ground, reads), steps))
    except EncodingUnsupported as error:
        print(f"  CNF: not finite ({error})", flush=True)
        return
    mapped = sum(seconds(cnf.add_step)[1] for _ in range(steps))
    print(f"  CNF: template {template:.2f} s ({cnf.template.count} clauses a step), "
          f"{steps} steps {mapped:.2f} s; z3's renamed steps / CNF's: "
          f"{z3_steps / max(mapped, 1e-9):.1f}x", flush=True)


def solve(tree: Path, domain: Path, problem: Path, timeout: float) -> dict:
    with tempfile.TemporaryDirectory() as folder:
        stats = Path(folder) / "stats.json"
        subprocess.run([sys.executable, "-m", "tampddl", "solve", str(domain), str(problem),
                        "--planner", "tampest", "--timeout", str(timeout), "--seed", "0",
                        "--stats-file", str(stats)], cwd=problem.parent,
                       env={**os.environ, "PYTHONPATH": str(tree)},
                       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, check=False)
        return json.loads(stats.read_text()) if stats.exists() else {"outcome": "no stats"}


def print_solve(tree: Path, document: dict) -> None:
    phases = ", ".join(f"{p.removesuffix('_time')} {document[p]:.1f}"
                       for p in PHASES if p in document)
    print(f"  solve ({tree}): {document['outcome']}; {phases} s; "
          f"lemmas {document.get('lemmas', '-')}, horizon {document.get('horizon', '-')}",
          flush=True)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("domain", type=Path)
    parser.add_argument("problems", type=Path, nargs="+")
    parser.add_argument("--steps", type=int, default=10, help="steps to encode (default 10)")
    parser.add_argument("--solve", action="store_true", help="also solve with each --tree")
    parser.add_argument("--timeout", type=float, default=60)
    parser.add_argument("--tree", type=Path, action="append",
                        help="source tree to solve with (repeatable; default: this one)")
    parser.add_argument("--no-up", action="store_true", help="skip UP's grounder (slow)")
    args = parser.parse_args()
    print(f"load average {os.getloadavg()[0]:.2f}", flush=True)
    for problem in args.problems:
        print(problem.name, flush=True)
        lifted = motion_problem(args.domain, problem)
        compare_grounding(lifted, not args.no_up)
        compare_encoding(lifted, args.steps)
        for tree in (args.tree or [HERE]) if args.solve else []:
            print_solve(tree, solve(tree.resolve(), args.domain.resolve(), problem.resolve(),
                                    args.timeout))
    print(f"load average {os.getloadavg()[0]:.2f}", flush=True)


if __name__ == "__main__":
    main()
