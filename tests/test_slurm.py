"""The campaign on a real one-node Slurm (benchmarks/lab/slurm_check.py, `make test-slurm`):
submitted through Lab's Slurm environment, its outcomes equal to the same runs done locally.
Skipped where Slurm cannot be installed or started (not root, no apt-get)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

pytest.importorskip("lab")
LAB = Path(__file__).resolve().parents[1] / "benchmarks" / "lab"
sys.path.insert(0, str(LAB))


@pytest.mark.slow
def test_a_slurm_campaign_agrees_with_the_local_one() -> None:
    import slurm_localhost  # benchmarks/lab/slurm_localhost.py

    try:
        _, started = slurm_localhost.start()
    except slurm_localhost.Unavailable as error:
        pytest.skip(f"no Slurm here: {error}")
    try:
        # The check keeps the daemons this test started; the test stops them.
        done = subprocess.run([sys.executable, str(LAB / "slurm_check.py")],
                              capture_output=True, text=True, timeout=1800)
    finally:
        slurm_localhost.stop(daemons=started)
    assert done.returncode == 0, done.stdout[-3000:] + done.stderr[-3000:]
    assert "8 of 8 runs agree" in done.stdout
    assert " slurm-check-02-start " in done.stdout  # the run array seen in Slurm's queue
