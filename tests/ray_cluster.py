"""A real Ray cluster on the loopback address, started and ended by a test.

Every node is a ``ray start --block`` under its own session, so that it and its workers
form one process group that is ended by its id (``ray stop`` would stop every Ray node on
the machine). Authentication is on, with a token file of the test's own.
"""

from __future__ import annotations

import os
import secrets
import signal
import socket
import subprocess
import sys
import time
from collections.abc import Iterator
from contextlib import contextmanager, suppress
from dataclasses import dataclass, field
from pathlib import Path

from tests.cli import ROOT

START_SECONDS = 90  # a head with its agents takes 15-20 s here; a loaded machine longer
# the ray command of this Python (not whichever is first on PATH)
RAY = str(Path(sys.executable).with_name("ray")) if Path(sys.executable).with_name(
    "ray").exists() else "ray"


@dataclass
class Node:
    proc: subprocess.Popen

    def stop(self) -> None:
        """SIGTERM the node's process group, then SIGKILL what is left after 3 s."""
        try:
            os.killpg(self.proc.pid, signal.SIGTERM)
            self.proc.wait(timeout=3)
        except subprocess.TimeoutExpired:
            pass
        except ProcessLookupError:
            return
        with suppress(ProcessLookupError):
            os.killpg(self.proc.pid, signal.SIGKILL)
        self.proc.wait()

    def has(self, pid: int) -> bool:
        """Whether ``pid`` (a worker) belongs to this node: it is in the node's session
        (Ray puts workers in process groups of their own, not in their session)."""
        try:
            return os.getsid(pid) == self.proc.pid
        except ProcessLookupError:
            return False


@dataclass
class Cluster:
    address: str
    env: dict[str, str]
    nodes: list[Node] = field(default_factory=list)


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _start(args: list[str], env: dict[str, str], log: Path) -> Node:
    out = log.open("w")
    proc = subprocess.Popen([RAY, "start", *args, "--node-ip-address", "127.0.0.1",
                             "--disable-usage-stats", "--block"], env=env, stdout=out,
                            stderr=subprocess.STDOUT, start_new_session=True)
    return Node(proc)


def _wait_port(port: int, node: Node, log: Path) -> None:
    deadline = time.monotonic() + START_SECONDS
    while time.monotonic() < deadline:
        if node.proc.poll() is not None:
            raise RuntimeError(f"ray start ended: {log.read_text()[-2000:]}")
        with socket.socket() as s:
            if s.connect_ex(("127.0.0.1", port)) == 0:
                return
        time.sleep(0.2)
    raise RuntimeError(f"Ray head did not come up: {log.read_text()[-2000:]}")


@contextmanager
def ray_cluster(tmp: Path, cpus: tuple[int, ...] = (1, 1)) -> Iterator[Cluster]:
    """A head with ``cpus[0]`` CPUs and one more node per further entry, all joined."""
    token = tmp / "ray_token"
    token.write_text(secrets.token_hex(32))
    token.chmod(0o600)
    port = free_port()
    env = dict(os.environ, RAY_AUTH_TOKEN_PATH=str(token), PYTHONPATH=str(ROOT),
               MUJOCO_GL=os.environ.get("MUJOCO_GL", "egl"))
    cluster = Cluster(f"127.0.0.1:{port}", env)
    try:
        head_log = tmp / "ray_head.log"
        head = _start(["--head", "--port", str(port), "--num-cpus", str(cpus[0]),
                       "--include-dashboard", "false"], env, head_log)
        cluster.nodes.append(head)
        _wait_port(port, head, head_log)
        for k, n in enumerate(cpus[1:], 1):
            cluster.nodes.append(_start(["--address", cluster.address, "--num-cpus", str(n)],
                                        env, tmp / f"ray_node{k}.log"))
        yield cluster
    finally:
        for node in reversed(cluster.nodes):
            node.stop()


def wait_for_nodes(ray, count: int) -> None:
    """Until ``count`` nodes are alive in the cluster ``ray`` is connected to."""
    deadline = time.monotonic() + START_SECONDS
    while sum(n["Alive"] for n in ray.nodes()) < count:
        if time.monotonic() > deadline:
            raise RuntimeError(f"fewer than {count} Ray nodes came up")
        time.sleep(0.5)
