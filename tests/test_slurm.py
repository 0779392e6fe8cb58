"""The workflow on a real SLURM cluster through the SLURM executor plugin.

A private single-node cluster is brought up on localhost from Debian's packages (munge,
slurmctld, slurmd, slurm-client): its own munge key and socket, slurm.conf, state, spool and
logs, all in a temporary directory, on free ports, without accounting.  Snakemake then runs
the CI campaign's cheapest jobs (contact_properties, one fill and one simulate) through
`--workflow-profile workflow/profiles/slurm`, polling job status with squeue (there is no
slurmdbd, so sacct cannot answer).  Every daemon is stopped afterwards, pass or fail.

Needs root and the packages (`apt-get install -y --no-install-recommends munge slurmctld
slurmd slurm-client`); without them the test is skipped, except in CI (CI set in the
environment), where it fails instead, so CI cannot skip it silently.
"""
import getpass
import os
import pathlib
import shutil
import signal
import socket
import subprocess
import time

import pytest
from conftest import copy_checkout, in_ci, planned_jobs

DAEMONS = ("munged", "slurmctld", "slurmd")
CLIENTS = ("sbatch", "squeue", "sinfo", "scontrol", "scancel", "srun")
# The CI campaign's cheapest chain (fills and runs of case B take a few seconds each).
TARGETS = ("results/engine/contact_properties.csv", "results/runs/B/chi0_R0.0875_s1.nc")


def which(name):
    return shutil.which(name) or shutil.which(name, path="/usr/sbin:/sbin:/usr/bin:/bin")


def require_slurm():
    """Skip (fail in CI) unless the SLURM and munge binaries are installed and we are root."""
    missing = [b for b in DAEMONS + CLIENTS if which(b) is None]
    reasons = []
    if missing:
        reasons.append("SLURM/munge binaries not installed: " + ", ".join(missing)
                       + " (apt-get install -y --no-install-recommends munge slurmctld slurmd slurm-client)")
    if os.geteuid() != 0:
        reasons.append("the single-node SLURM test runs slurmd and slurmctld as root")
    if reasons:
        if in_ci():
            pytest.fail("CI is set, so the SLURM test must run: " + "; ".join(reasons), pytrace=False)
        pytest.skip("; ".join(reasons))


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def wait_until(predicate, timeout, what):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if predicate():
            return
        time.sleep(0.5)
    raise TimeoutError(f"timed out after {timeout} s waiting for {what}")


class LocalSlurm:
    """munged + slurmctld + slurmd in the foreground, as children of this process."""

    def __init__(self, base):
        self.base = pathlib.Path(base)
        self.conf = self.base / "slurm.conf"
        self.procs = {}
        self.env = dict(os.environ, SLURM_CONF=str(self.conf))
        # The jobstep executor runs each job's command with `srun` after dropping every SLURM_*
        # variable but the job's identity, SLURM_CONF included: a real cluster's srun reads
        # /etc/slurm/slurm.conf (or the configless cache), this private one needs a wrapper
        # that puts the variable back.  sbatch --export=ALL carries PATH into the job.
        bindir = self.base / "bin"
        bindir.mkdir()
        wrapper = bindir / "srun"
        wrapper.write_text(f'#!/bin/sh\nSLURM_CONF="{self.conf}" exec "{which("srun")}" "$@"\n')
        wrapper.chmod(0o755)
        self.env["PATH"] = f"{bindir}{os.pathsep}{self.env.get('PATH', '')}"

    def run(self, *args, timeout=30, check=True):
        return subprocess.run([which(args[0]), *args[1:]], env=self.env, capture_output=True, text=True,
                              timeout=timeout, check=check)

    def log(self, name):
        path = self.base / "log" / f"{name}.log"
        return path.read_text(errors="replace")[-3000:] if path.exists() else "(no log)"

    def spawn(self, name, *args):
        out = open(self.base / "log" / f"{name}.out", "w")
        self.procs[name] = subprocess.Popen([which(name), *args], env=self.env, stdout=out, stderr=subprocess.STDOUT,
                                            stdin=subprocess.DEVNULL, start_new_session=True)
        out.close()

    def check_alive(self, name):
        if self.procs[name].poll() is not None:
            raise RuntimeError(f"{name} exited with {self.procs[name].returncode}:\n{self.log(name)}\n"
                               + (self.base / "log" / f"{name}.out").read_text())
        return True

    def start(self):
        b = self.base
        for d in ("munge", "state", "spool", "log"):
            (b / d).mkdir(mode=0o700)
        # munge: a private key and socket (never the system's /etc/munge, /run/munge)
        key = b / "munge" / "munge.key"
        key.write_bytes(os.urandom(128))
        key.chmod(0o600)
        self.socket = b / "munge" / "munge.socket"
        # --force: munged refuses sockets under directories that are not world-searchable
        # (pytest's tmp_path is 0700)
        self.spawn("munged", "--foreground", "--force", f"--socket={self.socket}", f"--key-file={key}",
                   f"--pid-file={b / 'munge' / 'munged.pid'}", f"--log-file={b / 'log' / 'munged.log'}",
                   f"--seed-file={b / 'munge' / 'munged.seed'}")
        wait_until(lambda: self.check_alive("munged") and self.socket.exists(), 30, "the munge socket")

        # the node's line as slurmd detects it (CPUs, sockets, cores, RealMemory)
        node = next(ln for ln in self.run("slurmd", "-C").stdout.splitlines() if ln.startswith("NodeName="))
        self.node = node.split()[0].split("=", 1)[1]
        self.conf.write_text(f"""\
ClusterName=silotest
SlurmctldHost={self.node}(127.0.0.1)
SlurmctldPort={free_port()}
SlurmdPort={free_port()}
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket={self.socket}
StateSaveLocation={b / 'state'}
SlurmdSpoolDir={b / 'spool'}
SlurmctldPidFile={b / 'slurmctld.pid'}
SlurmdPidFile={b / 'slurmd.pid'}
SlurmctldLogFile={b / 'log' / 'slurmctld.log'}
SlurmdLogFile={b / 'log' / 'slurmd.log'}
MailProg=/bin/true
# no cgroups: plain /proc process tracking, no task binding
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core_Memory
# no accounting: no slurmdbd, sacct cannot answer, the plugin must poll squeue
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
JobCompType=jobcomp/none
# squeue keeps finished jobs this long; the plugin uses squeue only if MinJobAge is at least
# 3 x its first status-check delay
MinJobAge=300
MpiDefault=none
ReturnToService=2
{node} NodeAddr=127.0.0.1 State=UNKNOWN
PartitionName=debug Nodes={self.node} Default=YES MaxTime=INFINITE State=UP
""")
        self.spawn("slurmctld", "-D", "-f", str(self.conf))
        wait_until(lambda: self.check_alive("slurmctld") and self.run("scontrol", "ping", check=False).returncode == 0,
                   60, "slurmctld to answer")
        self.spawn("slurmd", "-D", "-N", self.node, "-f", str(self.conf))

        def node_idle():
            self.check_alive("slurmd")
            state = self.run("sinfo", "--noheader", "--Node", "--format=%t", check=False).stdout.strip()
            return state == "idle"
        try:
            wait_until(node_idle, 90, "the node to be idle in sinfo")
        except TimeoutError as e:
            raise RuntimeError(f"{e}\n{self.run('sinfo', '-N', '-l', check=False).stdout}\n"
                               f"{self.log('slurmctld')}\n{self.log('slurmd')}") from None

    def stop(self):
        """Cancel every job, then stop slurmd, slurmctld and munged (SIGTERM, then SIGKILL)."""
        if "slurmctld" in self.procs and self.procs["slurmctld"].poll() is None:
            try:
                self.run("scancel", f"--user={getpass.getuser()}", check=False)
                wait_until(lambda: not self.run("squeue", "--noheader", "--states=PENDING,RUNNING,COMPLETING",
                                                check=False).stdout.strip(), 30, "cancelled jobs to end")
                # each slurmstepd removes its socket (spool/<node>_<job>.<step>) when it exits
                wait_until(lambda: not list((self.base / "spool").glob(f"{self.node}_*")), 30,
                           "the job steps to exit")
            except (subprocess.SubprocessError, TimeoutError, OSError):
                pass
        for name in ("slurmd", "slurmctld", "munged"):
            proc = self.procs.get(name)
            if proc is None:
                continue
            if proc.poll() is None:
                proc.send_signal(signal.SIGTERM)
                try:
                    proc.wait(timeout=20)
                except subprocess.TimeoutExpired:
                    proc.kill()
                    proc.wait(timeout=20)
            # children left in the daemon's session (slurmctld's slurmscriptd)
            try:
                os.killpg(proc.pid, signal.SIGKILL)
            except (ProcessLookupError, PermissionError):
                pass


@pytest.fixture(scope="module")
def slurm_cluster(tmp_path_factory):
    require_slurm()
    cluster = LocalSlurm(tmp_path_factory.mktemp("slurm"))
    try:
        cluster.start()
        yield cluster
    finally:
        cluster.stop()


def test_profile_dry_run(tmp_path):
    """The SLURM profile parses and plans the jobs of the targets (no cluster needed)."""
    work = copy_checkout(tmp_path)
    jobs = planned_jobs(work, *TARGETS, "--workflow-profile", "workflow/profiles/slurm", "--configfile", "config/ci.yaml")
    assert jobs == {"contact_properties": 1, "fill": 1, "simulate": 1}, jobs


@pytest.mark.slurm
def test_workflow_runs_through_slurm(slurm_cluster, tmp_path):
    """contact_properties, one fill and one simulate of the CI campaign run as SLURM jobs of a
    single-node cluster without accounting; the outputs are valid and squeue saw every job
    complete."""
    import pandas as pd
    import xarray as xr

    work = copy_checkout(tmp_path)
    cmd = ["snakemake", *TARGETS,
           "--workflow-profile", "workflow/profiles/slurm", "--configfile", "config/ci.yaml",
           "--jobs", "2", "--retries", "0", "--latency-wait", "5",
           "--slurm-status-command", "squeue",                 # no accounting: sacct cannot answer
           "--slurm-init-seconds-before-status-checks", "5",   # first poll after 5 s, not 40
           "--slurm-keep-successful-logs",
           "--default-resources", "slurm_partition=debug"]
    res = subprocess.run(cmd, cwd=work, env=slurm_cluster.env, capture_output=True, text=True, timeout=900)
    out = res.stdout + res.stderr
    assert res.returncode == 0, out[-6000:] + "\n" + slurm_cluster.log("slurmctld")

    # the jobs went through SLURM: one sbatch log per job, each a slurm-jobstep run, and
    # squeue of this private cluster (which keeps finished jobs for MinJobAge) lists three
    # jobs, all COMPLETED
    logs = {rule: sorted((work / ".snakemake/slurm_logs" / f"rule_{rule}").rglob("*.log"))
            for rule in ("contact_properties", "fill", "simulate")}
    for rule, files in logs.items():
        assert len(files) == 1, (rule, files)
        assert "--executor slurm-jobstep" in files[0].read_text(), rule
    states = slurm_cluster.run("squeue", "--noheader", "--states=all", "--format=%T").stdout.split()
    assert states == ["COMPLETED"] * 3, states

    table = pd.read_csv(work / TARGETS[0], comment="#")
    assert set(table["case"]) == {"A", "B"}
    assert ((table["restitution"] > 0) & (table["restitution"] < 1)).all()
    with xr.open_dataset(work / TARGETS[1]) as run:
        assert run.attrs["status"] == "completed"
        assert run.sizes["crossing"] >= 300 and run.attrs["steady_crossings"] >= 300
