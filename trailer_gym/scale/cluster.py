"""A Ray cluster of ``ray start`` nodes on the loopback address (the tests' and benchmarks' cluster).

On these machines Ray binds the external interface whatever ``--node-ip-address`` says, so a
loopback cluster only exists inside a network namespace that has nothing but ``lo``::

    unshare -n -p -f --mount-proc bash -c 'ip link set lo up; python -m trailer_gym.scale.cluster --nodes 2 -- CMD'

(``-p -f --mount-proc``: a PID namespace too, so ``ray stop`` only sees this cluster's processes,
and the kernel kills whatever is left when the namespace's first process exits). ``in_loopback_namespace()``
tells whether this process is in such a namespace; ``LoopbackCluster`` refuses to start outside one.

    with LoopbackCluster(nodes=2, cpus_per_node=1) as cluster:
        ray.init(address=cluster.address)
        ...
        cluster.kill_node(1)        # SIGKILL the second node's raylet and its workers
    # exit: ray stop --force, then any process of the cluster still alive is killed

The environment of every node: ``RAY_AUTH_MODE=disabled`` (Ray 2.61 enables token authentication
for clusters; a real cluster should keep it on: ``ray get-auth-token --generate``),
``RAY_USAGE_STATS_ENABLED=0`` and fast node-failure detection that tolerates a busy node (a killed
node is noticed in ~5 s; a live one must leave 5 health checks of 5 s each unanswered).
"""

from __future__ import annotations

import argparse
import ipaddress
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import psutil

LOOPBACK_ENV = {
    "RAY_AUTH_MODE": "disabled",
    "RAY_USAGE_STATS_ENABLED": "0",
    # a killed node refuses the GCS's health check at once, so it is marked dead after threshold x period (~5 s);
    # a live node is only taken for dead after 5 checks in a row unanswered for 5 s each. (A 1 s timeout and a
    # threshold of 3 take a raylet that stalls for ~3 s on a loaded 2-core machine for dead.)
    "RAY_health_check_initial_delay_ms": "1000",
    "RAY_health_check_period_ms": "1000",
    "RAY_health_check_timeout_ms": "5000",
    "RAY_health_check_failure_threshold": "5",
}
HEAD_PORT = 6379
NODE_MANAGER_PORT = 23100  # node i's raylet listens on NODE_MANAGER_PORT + i (how kill_node finds it)


def in_loopback_namespace() -> bool:
    """True if every network interface of this process has loopback addresses only."""
    for name, addrs in psutil.net_if_addrs().items():
        for a in addrs:
            if a.family.name in ("AF_INET", "AF_INET6"):
                ip = ipaddress.ip_address(a.address.split("%")[0])
                if not ip.is_loopback:
                    return False
    return True


def ray_executable() -> str:
    exe = Path(sys.executable).with_name("ray")
    return str(exe) if exe.exists() else (shutil.which("ray") or "ray")


class LoopbackCluster:
    """``nodes`` Ray nodes (a head and nodes - 1 workers) on 127.0.0.1, started with ``ray start``."""

    def __init__(self, nodes: int = 2, cpus_per_node: int = 1, env: dict | None = None, port: int = HEAD_PORT,
                 temp_dir: str | None = None):
        if not in_loopback_namespace():
            raise RuntimeError("LoopbackCluster needs a network namespace with loopback only (Ray binds the "
                               "external interface otherwise): unshare -n -p -f --mount-proc bash -c 'ip link set lo up; ...'")
        self.nodes, self.cpus, self.port = nodes, cpus_per_node, port
        self._user_env = env
        self.env = {**os.environ, **LOOPBACK_ENV, **(env or {})}
        self.temp_dir = temp_dir or tempfile.mkdtemp(prefix="ray-", dir="/tmp")
        self.address = f"127.0.0.1:{port}"
        self.log: list[str] = []

    def _ray(self, *args: str, timeout: float = 120) -> None:
        out = subprocess.run([ray_executable(), *args], env=self.env, capture_output=True, text=True, timeout=timeout)
        self.log.append(f"$ ray {' '.join(args)}\n{out.stdout}{out.stderr}")
        if out.returncode != 0:
            raise RuntimeError(f"ray {' '.join(args)} failed ({out.returncode}):\n{out.stdout}\n{out.stderr}")

    def start(self) -> "LoopbackCluster":
        """Start the nodes; this process's environment gets LOOPBACK_ENV too (a driver needs RAY_AUTH_MODE)."""
        os.environ.update({k: v for k, v in LOOPBACK_ENV.items() if k not in (self._user_env or {})})
        common = ["--node-ip-address=127.0.0.1", f"--num-cpus={self.cpus}", "--disable-usage-stats"]
        self._ray("start", "--head", f"--port={self.port}", "--include-dashboard=false", f"--temp-dir={self.temp_dir}",
                  f"--node-manager-port={NODE_MANAGER_PORT}", *common)
        for i in range(1, self.nodes):
            self.add_node(i)
        return self

    def add_node(self, i: int) -> None:
        """Start worker node i. After ``kill_node(i)`` prefer a new i: a raylet restarted on the killed
        one's port has been seen to die within seconds of starting."""
        self._ray("start", f"--address={self.address}", f"--node-manager-port={NODE_MANAGER_PORT + i}",
                  "--node-ip-address=127.0.0.1", f"--num-cpus={self.cpus}", "--disable-usage-stats")

    def raylet(self, i: int) -> psutil.Process | None:
        flag = f"--node_manager_port={NODE_MANAGER_PORT + i}"
        for proc in psutil.process_iter(["cmdline"]):
            cmd = proc.info["cmdline"] or []
            if cmd and "raylet" in os.path.basename(cmd[0]) and flag in cmd:
                return proc
        return None

    def kill_node(self, i: int) -> int:
        """SIGKILL node i's raylet and everything under it (its workers); returns how many processes."""
        raylet = self.raylet(i)
        if raylet is None:
            raise RuntimeError(f"no raylet of node {i}")
        procs = [raylet, *raylet.children(recursive=True)]
        for p in procs:
            try:
                p.send_signal(signal.SIGKILL)
            except psutil.NoSuchProcess:
                pass
        psutil.wait_procs(procs, timeout=10)
        return len(procs)

    @staticmethod
    def ray_processes() -> list[psutil.Process]:
        """Ray's processes visible to this process (inside a PID namespace: the cluster's only)."""
        me = os.getpid()
        found = []
        for proc in psutil.process_iter(["cmdline", "name"]):
            if proc.pid == me:
                continue
            cmd = " ".join(proc.info["cmdline"] or [])
            if any(k in cmd for k in ("raylet", "gcs_server", "ray::", "default_worker.py", "ray/dashboard",
                                      "log_monitor.py", "runtime_env", "ray/autoscaler", "monitor.py")):
                found.append(proc)
        return found

    def stop(self) -> list[str]:
        """``ray stop --force``, then SIGKILL for anything left; returns what had to be killed."""
        try:
            self._ray("stop", "--force", timeout=60)
        except (RuntimeError, subprocess.TimeoutExpired) as exc:
            self.log.append(f"ray stop: {exc}")
        time.sleep(0.5)
        left = self.ray_processes()
        for p in left:
            try:
                p.kill()
            except psutil.NoSuchProcess:
                pass
        psutil.wait_procs(left, timeout=10)
        shutil.rmtree(self.temp_dir, ignore_errors=True)
        return [" ".join(p.info.get("cmdline") or [])[:120] for p in left]

    def __enter__(self) -> "LoopbackCluster":
        try:
            return self.start()
        except BaseException:
            self.stop()
            raise

    def __exit__(self, *exc) -> None:
        self.stop()


NAMESPACE_PREFIX = ["unshare", "-n", "-p", "-f", "--mount-proc", "--kill-child"]  # init of the PID ns: its end kills all


def namespaced(command: list[str]) -> list[str]:
    """``command`` run in a fresh network + PID namespace with loopback up (needs root)."""
    import shlex

    # bash stays the namespace's PID 1 (it reaps the daemonised Ray processes); "; exit" keeps it from exec'ing
    return [*NAMESPACE_PREFIX, "bash", "-c",
            "ip link set lo up || exit 97; " + " ".join(shlex.quote(c) for c in command) + "; rc=$?; exit $rc"]


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m trailer_gym.scale.cluster",
                                     description="Start a loopback Ray cluster (inside a loopback-only network "
                                                 "namespace), run CMD with RAY_ADDRESS set, stop the cluster.")
    parser.add_argument("--nodes", type=int, default=2)
    parser.add_argument("--cpus-per-node", type=int, default=1)
    parser.add_argument("cmd", nargs=argparse.REMAINDER, help="-- CMD ...")
    args = parser.parse_args(argv)
    cmd = args.cmd[1:] if args.cmd[:1] == ["--"] else args.cmd
    if not in_loopback_namespace():
        return subprocess.call(namespaced([sys.executable, "-m", "trailer_gym.scale.cluster", "--nodes", str(args.nodes),
                                           "--cpus-per-node", str(args.cpus_per_node), "--", *cmd]))
    with LoopbackCluster(args.nodes, args.cpus_per_node) as cluster:
        env = {**cluster.env, "RAY_ADDRESS": cluster.address}
        return subprocess.call(cmd, env=env) if cmd else 0


if __name__ == "__main__":
    sys.exit(main())
