"""A throw-away single-node Slurm cluster: a private munged, slurmctld and slurmd.

Used by ``tests/test_slurm_cluster.py``; also runs alone (as root), to try the
README's cluster commands on one machine::

    /usr/bin/python3 tests/slurm/cluster.py start /tmp/slurm-try   # prints export SLURM_CONF=...
    export SLURM_CONF=/tmp/slurm-try/etc/slurm.conf
    sinfo; .venv/bin/snakemake --workflow-profile profiles/slurm --configfile config/smoke.yaml
    /usr/bin/python3 tests/slurm/cluster.py stop /tmp/slurm-try

Everything lives in the given directory (config, state, spool, logs, pid files),
with two exceptions. munged runs as user ``munge``, which cannot enter pytest's
root-only temporary directories, so its own key and socket go to a
``/tmp/slurm-munge-*`` directory, removed on stop (``/etc/munge`` is not used).
And ``/run/slurm/conf/slurm.conf`` links to the cluster's config while it runs:
Snakemake's job step (snakemake-executor-plugin-slurm-jobstep 0.6.1) starts each
rule with ``srun`` after dropping SLURM_CONF from the environment, and that
``srun`` then looks where a configless Slurm node keeps its config. ``start()``
refuses (ClusterUnavailable) when ``/etc/slurm/slurm.conf`` or a
``/run/slurm/conf`` of someone else's exists; ``/etc/slurm`` is never written.
The other client commands find the cluster through ``SLURM_CONF``
(``SlurmCluster.env()``), the daemons through ``-f``. Controller and node listen
on free ports picked at start and talk over 127.0.0.1 only.

Needs root and Debian's ``slurm-wlm`` and ``munge`` (``make deps``). ``stop()``
cancels the cluster's jobs, ends the daemons by their pid files (SIGTERM, then
SIGKILL after a bounded wait) and any process still carrying this cluster's
``SLURM_CONF`` (job steps the daemons left behind); it is safe to call after a
failed or partial start, and twice.
"""

from __future__ import annotations

import json
import os
import pwd
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from string import Template

HERE = Path(__file__).resolve().parent
TEMPLATE = HERE / "slurm.conf.in"
SBIN = Path("/usr/sbin")
DAEMONS = {"munged": SBIN / "munged", "slurmctld": SBIN / "slurmctld", "slurmd": SBIN / "slurmd"}
CLIENTS = ("sinfo", "squeue", "sbatch", "srun", "scancel", "scontrol", "munge", "unmunge", "runuser")
APT_PACKAGES = ("slurm-wlm", "munge")
MEM_MARGIN_MB = 1024  # RealMemory below MemTotal: slurmd drains a node that reports less than configured
# Where Slurm clients look for slurm.conf when SLURM_CONF is unset (22.05: after /etc/slurm/slurm.conf;
# a configless slurmd keeps its copy there). The Snakemake job step (slurm-jobstep 0.6.1) drops every
# SLURM_* variable but a few job ids before its `srun`, SLURM_CONF included, so srun inside a job
# finds this cluster only here: start() links the config there while the cluster runs.
ETC_CONF = Path("/etc/slurm/slurm.conf")
RUN_CONF_DIR = Path("/run/slurm/conf")
MARKER = "made-by-shields-ellipsoid-tests"


class ClusterUnavailable(RuntimeError):
    """This machine cannot run the cluster (not root, packages missing, a daemon refused to start)."""


class ClusterError(RuntimeError):
    """The daemons started but the cluster did not come up (or stop) in time."""


def missing_tools():
    """Daemons and client commands of slurm-wlm and munge that are not installed."""
    return [str(p) for p in DAEMONS.values() if not p.exists()] + [c for c in CLIENTS if shutil.which(c) is None]


def unavailable_reason():
    """Why a cluster cannot start here, or None."""
    if not sys.platform.startswith("linux"):
        return f"a Slurm test cluster needs Linux, not {sys.platform}"
    if os.geteuid() != 0:
        return ("starting munged, slurmctld and slurmd needs root (munged runs as user munge, "
                "slurmd runs as root to start jobs as their users); run the test as root")
    missing = missing_tools()
    if missing:
        return (f"Slurm/munge not installed (missing {', '.join(missing)}); "
                f"`make deps` or `apt-get install {' '.join(APT_PACKAGES)}` installs them")
    try:
        pwd.getpwnam("munge")
    except KeyError:
        return "no user 'munge' (Debian's munge package creates it)"
    if ETC_CONF.exists():
        return (f"{ETC_CONF} exists (this machine belongs to a Slurm cluster): srun inside the test's jobs, "
                "which Snakemake's job step runs without SLURM_CONF, would talk to that cluster")
    if (RUN_CONF_DIR.exists() or RUN_CONF_DIR.is_symlink()) and not _stale_run_conf():
        return (f"{RUN_CONF_DIR} exists and is not a leftover of these tests (a configless slurmd runs here?); "
                "the test cluster needs it for srun inside jobs")
    return None


def _stale_run_conf():
    """/run/slurm/conf made by an earlier test cluster that is gone (its process was killed)."""
    link = RUN_CONF_DIR / "slurm.conf"
    return (RUN_CONF_DIR / MARKER).exists() and link.is_symlink() and not link.exists()


def install_packages(timeout=600):
    """apt-get install slurm-wlm munge (root only); the fallback when `make deps` was not run."""
    env = dict(os.environ, DEBIAN_FRONTEND="noninteractive")
    cmds = [["apt-get", "update", "-q"],
            ["apt-get", "install", "-y", "-q", "--no-install-recommends", *APT_PACKAGES]]
    t_end = time.monotonic() + timeout
    for cmd in cmds:
        p = subprocess.run(cmd, capture_output=True, text=True, env=env,
                           timeout=max(1.0, t_end - time.monotonic()))
        if p.returncode != 0:
            raise ClusterUnavailable(f"{' '.join(cmd)} failed ({p.returncode}): {(p.stderr or p.stdout)[-800:]}")


def free_port():
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def mem_total_mb():
    with open("/proc/meminfo") as fh:
        for line in fh:
            if line.startswith("MemTotal:"):
                return int(line.split()[1]) // 1024
    raise ClusterUnavailable("no MemTotal in /proc/meminfo")


def _read_pid(path):
    try:
        return int(Path(path).read_text().split()[0])
    except (OSError, ValueError, IndexError):
        return None


def _cmdline(pid):
    try:
        return Path(f"/proc/{pid}/cmdline").read_bytes().replace(b"\0", b" ").decode(errors="replace")
    except OSError:
        return ""


def _alive(pid):
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except (OSError, IndexError):
        return False
    return state != "Z"


def _runs(pid, name):
    """Whether process ``pid`` is alive and runs the program ``name`` (guards against recycled pids)."""
    return bool(pid) and _alive(pid) and Path(_cmdline(pid).split(" ", 1)[0]).name == name


def _daemon_pid(pid_file):
    """The pid in a daemon's pid file if that process still runs that daemon."""
    pid = _read_pid(pid_file)
    return pid if _runs(pid, Path(pid_file).name.removesuffix(".pid")) else None


def _wait_gone(pids, timeout):
    t_end = time.monotonic() + timeout
    while time.monotonic() < t_end:
        if not any(_alive(p) for p in pids):
            return True
        time.sleep(0.1)
    return not any(_alive(p) for p in pids)


def _terminate(pids, timeout=15.0):
    """SIGTERM, bounded wait, SIGKILL: returns the pids that had to be killed."""
    pids = [p for p in pids if p and _alive(p)]
    for p in pids:
        try:
            os.kill(p, signal.SIGTERM)
        except ProcessLookupError:
            pass
    if _wait_gone(pids, timeout):
        return []
    killed = [p for p in pids if _alive(p)]
    for p in killed:
        try:
            os.kill(p, signal.SIGKILL)
        except ProcessLookupError:
            pass
    _wait_gone(killed, 5.0)
    return killed


class SlurmCluster:
    """One node, one partition, in ``root``; ``start()`` then ``stop()``."""

    def __init__(self, root, partition="debug"):
        self.root = Path(root).resolve()
        self.partition = partition
        self.conf = self.root / "etc" / "slurm.conf"
        self.state_file = self.root / "cluster.json"
        self.host = socket.gethostname().split(".")[0]
        self.munge_dir = None
        self.run_conf_made = []
        self.pids = {}  # daemon name -> pid, once started
        if self.state_file.exists():  # a cluster started earlier (the CLI's stop)
            saved = json.loads(self.state_file.read_text())
            self.munge_dir = Path(saved["munge_dir"]) if saved.get("munge_dir") not in (None, "None") else None
            self.host = saved.get("host", self.host)
            self.run_conf_made = saved.get("run_conf") or []
            self.pids = saved.get("pids") or {}

    # ----------------------------------------------------------------- clients
    def env(self, base=None):
        """Environment for client commands (sinfo, sbatch, snakemake) that talk to this cluster."""
        env = dict(os.environ if base is None else base, SLURM_CONF=str(self.conf))
        for k in [k for k in env if k.startswith(("SLURM_", "SBATCH_", "SRUN_", "SQUEUE_")) and k != "SLURM_CONF"]:
            del env[k]  # nothing from an enclosing Slurm job leaks in
        return env

    def run(self, *cmd, timeout=30, check=False):
        p = subprocess.run(list(cmd), capture_output=True, text=True, env=self.env(), timeout=timeout)
        if check and p.returncode != 0:
            raise ClusterError(f"{' '.join(cmd)} exited {p.returncode}: {p.stderr.strip()}\n{self.logs()}")
        return p

    def show_job(self, job_id):
        """``scontrol show job`` as a dict (finished jobs stay for MinJobAge = 600 s)."""
        p = self.run("scontrol", "show", "job", "--oneliner", str(job_id))
        rec = {}
        for tok in p.stdout.split():
            if "=" in tok:
                k, v = tok.split("=", 1)
                rec.setdefault(k, v)
        return rec

    def logs(self, tail=40):
        """The last lines of every daemon log, for failure messages."""
        files = sorted((self.root / "log").glob("*.log"))
        if self.munge_dir:
            files.append(self.munge_dir / "munged.log")
        out = []
        for f in files:
            try:
                lines = f.read_text(errors="replace").splitlines()[-tail:]
            except OSError:
                continue
            out.append(f"--- {f} (last {len(lines)} lines)\n" + "\n".join(lines))
        return "\n".join(out) or f"(no logs under {self.root / 'log'})"

    # ------------------------------------------------------------------- start
    def start(self, timeout=60.0):
        """Start munged, slurmctld and slurmd; return once the node is idle and runs a step."""
        reason = unavailable_reason()
        if reason:
            raise ClusterUnavailable(reason)
        mem_mb = mem_total_mb() - MEM_MARGIN_MB
        if mem_mb < 2048:
            raise ClusterUnavailable(f"only {mem_mb + MEM_MARGIN_MB} MB of memory; the profile's jobs ask up to 1.5 GB")
        if any(_daemon_pid(f) for f in self.pid_files()):
            raise ClusterError(f"a cluster started in {self.root} still runs; stop it first")
        t_end = time.monotonic() + timeout
        for sub in ("etc", "state", "spool", "log", "run"):
            shutil.rmtree(self.root / sub, ignore_errors=True)  # no jobs or nodes recovered from a previous run
            (self.root / sub).mkdir(parents=True)
        self._start_munged()
        values = dict(host=self.host, ctld_port=free_port(), slurmd_port=free_port(), root=self.root,
                      munge_dir=self.munge_dir, munge_socket=self.munge_dir / "munge.socket",
                      cpus=len(os.sched_getaffinity(0)), mem_mb=mem_mb, partition=self.partition)
        self.conf.write_text(Template(TEMPLATE.read_text()).substitute(values))
        self._link_run_conf()
        self._save()
        self._daemon("slurmctld", [str(DAEMONS["slurmctld"]), "-f", str(self.conf)])
        self._wait(lambda: self.run("scontrol", "ping", timeout=10).stdout.count("UP") > 0,
                   t_end, "slurmctld to answer `scontrol ping`")
        self._daemon("slurmd", [str(DAEMONS["slurmd"]), "-f", str(self.conf), "-N", self.host])
        self._wait(lambda: self.node_state() == "idle", t_end, f"node {self.host} to be idle in sinfo")
        p = self.run("srun", "-N1", "-n1", "-t", "1", "hostname", timeout=max(5.0, t_end - time.monotonic()))
        if p.returncode != 0:
            raise ClusterError(f"srun hostname exited {p.returncode}: {p.stderr.strip()}\n{self.logs()}")
        self._save()
        return self

    def node_state(self):
        p = self.run("sinfo", "-h", "-N", "-n", self.host, "-o", "%T", timeout=10)
        return p.stdout.strip() if p.returncode == 0 else None

    def _save(self):
        self.state_file.write_text(json.dumps({"host": self.host, "munge_dir": str(self.munge_dir),
                                               "conf": str(self.conf), "run_conf": self.run_conf_made,
                                               "pids": self.pids}, indent=1))

    def _link_run_conf(self):
        """/run/slurm/conf/slurm.conf -> this cluster's config, for srun inside jobs (see RUN_CONF_DIR)."""
        if _stale_run_conf():
            self._unlink_run_conf(force=True)
        made = []
        for d in (RUN_CONF_DIR.parent, RUN_CONF_DIR):
            if not d.exists():
                d.mkdir(mode=0o755)
                made.append(str(d))
        self.run_conf_made = made
        (RUN_CONF_DIR / MARKER).write_text(f"{self.conf}\n")
        (RUN_CONF_DIR / "slurm.conf").symlink_to(self.conf)

    def _unlink_run_conf(self, force=False):
        link = RUN_CONF_DIR / "slurm.conf"
        ours = link.is_symlink() and os.readlink(link) == str(self.conf)
        if not (ours or force):
            return
        for f in (link, RUN_CONF_DIR / MARKER):
            try:
                f.unlink()
            except FileNotFoundError:
                pass
        for d in (RUN_CONF_DIR, RUN_CONF_DIR.parent):  # only the directories it made, and only if empty
            if force or str(d) in self.run_conf_made:
                try:
                    d.rmdir()
                except OSError:
                    pass

    def _start_munged(self):
        munge = pwd.getpwnam("munge")
        self.munge_dir = Path(tempfile.mkdtemp(prefix="slurm-munge-", dir="/tmp"))
        self._save()
        key = self.munge_dir / "munge.key"
        fd = os.open(key, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o400)
        with os.fdopen(fd, "wb") as fh:
            fh.write(os.urandom(1024))
        for path in (self.munge_dir, key):
            os.chown(path, munge.pw_uid, munge.pw_gid)
        os.chmod(self.munge_dir, 0o711)  # munged wants its socket directory searchable by all
        sock = self.munge_dir / "munge.socket"
        self._daemon("munged", ["runuser", "-u", "munge", "--", str(DAEMONS["munged"]),
                                f"--key-file={key}", f"--socket={sock}",
                                f"--pid-file={self.munge_dir / 'munged.pid'}",
                                f"--log-file={self.munge_dir / 'munged.log'}",
                                f"--seed-file={self.munge_dir / 'munged.seed'}"])
        cred = subprocess.run(["munge", "-n", "-S", str(sock)], capture_output=True, timeout=10)
        check = subprocess.run(["unmunge", "-S", str(sock)], input=cred.stdout, capture_output=True,
                               text=False, timeout=10)
        if b"Success" not in check.stdout:
            raise ClusterUnavailable("munge -n | unmunge failed: "
                                     f"{(cred.stderr + check.stderr).decode(errors='replace')}\n{self.logs()}")

    def _daemon(self, name, cmd):
        """Run a daemon's command; it forks into the background and writes its pid file."""
        self._launch(name, cmd)
        pid_file = next(f for f in self.pid_files() if f.name == f"{name}.pid")
        t_end = time.monotonic() + 10
        while not _daemon_pid(pid_file):
            if time.monotonic() > t_end:
                raise ClusterUnavailable(f"{name} started but wrote no pid file {pid_file} (it exited?)\n{self.logs()}")
            time.sleep(0.1)
        self.pids[name] = _daemon_pid(pid_file)

    def _launch(self, name, cmd):
        env = self.env()  # the Slurm daemons (and so their job steps) carry SLURM_CONF: see _strays()
        env.pop("PYTEST_CURRENT_TEST", None)
        if name == "munged":
            del env["SLURM_CONF"]
        out = self.root / "log" / f"{name}.start.log"  # a file, not a pipe a daemon might keep open
        with open(out, "w") as fh:
            try:
                p = subprocess.run(cmd, stdout=fh, stderr=subprocess.STDOUT, env=env, timeout=30,
                                   stdin=subprocess.DEVNULL, start_new_session=True)
            except subprocess.TimeoutExpired as exc:
                raise ClusterUnavailable(f"{name} did not go to the background within 30 s\n{self.logs()}") from exc
        if p.returncode != 0:
            raise ClusterUnavailable(f"{name} exited {p.returncode}\n{self.logs()}")

    def _wait(self, ready, t_end, what):
        while True:
            try:
                if ready():
                    return
            except subprocess.TimeoutExpired:
                pass
            if time.monotonic() > t_end:
                raise ClusterError(f"timed out waiting for {what}\n{self.logs()}")
            time.sleep(0.3)

    # -------------------------------------------------------------------- stop
    def pid_files(self):
        files = [self.root / "run" / "slurmd.pid", self.root / "run" / "slurmctld.pid"]
        if self.munge_dir:
            files.append(self.munge_dir / "munged.pid")
        return files

    def stop(self, timeout=20.0):
        """Cancel the jobs, end slurmd, slurmctld, leftover job steps and munged; remove the key."""
        if self.conf.exists() and _daemon_pid(self.root / "run" / "slurmctld.pid"):
            try:
                self.run("scancel", "--quiet", "--user", pwd.getpwuid(os.getuid()).pw_name, timeout=10)
                t_end = time.monotonic() + 10
                while time.monotonic() < t_end:
                    q = self.run("squeue", "-h", "-t", "PD,R,CG,S", "-o", "%i", timeout=10)
                    if q.returncode != 0 or not q.stdout.strip():
                        break
                    time.sleep(0.3)
            except subprocess.TimeoutExpired:
                pass
        killed = []
        for pid_file in self.pid_files():  # slurmd, slurmctld, then munged
            if pid_file.name == "munged.pid":
                killed += _terminate(self._strays(), min(timeout, 5.0))  # job steps the daemons left behind
            pid = _daemon_pid(pid_file)
            if pid:
                killed += _terminate([pid], timeout)
            try:
                pid_file.unlink()
            except FileNotFoundError:
                pass
        if self.munge_dir and self.munge_dir.is_dir():
            shutil.rmtree(self.munge_dir, ignore_errors=True)  # the key goes with it
        self._unlink_run_conf()
        return killed

    def running(self):
        """Pids of this cluster's daemons and job processes that still run (empty after stop())."""
        daemons = [pid for name, pid in self.pids.items() if _runs(pid, name)]
        return daemons + [p for p in self._strays() if p not in daemons]

    def _strays(self):
        """Processes (other than this one and its ancestors) with this cluster's SLURM_CONF."""
        mark = f"SLURM_CONF={self.conf}".encode()
        keep, pid = set(), os.getpid()
        while pid > 1:
            keep.add(pid)
            try:
                pid = int(Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[1])
            except (OSError, IndexError, ValueError):
                break
        found = []
        for d in Path("/proc").iterdir():
            if not d.name.isdigit() or int(d.name) in keep:
                continue
            try:
                environ = (d / "environ").read_bytes().split(b"\0")
            except OSError:
                continue
            if mark in environ:
                found.append(int(d.name))
        return found


def main(argv=None):
    import argparse

    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("action", choices=["start", "stop", "status"])
    p.add_argument("dir", help="directory for the cluster's config, state and logs")
    p.add_argument("--timeout", type=float, default=60.0)
    args = p.parse_args(argv)
    cluster = SlurmCluster(args.dir)
    if args.action == "start":
        try:
            cluster.start(timeout=args.timeout)
        except (ClusterUnavailable, ClusterError) as exc:
            cluster.stop()
            sys.exit(f"error: {exc}")
        except BaseException:
            cluster.stop()
            raise
        print(f"export SLURM_CONF={cluster.conf}")
    elif args.action == "status":
        print(cluster.node_state() if cluster.conf.exists() else "no cluster in " + args.dir)
    else:
        killed = cluster.stop()
        print(f"stopped{' (killed: ' + ' '.join(map(str, killed)) + ')' if killed else ''}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
