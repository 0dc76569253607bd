"""A real one-node SLURM on localhost for the tests: munged + slurmctld + slurmd, started as root with their
config, state, logs and sockets under a temp dir, no accounting; stopped (jobs cancelled first) afterwards.

slurmctld always listens on every interface, so the cluster lives in a private network namespace that has
only a loopback interface: this process enters it before starting the daemons (its children, sbatch and the
jobs included, inherit it) and returns to its own namespace after stopping them. Nothing outside the
machine, nor outside that namespace, can reach the daemons.

`SlurmCluster.unavailable()` names why one can't run here (not root, the Debian packages slurm-wlm and munge
not installed), so the tests skip with that reason. Clients find the cluster through SLURM_CONF (`env()`).
"""

from __future__ import annotations

import ctypes
import fcntl
import os
import shutil
import signal
import socket
import struct
import subprocess
import tempfile
import time
from pathlib import Path

DAEMONS = ("munged", "slurmctld", "slurmd")
CLIENTS = ("sbatch", "squeue", "scancel", "scontrol", "sinfo")
CPUS = 2
START_TIMEOUT_S = 60.0
CLONE_NEWNET = 0x40000000
SIOCGIFFLAGS, SIOCSIFFLAGS, SIOCSIFADDR, IFF_UP = 0x8913, 0x8914, 0x8916, 0x1


class ClusterUnavailable(RuntimeError):
    """SLURM is installed but cannot be started here; the message says why."""


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _find(name: str) -> str | None:
    return shutil.which(name) or next((p for p in (f"/usr/sbin/{name}", f"/sbin/{name}") if os.access(p, os.X_OK)),
                                      None)


class SlurmCluster:
    """`with SlurmCluster() as cluster:` a running cluster whose only node, `localhost`'s hostname, is idle."""

    def __init__(self, root: str | Path | None = None):
        # A short path: munge's unix socket path must fit in 108 bytes.
        self.root = Path(root) if root else Path(tempfile.mkdtemp(prefix="slurm-", dir="/tmp"))
        self.conf = self.root / "slurm.conf"
        self.socket = self.root / "munge" / "munge.socket"
        self.host = socket.gethostname().split(".")[0]
        self.procs: dict[str, subprocess.Popen] = {}
        self._own_netns: int | None = None  # fd of the namespace to return to

    @staticmethod
    def unavailable() -> str | None:
        """Why no test cluster can start here, or None."""
        missing = [name for name in DAEMONS + CLIENTS if _find(name) is None]
        if missing:
            return (f"SLURM not installed (missing {', '.join(missing)}): apt-get install slurm-wlm munge")
        if os.geteuid() != 0:
            return "starting munged, slurmctld and slurmd for the SLURM tests needs root"
        try:
            if socket.gethostbyname(socket.gethostname()) != "127.0.0.1" and not _resolves_locally():
                return f"the hostname {socket.gethostname()!r} does not resolve to a local address"
        except OSError as err:
            return f"the hostname {socket.gethostname()!r} does not resolve: {err}"
        return None

    def env(self) -> dict[str, str]:
        return dict(os.environ, SLURM_CONF=str(self.conf))

    # ------------------------------------------------------------------------------------------ start / stop
    def __enter__(self) -> "SlurmCluster":
        try:
            self.start()
        except BaseException:
            self.stop()
            raise
        return self

    def __exit__(self, *exc) -> None:
        self.stop()

    def start(self) -> None:
        self._enter_private_network()
        for sub in ("munge", "state", "spool", "log"):
            (self.root / sub).mkdir(parents=True, exist_ok=True)
        os.chmod(self.root / "munge", 0o700)
        self._write_munge_key()
        self._write_conf()
        self._spawn("munged", [_find("munged"), "--foreground", "--force", f"--socket={self.socket}",
                               f"--key-file={self.root / 'munge' / 'munge.key'}",
                               f"--pid-file={self.root / 'munge' / 'munged.pid'}",
                               f"--seed-file={self.root / 'munge' / 'munged.seed'}",
                               f"--log-file={self.root / 'log' / 'munged.log'}"])
        self._wait_for(lambda: self.socket.exists(), "munged's socket", "munged.log")
        self._spawn("slurmctld", [_find("slurmctld"), "-D", "-i", "-f", str(self.conf)])
        self._wait_for(lambda: self._run("scontrol", "ping").returncode == 0 and "UP" in self._run(
            "scontrol", "ping").stdout, "slurmctld to answer", "slurmctld.log")
        self._spawn("slurmd", [_find("slurmd"), "-D", "-N", self.host, "-f", str(self.conf)])
        self._wait_for(self._node_idle, f"node {self.host} idle in sinfo", "slurmd.log")

    def stop(self) -> None:
        """Cancel every job, wait for them to end, then stop the daemons (slurmd first)."""
        if "slurmctld" in self.procs and self.procs["slurmctld"].poll() is None:
            self._run("scancel", "--full", "--user", "root", timeout=10)
            deadline = time.time() + 30
            while time.time() < deadline and self._run("squeue", "-h", "-t", "PD,R,CG,CF,S,RQ,RS,SE",
                                                       timeout=10).stdout.strip():
                time.sleep(0.5)
        for name in ("slurmd", "slurmctld", "munged"):
            proc = self.procs.pop(name, None)
            if proc is None or proc.poll() is not None:
                continue
            proc.send_signal(signal.SIGTERM)
            try:
                proc.wait(timeout=20)
            except subprocess.TimeoutExpired:
                proc.kill()
                proc.wait(timeout=10)
        for handle in getattr(self, "_logs", []):
            handle.close()
        self._leave_private_network()

    # -------------------------------------------------------------------------------------- network namespace
    def _enter_private_network(self) -> None:
        libc = ctypes.CDLL(None, use_errno=True)
        own = os.open("/proc/self/ns/net", os.O_RDONLY)
        if libc.unshare(CLONE_NEWNET) != 0:
            os.close(own)
            raise ClusterUnavailable("cannot create a private network namespace for the test SLURM (unshare: "
                                     f"{os.strerror(ctypes.get_errno())}); slurmctld would listen on every "
                                     "interface")
        self._own_netns = own
        with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:  # `ip link set lo up`
            request = struct.pack("16sH14x", b"lo", 0)
            flags = struct.unpack("16sH14x", fcntl.ioctl(s, SIOCGIFFLAGS, request))[1]
            fcntl.ioctl(s, SIOCSIFFLAGS, struct.pack("16sH14x", b"lo", flags | IFF_UP))
            # A second loopback address (lo:1 127.0.0.2): getaddrinfo's AI_ADDRCONFIG, which slurmctld uses,
            # finds no IPv4 address where 127.0.0.1 is the only one.
            address = struct.pack("HH4s8x", socket.AF_INET, 0, socket.inet_aton("127.0.0.2"))
            fcntl.ioctl(s, SIOCSIFADDR, struct.pack("16s", b"lo:1") + address)

    def _leave_private_network(self) -> None:
        if self._own_netns is None:
            return
        libc = ctypes.CDLL(None, use_errno=True)
        if libc.setns(self._own_netns, CLONE_NEWNET) != 0:
            raise RuntimeError(f"could not return to the original network namespace: "
                               f"{os.strerror(ctypes.get_errno())}")
        os.close(self._own_netns)
        self._own_netns = None

    # ---------------------------------------------------------------------------------------------- pieces
    def _write_munge_key(self) -> None:
        key = self.root / "munge" / "munge.key"
        key.write_bytes(os.urandom(1024))
        os.chmod(key, 0o400)

    def _write_conf(self) -> None:
        r = self.root
        # Addresses in parentheses plus NoInAddrAny make the daemons bind 127.0.0.1 instead of every interface.
        lines = [
            "ClusterName=curiositytest",
            f"SlurmctldHost={self.host}(127.0.0.1)",
            f"SlurmctldPort={_free_port()}",
            f"SlurmdPort={_free_port()}",
            "CommunicationParameters=NoInAddrAny",
            "AuthType=auth/munge",
            "CredType=cred/munge",
            f"AuthInfo=socket={self.socket}",
            "SlurmUser=root",
            "SlurmdUser=root",
            f"StateSaveLocation={r / 'state'}",
            f"SlurmdSpoolDir={r / 'spool'}",
            f"SlurmctldPidFile={r / 'slurmctld.pid'}",
            f"SlurmdPidFile={r / 'slurmd.pid'}",
            f"SlurmctldLogFile={r / 'log' / 'slurmctld.log'}",
            f"SlurmdLogFile={r / 'log' / 'slurmd.log'}",
            "SlurmctldDebug=info",
            "SlurmdDebug=info",
            "ProctrackType=proctrack/linuxproc",
            "TaskPlugin=task/none",
            "SelectType=select/cons_tres",
            "SelectTypeParameters=CR_CPU",
            "JobAcctGatherType=jobacct_gather/none",
            "AccountingStorageType=accounting_storage/none",
            "JobCompType=jobcomp/none",
            "MpiDefault=none",
            "SwitchType=switch/none",
            "MailProg=/bin/true",
            "ReturnToService=2",
            "KillWait=10",
            "MinJobAge=600",
            "InactiveLimit=0",
            "SlurmdTimeout=300",
            f"NodeName={self.host} NodeAddr=127.0.0.1 CPUs={CPUS} RealMemory=1024 State=UNKNOWN",
            f"PartitionName=debug Nodes={self.host} Default=YES MaxTime=INFINITE State=UP",
        ]
        self.conf.write_text("\n".join(lines) + "\n")

    def _spawn(self, name: str, command: list[str]) -> None:
        self._logs = getattr(self, "_logs", [])
        out = (self.root / "log" / f"{name}.stdout").open("w")
        self._logs.append(out)
        self.procs[name] = subprocess.Popen(command, stdout=out, stderr=subprocess.STDOUT, env=self.env(),
                                            start_new_session=True)

    def _run(self, *command: str, timeout: float = 20) -> subprocess.CompletedProcess:
        try:
            return subprocess.run(list(command), capture_output=True, text=True, env=self.env(), timeout=timeout)
        except subprocess.TimeoutExpired:
            return subprocess.CompletedProcess(list(command), 124, "", "timed out")

    def _node_idle(self) -> bool:
        states = self._run("sinfo", "-h", "-N", "-o", "%t").stdout.split()
        return bool(states) and all(s == "idle" for s in states)

    def _wait_for(self, ready, what: str, log: str) -> None:
        deadline = time.time() + START_TIMEOUT_S
        while time.time() < deadline:
            dead = [name for name, proc in self.procs.items() if proc.poll() is not None]
            if dead:
                raise RuntimeError(f"{', '.join(dead)} exited while waiting for {what}:\n{self.log_tail(dead[0])}")
            if ready():
                return
            time.sleep(0.3)
        raise RuntimeError(f"timed out after {START_TIMEOUT_S:.0f} s waiting for {what}:\n{self.log_tail(log)}")

    def log_tail(self, name: str, lines: int = 20) -> str:
        text = ""
        for path in (self.root / "log" / name, self.root / "log" / f"{Path(name).stem}.log",
                     self.root / "log" / f"{Path(name).stem}.stdout"):
            if path.is_file():
                text += f"--- {path}\n" + "\n".join(path.read_text(errors="replace").splitlines()[-lines:]) + "\n"
        return text or "(no log)"


def _resolves_locally() -> bool:
    return socket.gethostbyname(socket.gethostname()).startswith("127.")
