#!/usr/bin/env python3
"""A one-node Slurm cluster on this machine, for testing the campaign's Slurm path for real.

    python benchmarks/lab/slurm_localhost.py start    # prints the SLURM_CONF line to export
    python benchmarks/lab/slurm_localhost.py stop
    python benchmarks/lab/slurm_localhost.py status

`start` installs Debian's `slurm-wlm` and `munge` with apt when they are missing (root only),
writes munge's key and a slurm.conf (one node: this host, its cores, a bit less than its free
memory; partition `debug`) under FOLDER (default: $TMPDIR/tampddl-slurm), starts munged,
slurmctld and slurmd with their PID files there and waits until `sinfo` shows the node idle.
Daemons already running from FOLDER are kept, so `start` can be re-run. `stop` ends the
daemons whose PID files are in FOLDER, and nothing else. Clients need SLURM_CONF=FOLDER/slurm.conf.
"""

from __future__ import annotations

import argparse
import os
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time
from pathlib import Path

DEFAULT_FOLDER = Path(tempfile.gettempdir()) / "tampddl-slurm"
DAEMONS = ("munged", "slurmctld", "slurmd")  # started in this order, stopped in reverse
PACKAGES = ("slurm-wlm", "munge")


class Unavailable(RuntimeError):
    """Slurm cannot be installed or started here (the tests skip with this reason)."""


def log(message: str) -> None:
    print(f"slurm-localhost: {message}", flush=True)


def missing_programs() -> list[str]:
    return [name for name in (*DAEMONS, "mungekey", "sbatch", "sinfo")
            if shutil.which(name) is None and not Path("/usr/sbin", name).exists()]


def install() -> None:
    """apt-get install the two Debian packages when a program of theirs is missing."""
    missing = missing_programs()
    if not missing:
        return
    if os.geteuid() != 0 or shutil.which("apt-get") is None:
        raise Unavailable(f"{', '.join(missing)} missing, and installing needs root and apt-get")
    log(f"{', '.join(missing)} missing: installing {' '.join(PACKAGES)} with apt-get")
    command = ["apt-get", "install", "-y", "--no-install-recommends", *PACKAGES]
    env = {**os.environ, "DEBIAN_FRONTEND": "noninteractive"}
    if subprocess.run(command, env=env).returncode != 0:
        # A fresh machine has no package lists yet.
        subprocess.run(["apt-get", "update"], env=env, check=False)
        if subprocess.run(command, env=env).returncode != 0:
            raise Unavailable(f"apt-get install {' '.join(PACKAGES)} failed")


def program(name: str) -> str:
    """Daemons live in /usr/sbin, which a user's PATH may leave out."""
    return shutil.which(name) or str(Path("/usr/sbin", name))


def free_mib() -> int:
    """MemAvailable, the memory a node can promise without taking it from others."""
    for line in Path("/proc/meminfo").read_text().splitlines():
        if line.startswith("MemAvailable:"):
            return int(line.split()[1]) // 1024
    raise Unavailable("no MemAvailable in /proc/meminfo")


def slurm_conf(folder: Path, host: str) -> str:
    memory = int(free_mib() * 0.9)  # a bit less than free: slurmd drains a node short of it
    return "\n".join([
        "ClusterName=tampddl-localhost",
        f"SlurmctldHost={host}(127.0.0.1)",
        "SlurmUser=root",
        "SlurmdUser=root",
        # Our own munge socket: the machine's /run/munge belongs to no one here.
        f"AuthInfo=socket={folder / 'munge' / 'munge.socket'}",
        "AuthType=auth/munge",
        "CredType=cred/munge",
        "MpiDefault=none",
        "ProctrackType=proctrack/linuxproc",
        "TaskPlugin=task/none",
        "JobAcctGatherType=jobacct_gather/none",
        "AccountingStorageType=accounting_storage/none",
        "SelectType=select/cons_tres",
        "SelectTypeParameters=CR_Core_Memory",  # --mem-per-cpu is then a real request
        "ReturnToService=2",
        f"StateSaveLocation={folder / 'state'}",
        f"SlurmdSpoolDir={folder / 'spool'}",
        f"SlurmctldPidFile={folder / 'slurmctld.pid'}",
        f"SlurmdPidFile={folder / 'slurmd.pid'}",
        f"SlurmctldLogFile={folder / 'slurmctld.log'}",
        f"SlurmdLogFile={folder / 'slurmd.log'}",
        f"PlugStackConfig={folder / 'plugstack.conf'}",
        f"NodeName={host} NodeAddr=127.0.0.1 CPUs={os.cpu_count()} RealMemory={memory} "
        "State=UNKNOWN",
        "PartitionName=debug Nodes=ALL Default=YES MaxTime=INFINITE State=UP",
        "",
    ])


def pid_file(folder: Path, daemon: str) -> Path:
    return folder / ("munge" if daemon == "munged" else "") / f"{daemon}.pid"


def running_pid(folder: Path, daemon: str) -> int | None:
    """The PID in the daemon's PID file, if that process is this daemon started from folder
    (a stale file's PID may since belong to anything else)."""
    path = pid_file(folder, daemon)
    try:
        pid = int(path.read_text().split()[0])
        command = Path(f"/proc/{pid}/cmdline").read_bytes().replace(b"\0", b" ").decode()
    except (OSError, ValueError, IndexError):
        return None
    return pid if daemon in command and str(folder) in command else None


def write_config(folder: Path) -> Path:
    for sub in ("munge", "state", "spool"):
        (folder / sub).mkdir(parents=True, exist_ok=True)
    (folder / "munge").chmod(0o700)
    key = folder / "munge" / "munge.key"
    if not key.is_file():
        subprocess.run([program("mungekey"), "--create", f"--keyfile={key}"], check=True)
        key.chmod(0o600)
    (folder / "plugstack.conf").write_text("")  # no SPANK plugins of the machine's
    conf = folder / "slurm.conf"
    conf.write_text(slurm_conf(folder, socket.gethostname().split(".")[0]))
    return conf


def daemon_command(folder: Path, daemon: str, conf: Path) -> list[str]:
    if daemon == "munged":
        munge = folder / "munge"
        return [program("munged"), "--force", f"--socket={munge / 'munge.socket'}",
                f"--key-file={munge / 'munge.key'}", f"--pid-file={pid_file(folder, daemon)}",
                f"--log-file={munge / 'munged.log'}", f"--seed-file={munge / 'munged.seed'}"]
    # -f names our config on the command line, which is how running_pid knows them; -c: a
    # new slurmctld starts with no jobs (an earlier one's, killed, would otherwise come back).
    return [program(daemon), "-f", str(conf), *(["-c"] if daemon == "slurmctld" else [])]


def start_daemon(folder: Path, daemon: str, conf: Path) -> bool:
    """Start the daemon unless it runs already; True when this call started it."""
    if running_pid(folder, daemon):
        log(f"{daemon} already running (pid {running_pid(folder, daemon)})")
        return False
    env = {**os.environ, "SLURM_CONF": str(conf)}
    subprocess.run(daemon_command(folder, daemon, conf), env=env, check=True)
    for _ in range(100):  # the daemons fork; the PID file comes a moment later
        if running_pid(folder, daemon):
            log(f"started {daemon} (pid {running_pid(folder, daemon)})")
            return True
        time.sleep(0.1)
    raise Unavailable(f"{daemon} did not start; see the logs in {folder}")


def sinfo_state(conf: Path) -> str:
    done = subprocess.run(["sinfo", "-h", "-N", "-o", "%t"], capture_output=True, text=True,
                          env={**os.environ, "SLURM_CONF": str(conf)})
    return done.stdout.strip() if done.returncode == 0 else ""


def wait_idle(conf: Path, seconds: float = 60) -> None:
    deadline = time.monotonic() + seconds
    state = ""
    while time.monotonic() < deadline:
        state = sinfo_state(conf)
        if state in ("idle", "mix", "alloc"):  # a re-run may find our own jobs running
            log(f"node {state}; export SLURM_CONF={conf}")
            return
        time.sleep(0.5)
    raise Unavailable(f"the node is {state or 'unknown'} after {seconds:.0f} s, not idle")


def start(folder: Path = DEFAULT_FOLDER) -> tuple[Path, list[str]]:
    """Start (or keep) the cluster: the slurm.conf clients need as SLURM_CONF, and the daemons
    this call started (what its caller stops again)."""
    install()
    if os.geteuid() != 0:
        raise Unavailable("the daemons run as root here (SlurmUser=root)")
    folder = folder.resolve()
    conf = folder / "slurm.conf"
    if not all(running_pid(folder, daemon) for daemon in DAEMONS):
        conf = write_config(folder)  # slurmctld re-reads it on start only
    started = [daemon for daemon in DAEMONS if start_daemon(folder, daemon, conf)]
    wait_idle(conf)
    return conf, started


def cancel_jobs(conf: Path, seconds: float = 60) -> None:
    """Cancel every job of this cluster and wait until they are gone: slurmd's end leaves its
    jobs' processes running, and slurmctld's leaves them unaccounted."""
    env = {**os.environ, "SLURM_CONF": str(conf)}
    jobs = subprocess.run(["squeue", "-h", "-o", "%A"], capture_output=True, text=True, env=env)
    if jobs.returncode != 0 or not jobs.stdout.split():
        return
    log(f"cancelling {len(jobs.stdout.split())} job(s) still queued or running")
    subprocess.run(["scancel", *jobs.stdout.split()], env=env, check=False)
    deadline = time.monotonic() + seconds
    while time.monotonic() < deadline:
        left = subprocess.run(["squeue", "-h", "-o", "%A"], capture_output=True, text=True,
                              env=env)
        if left.returncode != 0 or not left.stdout.strip():
            return
        time.sleep(0.5)


def stop(folder: Path = DEFAULT_FOLDER, daemons: tuple[str, ...] | list[str] = DAEMONS) -> None:
    """End those of the daemons started from folder (by their PID files), slurmd first; the
    cluster's jobs are cancelled first when its slurmctld is among them."""
    folder = folder.resolve()
    if "slurmctld" in daemons and running_pid(folder, "slurmctld"):
        cancel_jobs(folder / "slurm.conf")
    for daemon in [name for name in reversed(DAEMONS) if name in daemons]:
        pid = running_pid(folder, daemon)
        if pid is None:
            continue
        os.kill(pid, signal.SIGTERM)
        for _ in range(100):
            if running_pid(folder, daemon) is None:
                break
            time.sleep(0.1)
        else:
            os.kill(pid, signal.SIGKILL)
        log(f"stopped {daemon} (pid {pid})")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("action", choices=("start", "stop", "status"))
    parser.add_argument("--folder", type=Path, default=DEFAULT_FOLDER,
                        help=f"config, state, PID files and logs (default {DEFAULT_FOLDER})")
    opts = parser.parse_args()
    try:
        if opts.action == "start":
            start(opts.folder)
        elif opts.action == "stop":
            stop(opts.folder)
        else:
            for daemon in DAEMONS:
                pid = running_pid(opts.folder.resolve(), daemon)
                print(f"{daemon}: {f'running (pid {pid})' if pid else 'not running'}")
    except Unavailable as error:
        sys.exit(f"slurm-localhost: {error}")


if __name__ == "__main__":
    main()
