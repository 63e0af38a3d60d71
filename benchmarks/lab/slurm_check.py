#!/usr/bin/env python3
"""The campaign's Slurm path for real (`make test-slurm`): a one-node Slurm on this machine
(`slurm_localhost.py`), a small campaign submitted through `experiment.py --slurm` as a cluster
user submits one, waited for in Slurm's queue, fetched and reported; the same runs locally;
and the two tables compared run by run on solved or not (times differ, outcomes must not).

    python benchmarks/lab/slurm_check.py [--folder DIR] [--timeout S]

Prints `squeue` while the jobs wait, each run's outcome on both sides, the time to submit,
wait and fetch, and `N of N runs agree`; exits 1 when a run disagrees or is missing. The
daemons it started are stopped at the end, also when a step fails or it is interrupted.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import slurm_localhost  # noqa: E402  (benchmarks/lab/slurm_localhost.py)

HERE = Path(__file__).resolve().parent
NAME = "slurm-check"
# The first 2 Doors instances × the 4 solvers, refinements all: 8 runs of 5-25 s even on a
# loaded machine, far from the limit, so that their outcomes do not hang on the load.
# (Delivery's runs, a few seconds alone, came within a second of 60 s at load 7.)
CAMPAIGN = ["--domains", "doors:2", "--planners", "meta-tamer,meta-enhsp,meta-fd,tampest",
            "--refinements", "all", "--time-limit", "60"]
SLURM = ["--slurm", "--partition", "debug", "--qos", "normal", "--memory-limit", "8192",
         "--slurm-time", "00:15:00"]


def experiment(args: list[str], env: dict[str, str]) -> float:
    """experiment.py with args; its seconds. Lab's output goes through to the log."""
    began = time.monotonic()
    subprocess.run([sys.executable, str(HERE / "experiment.py"), *args], env=env, check=True,
                   stdin=subprocess.DEVNULL)  # Lab asks before replacing; we never answer
    return time.monotonic() - began


def clear(name: str) -> None:
    """An earlier check's folders: Lab would ask before replacing them."""
    for suffix in ("", "-eval", "-grid-steps"):
        shutil.rmtree(HERE / "experiments" / f"{name}{suffix}", ignore_errors=True)


def queue(env: dict[str, str]) -> list[str]:
    """squeue's lines of this check's jobs (Lab names them after the experiment); without the
    time column, so that a line changes only when a job changes state."""
    done = subprocess.run(["squeue", "-o", "%.10i %.9P %.24j %.8u %.2t %.5D %R"],
                          capture_output=True, text=True, env=env, check=True)
    header, *lines = done.stdout.splitlines()
    return [header] + [line for line in lines if f" {NAME}-" in line]


def wait(env: dict[str, str], timeout: float) -> float:
    """Until none of the jobs is in the queue, squeue printed as it changes; its seconds."""
    began = time.monotonic()
    shown: list[str] = []
    while True:
        lines = queue(env)
        if lines != shown:
            print("\n".join([f"squeue at {time.monotonic() - began:5.1f} s:", *lines]),
                  flush=True)
            shown = lines
        if len(lines) == 1:
            return time.monotonic() - began
        if time.monotonic() - began > timeout:
            raise SystemExit(f"slurm_check: jobs still queued after {timeout:.0f} s")
        time.sleep(2)


def outcomes(name: str) -> dict[str, tuple[int, str]]:
    """Run id -> (coverage, outcome) from a fetched campaign's properties."""
    path = HERE / "experiments" / f"{name}-eval" / "properties"
    runs = json.loads(path.read_text()).values()
    return {"-".join(run["id"]): (run.get("coverage", 0), run.get("outcome", "?"))
            for run in runs}


def compare(slurm: dict, local: dict) -> int:
    """Print each run on both sides; the number of runs that agree on solved or not."""
    print(f"{'run':44} {'slurm':>14} {'local':>14}  agree")
    agreed = 0
    for run in sorted(slurm.keys() | local.keys()):
        ours, theirs = slurm.get(run, (None, "missing")), local.get(run, (None, "missing"))
        same = ours[0] is not None and ours[0] == theirs[0]
        agreed += same
        print(f"{run:44} {ours[1]:>14} {theirs[1]:>14}  {'yes' if same else 'NO'}")
    return agreed


def check(conf: Path, timeout: float) -> bool:
    env = {**os.environ, "SLURM_CONF": str(conf)}
    for name in (NAME, f"{NAME}-local"):
        clear(name)
    slurm_args = [*CAMPAIGN, *SLURM, "--name", NAME]
    submit = experiment([*slurm_args, "build", "start", "parse"], env)
    waited = wait(env, timeout)
    errors = HERE / "experiments" / f"{NAME}-grid-steps" / "slurm.err"
    if errors.is_file() and errors.read_text().strip():
        print(f"{errors}:\n{errors.read_text()}")
    # Without the run step among them, Lab runs these steps here, as on a login node.
    fetch = experiment([*slurm_args, "fetch", "report.html"], env)
    local = experiment([*CAMPAIGN, "--processes", "2", "--name", f"{NAME}-local",
                        "build", "start", "parse", "fetch", "report.html"], env)
    slurm_runs, local_runs = outcomes(NAME), outcomes(f"{NAME}-local")
    agreed = compare(slurm_runs, local_runs)
    total = len(slurm_runs.keys() | local_runs.keys())
    print(f"submit {submit:.1f} s, wait in Slurm {waited:.1f} s, fetch and report "
          f"{fetch:.1f} s; the same runs locally {local:.1f} s")
    print(f"{agreed} of {total} runs agree on solved/unsolved (Slurm against local)")
    return total > 0 and agreed == total


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--folder", type=Path, default=slurm_localhost.DEFAULT_FOLDER,
                        help="the cluster's folder (slurm_localhost.py)")
    parser.add_argument("--timeout", type=float, default=900,
                        help="seconds to wait for the jobs (default 900)")
    opts = parser.parse_args()
    # A SIGTERM (make interrupted, a CI timeout) unwinds like Ctrl-C, through `finally`.
    signal.signal(signal.SIGTERM, lambda *_: sys.exit("slurm_check: terminated"))
    try:
        conf, started = slurm_localhost.start(opts.folder)
    except slurm_localhost.Unavailable as error:
        sys.exit(f"slurm_check: no Slurm here: {error}")
    try:
        agreed = check(conf, opts.timeout)
    finally:
        slurm_localhost.stop(opts.folder, started)
    sys.exit(0 if agreed else 1)


if __name__ == "__main__":
    main()
