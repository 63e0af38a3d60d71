"""The Lab campaign's parser on a real `tampddl solve` run, and the Slurm variant as far as
its job files (there is no cluster here)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

pytest.importorskip("lab")
LAB = Path(__file__).resolve().parents[1] / "benchmarks" / "lab"
sys.path.insert(0, str(LAB))


def parse(run_dir: Path, log: str) -> dict:
    import os

    from parser import read_exit_line, read_stats, summarise  # benchmarks/lab/parser.py

    props: dict = {}
    here = Path.cwd()
    os.chdir(run_dir)
    try:
        for function in (read_stats, read_exit_line, summarise):
            function(log, props)
    finally:
        os.chdir(here)
    return props


def test_parser_reads_a_solved_run_and_a_timed_out_one(tmp_path: Path, examples_dir) -> None:
    domain, problem = examples_dir / "doors" / "domain.pddl", examples_dir / "doors" / "doors-1.pddl"
    done = subprocess.run([sys.executable, "-m", "tampddl", "solve", str(domain), str(problem),
                           "--stats-file", str(tmp_path / "stats.json")],
                          capture_output=True, text=True, timeout=120)
    props = parse(tmp_path, done.stdout + done.stderr)
    assert props["coverage"] == 1 and props["error"] == "success"
    assert props["plan_length"] == 3 and props["task_planner_calls"] >= 1
    killed = tmp_path / "killed"
    killed.mkdir()
    props = parse(killed, "")  # Lab's limit struck before solve printed anything
    assert props["coverage"] == 0 and props["outcome"] == "crashed"


def test_slurm_variant_writes_its_job_files(tmp_path: Path) -> None:
    name = f"slurm-test-{tmp_path.name}"
    done = subprocess.run([sys.executable, str(LAB / "experiment.py"), "--slurm",
                           "--slurm-dry-run", "--partition", "p", "--domains", "doors",
                           "--instances", "1", "--planners", "tampest", "--refinements", "all",
                           "--name", name, "--all"], capture_output=True, text=True, timeout=300)
    jobs = LAB / "experiments" / f"{name}-grid-steps"
    try:
        assert done.returncode == 0, done.stderr[-2000:]
        start = (jobs / f"{name}-02-start").read_text()
        assert "#SBATCH --partition=p" in start and "#SBATCH --array=1-1" in start
        # one run of 60 s + Lab's 30 s + 10 s to start, 5 minutes spare: 7 minutes
        assert "#SBATCH --time=0-00:07:00" in start
        # A step job builds this experiment again, so it must be given the same options.
        parse = (jobs / f"{name}-03-parse").read_text().splitlines()[-1]
        assert parse.endswith(f"--name {name} parse") and "--domains doors" in parse
        assert "would submit" in done.stdout
    finally:
        import shutil

        for path in LAB.glob(f"experiments/{name}*"):
            shutil.rmtree(path, ignore_errors=True)


def test_our_options_are_argv_without_labs() -> None:
    from experiment import our_options  # benchmarks/lab/experiment.py

    argv = ["--name", "build", "--slurm", "build", "--all"]
    assert our_options(argv, ["build", "--all"]) == ["--name", "build", "--slurm"]


def test_3d_domains_are_campaign_domains(tmp_path: Path) -> None:
    name = f"slurm-3d-test-{tmp_path.name}"
    done = subprocess.run([sys.executable, str(LAB / "experiment.py"), "--domains", "maze3d:1",
                           "--planners", "tampest", "--refinements", "all", "--name", name,
                           "build"], capture_output=True, text=True, timeout=300)
    try:
        assert done.returncode == 0, done.stderr[-2000:]
        runs = list((LAB / "experiments" / name).glob("runs-*/*/run"))
        assert len(runs) == 1 and "maze3d-1-0.pddl" in runs[0].read_text()
        manifest = LAB / "data" / "small-seed0" / "maze3d" / "maze3d-1-0.yaml"
        assert "mesh: maze3d.stl" in manifest.read_text()
        unknown = subprocess.run([sys.executable, str(LAB / "experiment.py"), "--domains",
                                  "doors3d", "--name", name, "build"], capture_output=True,
                                 text=True, timeout=300)
        assert unknown.returncode != 0 and "unknown domain 'doors3d'" in unknown.stderr
    finally:
        import shutil

        for path in LAB.glob(f"experiments/{name}*"):
            shutil.rmtree(path, ignore_errors=True)


def test_table_2_counts_a_3d_domain_with_its_2d_twin() -> None:
    """The paper's Maze count (of 220) is over 2D and 3D worlds; Doors is 2D only."""
    from paper import table  # benchmarks/lab/paper.py

    runs = [{"domain": "maze", "algorithm": "tampest-all", "coverage": 1},
            {"domain": "maze3d", "algorithm": "tampest-all", "coverage": 1},
            {"domain": "maze3d", "algorithm": "tampest-all", "coverage": 0},
            {"domain": "doors", "algorithm": "tampest-none", "coverage": 1}]
    header, rows = table(runs)
    assert header[:2] == ["domain", "worlds"]
    assert rows == [["doors", "2D", "tampest", "none", "1", "1", "17 (of 24)"],
                    ["maze", "2D+3D", "tampest", "all", "2", "3", "164 (of 220)"]]
