#!/usr/bin/env python3
"""The benchmark campaign on Downward Lab: instances × solver configurations, each run a
`tampddl solve` under a time and memory limit, parsed by `parser.py`, reported by Lab
(`report.html`) and by `paper.py` (Table 2 and Figure 3, beside the paper's numbers).

    python benchmarks/lab/experiment.py --all              # the reduced campaign, locally
    python benchmarks/lab/experiment.py --full --all       # the paper's grids and limit
    python benchmarks/lab/experiment.py --slurm --partition P build start   # on a cluster

Our options come first; what remains goes to Lab (step names, or --all). docs/benchmarks.md.
"""

from __future__ import annotations

import argparse
import math
import os
import shlex
import subprocess
import sys
from pathlib import Path

from lab import tools
from lab.environments import LocalEnvironment, SlurmEnvironment, is_run_step
from lab.experiment import Experiment

sys.path.insert(0, str(Path(__file__).resolve().parent))
from parser import make_parser  # noqa: E402  (benchmarks/lab/parser.py)

HERE = Path(__file__).resolve().parent
PROJECT = HERE.parents[1]
DOMAINS = ("doors", "maze", "delivery", "rovers")
DOMAINS_3D = ("maze3d", "delivery3d", "rovers3d")  # counted with their 2D twins in Table 2
PLANNERS = {"meta-tamer": "tamer", "meta-enhsp": "enhsp", "meta-fd": "fast-downward",
            "tampest": "tampest"}
ATTRIBUTES = ["coverage", "error", "outcome", "total_time", "plan_length",
              "task_planner_calls", "refinements_learned", "motion_queries"]


def options(argv: list[str]) -> tuple[argparse.Namespace, list[str]]:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0], add_help=False)
    parser.add_argument("--full", action="store_true",
                        help="the paper's grids, 1800 s and all refinement modes")
    parser.add_argument("--time-limit", type=int, help="seconds per run (default 60, --full 1800)")
    parser.add_argument("--memory-limit", type=int, default=8192,
                        help="MiB of address space per process of a run (Lab's limit)")
    parser.add_argument("--domains", default=",".join(DOMAINS + DOMAINS_3D),
                        help="comma-separated, each NAME or NAME:N (its first N instances); "
                        f"{', '.join(DOMAINS_3D)} are the 3D worlds (default: all seven)")
    parser.add_argument("--planners", default=",".join(PLANNERS),
                        help=f"of {', '.join(PLANNERS)}, pddlstream (when installed)")
    parser.add_argument("--refinements", help="modes, comma-separated (default all,none; "
                        "--full all,reachable,obstacles,none)")
    parser.add_argument("--motion-proofs", default="on", help="on, off or on,off")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--instances", type=int, default=0,
                        help="the first N instances of each domain's grid (default: all)")
    parser.add_argument("--processes", type=int, help="local runs at once (default: cores)")
    parser.add_argument("--slurm", action="store_true", help="Lab's Slurm environment")
    parser.add_argument("--partition", help="Slurm partition (with --slurm)")
    parser.add_argument("--qos", default="normal", help="Slurm quality of service")
    parser.add_argument("--slurm-time", help="Slurm's --time per job and array task (default: "
                        "its runs × (time limit + 30 s), plus 5 minutes)")
    parser.add_argument("--max-tasks", type=int, default=1000,
                        help="array tasks per job at most (below the cluster's MaxArraySize); "
                        "Lab puts ceil(runs / N) runs in each task")
    parser.add_argument("--slurm-dry-run", action="store_true",
                        help="with --slurm: write the job files, submit nothing")
    parser.add_argument("--name", help="experiment folder name (default: campaign or full)")
    return parser.parse_known_args(argv)


def our_options(argv: list[str], rest: list[str]) -> list[str]:
    """argv without what goes to Lab (`rest`, a subsequence of it): the options the Slurm step
    jobs must be given again to build the same experiment. Matched from the end, where Lab's
    steps are, so that an option's value equal to a step name (`--name build`) stays ours."""
    lab_args = iter(reversed(rest))
    pending = next(lab_args, None)
    ours = []
    for arg in reversed(argv):
        if arg == pending:
            pending = next(lab_args, None)
        else:
            ours.append(arg)
    return ours[::-1]


def instances(domain: str, grid: str, seed: int) -> list[tuple[Path, Path]]:
    """(domain, problem) files of a generated grid, generated first when missing."""
    if domain not in DOMAINS + DOMAINS_3D:
        sys.exit(f"experiment.py: unknown domain {domain!r} (one of "
                 f"{', '.join(DOMAINS + DOMAINS_3D)})")
    folder = HERE / "data" / f"{grid}-seed{seed}" / domain
    base, dim = (domain[:-2], "3d") if domain in DOMAINS_3D else (domain, "2d")
    if not (folder / "index.tsv").is_file():
        subprocess.run([sys.executable, "-m", "tampddl", "bench", "generate", base, "--dim", dim,
                        "--grid", grid, "--seed", str(seed), "-o", str(folder), "--force"],
                       check=True)
    rows = (folder / "index.tsv").read_text().splitlines()[1:]
    return [(folder / "domain.pddl", folder / row.split("\t")[1]) for row in rows]


def algorithms(opts: argparse.Namespace) -> dict[str, list[str]]:
    """Lab algorithm name -> the `tampddl solve` options it stands for."""
    modes = (opts.refinements or ("all,reachable,obstacles,none" if opts.full else "all,none"))
    chosen = {}
    for name in opts.planners.split(","):
        if name == "pddlstream":
            from tampddl.solve.pddlstream_run import missing_pddlstream

            if missing_pddlstream() is None:
                chosen["pddlstream-adaptive"] = ["--planner", "pddlstream:adaptive"]
            continue
        for mode in modes.split(","):
            for proofs in opts.motion_proofs.split(","):
                suffix = "" if proofs == "on" else "-noproofs"
                chosen[f"{name}-{mode}{suffix}"] = ["--planner", PLANNERS[name], "--refinements",
                                                    mode, "--motion-proofs", proofs]
    return chosen


class Cluster(SlurmEnvironment):
    """Lab's generic Slurm environment, its step jobs (build, parse, ...) given our options
    again: Lab's own step job calls the script with the step name alone, which would build the
    default campaign instead of this one. MAX_TASKS is at most the cluster's MaxArraySize - 1
    (`--max-tasks`)."""

    MAX_TASKS = 1000

    def __init__(self, argv: list[str], run_seconds: int, max_tasks: int, **kwargs) -> None:
        super().__init__(**kwargs)
        self.argv = argv  # our options, as given
        self.run_seconds = run_seconds  # what one run may take; 0 when --slurm-time is given
        self.MAX_TASKS = max_tasks

    def _get_step_job_body(self, step) -> str:
        command = [tools.get_python_executable(), str(Path(__file__).resolve()), *self.argv,
                   step.name]
        return f"cd {shlex.quote(os.getcwd())}\n{shlex.join(command)}\n"

    def _get_job_params(self, step, is_last: bool) -> dict:
        params = super()._get_job_params(step, is_last)
        if self.run_seconds:
            # A run-array task holds its runs; a step job (build, parse, ...) gets one run's
            # worth and the spare minutes, which reading every run's folder stays within.
            runs = self._get_num_runs_per_task() if is_run_step(step) else 1
            params["time_limit_per_task"] = slurm_time(runs * self.run_seconds + 300)
        return params


def slurm_time(seconds: int) -> str:
    """Seconds as Slurm's --time, minutes rounded up (D-HH:MM:SS has no seconds fraction)."""
    minutes = math.ceil(seconds / 60)
    return f"{minutes // 1440}-{minutes // 60 % 24:02d}:{minutes % 60:02d}:00"


class JobFilesOnly(Cluster):
    """The same, writing every job file but calling no `sbatch` (there is no cluster here)."""

    def _submit_job(self, job_file, dependency=None):
        print(f"would submit {job_file}" + (f" after job {dependency}" if dependency else ""))
        return str(int(dependency or 0) + 1)


def environment(opts: argparse.Namespace, argv: list[str], limit: int):
    if opts.slurm:
        kind = JobFilesOnly if opts.slurm_dry_run else Cluster
        # A run's Lab limit is limit + 30 s (see build); its Python starts in a few seconds.
        return kind(argv, 0 if opts.slurm_time else limit + 40, opts.max_tasks,
                    partition=opts.partition, qos=opts.qos,
                    time_limit_per_task=opts.slurm_time,
                    memory_per_cpu=f"{opts.memory_limit}M",
                    export=["PATH", "PYTHONPATH", "PDDLSTREAM_HOME"])
    return LocalEnvironment(processes=opts.processes or os.cpu_count())


def build(opts: argparse.Namespace, argv: list[str] = ()) -> Experiment:
    """The experiment; `argv` are our options as given, for the Slurm step jobs."""
    limit = opts.time_limit or (1800 if opts.full else 60)
    name = opts.name or ("full" if opts.full else "campaign")
    exp = Experiment(path=str(HERE / "experiments" / name),
                     environment=environment(opts, list(argv), limit))
    exp.add_parser(make_parser())
    grid = "paper" if opts.full else "small"
    for spec in opts.domains.split(","):
        domain, _, count = spec.partition(":")
        chosen = instances(domain, grid, opts.seed)
        for domain_file, problem in chosen[:int(count or opts.instances or len(chosen))]:
            for algo, flags in algorithms(opts).items():
                run = exp.add_run()
                # Lab's memory limit caps the address space; the JVM (ENHSP) reserves far
                # more than its heap (class space, code cache), so its heap gets a quarter.
                java = (f"JAVA_TOOL_OPTIONS=-Xmx{opts.memory_limit // 4}m "
                        "-XX:CompressedClassSpaceSize=256m -XX:ReservedCodeCacheSize=128m")
                run.add_command("solve", ["env", java, sys.executable, "-m", "tampddl", "solve",
                                          str(domain_file), str(problem), *flags,
                                          "--timeout", str(limit), "--seed", str(opts.seed),
                                          "--stats-file", "stats.json"],
                                time_limit=limit + 30, memory_limit=opts.memory_limit)
                run.set_property("domain", domain)
                run.set_property("problem", problem.stem)
                run.set_property("algorithm", algo)
                run.set_property("time_limit", limit)
                run.set_property("id", [algo, domain, problem.stem])
    exp.add_step("build", exp.build)
    exp.add_step("start", exp.start_runs)
    exp.add_step("parse", exp.parse)
    exp.add_fetcher(name="fetch")
    add_reports(exp, limit, name)
    return exp


def add_reports(exp: Experiment, limit: int, name: str) -> None:
    from downward.reports.absolute import AbsoluteReport

    exp.add_report(AbsoluteReport(attributes=ATTRIBUTES), outfile="report.html")
    out = PROJECT / "docs" / "results" / name
    exp.add_step("paper", make_paper, exp.eval_dir, out, limit)


def make_paper(eval_dir: str, out: Path, limit: int) -> None:
    """paper.py on the fetched properties (a step returns None when it succeeds)."""
    subprocess.run([sys.executable, str(HERE / "paper.py"), eval_dir, "-o", str(out),
                    "--time-limit", str(limit)], check=True)


def main() -> None:
    opts, rest = options(sys.argv[1:])
    ours = our_options(sys.argv[1:], rest)
    sys.argv = [sys.argv[0], *rest]
    build(opts, ours).run_steps()


if __name__ == "__main__":
    main()
