"""A one-node SLURM cluster on localhost for the tests: slurmctld + slurmd + a private munged, nothing else.

No systemd, no cgroups, no accounting database. Everything lives in one directory of its own (config, munge
key and socket, state, spool, logs) on ports picked free at start, so it touches no system file and can run
beside another such cluster. The daemons are direct children started in sessions of their own; ``stop``
cancels the cluster's jobs and then ends exactly those processes, also after a failed start.

    with LocalSlurm() as slurm:            # or slurm = LocalSlurm(); slurm.start(); ...; slurm.stop()
        subprocess.run(["sinfo"], env=slurm.env())

Needs root (SlurmUser=root, a root-owned munge key) and Debian's ``slurm-wlm`` and ``munge`` (``.ci/run``
installs them). ``LocalSlurm.unavailable()`` says why a machine cannot run one, or returns None.
"""

from __future__ import annotations

import os
import shutil
import socket
import subprocess
import tempfile
import time
from pathlib import Path

SBIN = Path("/usr/sbin")
CLIENTS = ("sbatch", "squeue", "scancel", "sinfo", "srun", "scontrol")


def _free_ports(count: int) -> list[int]:
    sockets = [socket.socket() for _ in range(count)]
    try:
        for s in sockets:
            s.bind(("127.0.0.1", 0))
        return [s.getsockname()[1] for s in sockets]
    finally:
        for s in sockets:
            s.close()


class SlurmStartError(RuntimeError):
    """The daemons did not come up; the message carries the tail of their logs."""


class LocalSlurm:
    """One private one-node SLURM cluster (partition ``debug``), see the module docstring."""

    def __init__(self, directory: str | Path | None = None, timeout: float = 60.0):
        self.timeout = timeout
        self._own_directory = directory is None
        # munged refuses a socket below a directory that is not world-executable (pytest's tmp_path is 0700)
        self.dir = Path(directory or tempfile.mkdtemp(prefix="foilsweep-slurm-", dir="/tmp"))
        self.conf = self.dir / "slurm.conf"
        self.node = socket.gethostname().split(".")[0]
        self.procs: dict[str, subprocess.Popen] = {}

    @staticmethod
    def unavailable() -> str | None:
        """Why this machine cannot run a local cluster, or None when it can."""
        if os.geteuid() != 0:
            return "needs root (slurmd runs jobs as SlurmUser=root, munged wants a root-owned key)"
        missing = [p for p in ("slurmctld", "slurmd", "munged", "mungekey") if not (SBIN / p).exists()]
        missing += [c for c in CLIENTS if shutil.which(c) is None]
        if missing:
            return f"SLURM is not installed (missing {', '.join(missing)}; apt-get install slurm-wlm munge)"
        return None

    def env(self, base: dict | None = None) -> dict:
        """An environment whose SLURM commands talk to this cluster."""
        env = dict(os.environ if base is None else base)
        env["SLURM_CONF"] = str(self.conf)
        return env

    # -- start ----------------------------------------------------------------------------------------------
    def _write_config(self) -> None:
        d = self.dir
        for sub in ("munge", "state", "spool", "log"):
            (d / sub).mkdir(parents=True, exist_ok=True)
        os.chmod(d, 0o755)
        os.chmod(d / "munge", 0o755)
        key = d / "munge" / "munge.key"
        if not key.exists():
            subprocess.run([str(SBIN / "mungekey"), "--create", f"--keyfile={key}"], check=True)
        os.chown(key, 0, 0)
        os.chmod(key, 0o600)
        hw = subprocess.run([str(SBIN / "slurmd"), "-C"], capture_output=True, text=True).stdout
        hw = hw.split("\n")[0]
        # slurmd -C: "NodeName=vm CPUs=2 Boards=1 ... RealMemory=24105"; keep the topology, leave 10 % memory
        fields = [f for f in hw.split() if not f.startswith(("NodeName=", "RealMemory="))]
        topology = " ".join(fields) or f"CPUs={os.cpu_count()}"
        with open("/proc/meminfo") as handle:
            total_kib = int(next(line for line in handle if line.startswith("MemTotal:")).split()[1])
        memory = int(total_kib / 1024 * 0.9)
        ctld_port, slurmd_port = _free_ports(2)
        self.conf.write_text(
            f"""ClusterName=foilsweep
SlurmctldHost={self.node}(127.0.0.1)
SlurmctldPort={ctld_port}
SlurmdPort={slurmd_port}
SlurmUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket={d}/munge/munge.sock
StateSaveLocation={d}/state
SlurmdSpoolDir={d}/spool
SlurmctldPidFile={d}/slurmctld.pid
SlurmdPidFile={d}/slurmd.pid
SlurmctldLogFile={d}/log/slurmctld.log
SlurmdLogFile={d}/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core_Memory
DefMemPerCPU=500
SchedulerType=sched/backfill
SchedulerParameters=batch_sched_delay=0
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
MpiDefault=none
MailProg=/bin/true
ReturnToService=2
SlurmdTimeout=300
NodeName={self.node} NodeAddr=127.0.0.1 {topology} RealMemory={memory} State=UNKNOWN
PartitionName=debug Nodes=ALL Default=YES MaxTime=INFINITE State=UP
"""
        )

    def _spawn(self, name: str, *command: str) -> None:
        log = open(self.dir / "log" / f"{name}.out", "w")
        self.procs[name] = subprocess.Popen(
            command, stdout=log, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL, start_new_session=True
        )
        log.close()

    def _logs(self) -> str:
        tails = []
        for path in sorted((self.dir / "log").glob("*")):
            lines = path.read_text(errors="replace").splitlines()[-4:]
            tails.append(f"{path.name}: " + " | ".join(lines))
        return "\n".join(tails)

    def _check_alive(self) -> None:
        for name, proc in self.procs.items():
            if proc.poll() is not None:
                raise SlurmStartError(f"{name} exited with {proc.returncode}:\n{self._logs()}")

    def start(self) -> LocalSlurm:
        """Start munged, slurmctld and slurmd and wait until the node is idle (SlurmStartError if not)."""
        try:
            self._write_config()
            sock = self.dir / "munge" / "munge.sock"
            self._spawn(
                "munged",
                str(SBIN / "munged"),
                "--foreground",
                f"--socket={sock}",
                f"--key-file={self.dir}/munge/munge.key",
                f"--pid-file={self.dir}/munge/munged.pid",
                f"--seed-file={self.dir}/munge/munged.seed",
            )
            for _ in range(100):
                if sock.exists():
                    break
                self._check_alive()
                time.sleep(0.1)
            else:
                raise SlurmStartError(f"munged made no socket:\n{self._logs()}")
            self._spawn("slurmctld", str(SBIN / "slurmctld"), "-D", "-c", "-f", str(self.conf))
            self._spawn("slurmd", str(SBIN / "slurmd"), "-D", "-N", self.node, "-f", str(self.conf))
            deadline, state = time.monotonic() + self.timeout, ""
            while time.monotonic() < deadline:
                self._check_alive()
                state = self.run("sinfo", "-h", "-n", self.node, "-o", "%T", check=False).stdout.strip()
                if state == "idle":
                    return self
                time.sleep(0.5)
            raise SlurmStartError(f"node not idle after {self.timeout:.0f} s ({state!r}):\n{self._logs()}")
        except BaseException:
            self.stop()
            raise

    # -- use ------------------------------------------------------------------------------------------------
    def run(self, *command: str, check: bool = True, timeout: float = 30) -> subprocess.CompletedProcess:
        """A SLURM client command against this cluster."""
        return subprocess.run(
            command, env=self.env(), capture_output=True, text=True, check=check, timeout=timeout
        )

    def jobs(self) -> list[str]:
        """Ids of the jobs this cluster still lists (any state)."""
        out = self.run("squeue", "-h", "--states=all", "-o", "%i", check=False).stdout
        return out.split()

    def active_jobs(self) -> list[str]:
        out = self.run("squeue", "-h", "-o", "%i", check=False).stdout
        return out.split()

    def step_daemons(self) -> list[int]:
        """PIDs of live slurmstepd processes of this cluster (those holding files in its directory)."""
        pids = []
        for proc in Path("/proc").iterdir():
            try:
                if not proc.name.isdigit() or (proc / "comm").read_text().strip() != "slurmstepd":
                    continue
                if any(str(self.dir) in os.readlink(fd) for fd in (proc / "fd").iterdir()):
                    pids.append(int(proc.name))
            except OSError:
                continue
        return pids

    # -- stop -----------------------------------------------------------------------------------------------
    def stop(self) -> None:
        """Cancel the cluster's jobs, then end exactly the daemons this object started (slurmd first)."""
        ctld = self.procs.get("slurmctld")
        if ctld is not None and ctld.poll() is None:
            try:
                jobs = self.active_jobs()
                if jobs:
                    self.run("scancel", *jobs, check=False)
                    deadline = time.monotonic() + 20
                    while self.active_jobs() and time.monotonic() < deadline:
                        time.sleep(0.5)
            except (OSError, subprocess.SubprocessError):
                pass
        # a cancelled job's slurmstepd lingers a moment after squeue forgets it
        deadline = time.monotonic() + 15
        while self.step_daemons() and time.monotonic() < deadline:
            time.sleep(0.2)
        for name in ("slurmd", "slurmctld", "munged"):
            proc = self.procs.pop(name, None)
            if proc is None or proc.poll() is not None:
                continue
            proc.terminate()
            try:
                proc.wait(timeout=10)
            except subprocess.TimeoutExpired:
                proc.kill()
                proc.wait(timeout=10)
        if self._own_directory and not self.procs:
            shutil.rmtree(self.dir, ignore_errors=True)

    def __enter__(self) -> LocalSlurm:
        return self.start()

    def __exit__(self, *exc) -> None:
        self.stop()
