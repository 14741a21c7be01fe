"""A Docker Swarm of several nodes on one machine, for the multi-node test: each node a network
namespace (netns_hosts) with a Docker Engine of its own, entered with `nsenter --net=` only (`ip
netns exec` would remount /sys, and dockerd would then find no cgroups), with its own data root,
exec root, pid file and socket, no bridge and no iptables rules of its own. The images come from
this machine's engine (`docker save` into each node's `docker load`): nothing is pulled.

`SwarmNodes` starts and stops it all; every engine is stopped by its PID together with every
process of its node (containerd, shims, the containers, found by the node's network namespace and
its cgroup parent), so nothing survives the test, nor an earlier run that was itself killed:
`remove_leftovers()` runs first."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

from container_helpers import docker, wait_until
from netns_hosts import PREFIX, Host, HostNetwork, kill_all, pids_in_netns
from netns_hosts import remove_leftovers as remove_network_leftovers

# fixed, so that a later run finds what a killed one left (engines' state, mounts). A tmpfs: three
# engines' copies of the images are thousands of files, which took 114 s to delete from disk here
STATE_ROOT = Path("/var/lib/muzero-test-nodes")
STATE_SIZE = "16g"  # a ceiling; the test's three nodes use about 6 GB of memory there
ENGINE_START_S = 60
CHUNK = 4 << 20


class NodeFailure(RuntimeError):
    """An engine of a node did not start or a Swarm step failed; the message has its log."""


def cgroup_pids(parent: str) -> list[int]:
    """Processes whose cgroup (any hierarchy) lies under /parent: a node's containers."""
    found = []
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            lines = (entry / "cgroup").read_text().splitlines()
        except OSError:
            continue
        if any(line.split(":", 2)[-1].startswith(f"/{parent}/") for line in lines):
            found.append(int(entry.name))
    return found


def pids_mentioning(path: Path) -> list[int]:
    """Processes whose command line names this folder (dockerd, containerd and the shims of a
    node all do: data root, exec root, containerd's socket)."""
    found = []
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit() or int(entry.name) == os.getpid():
            continue
        try:
            if str(path).encode() in (entry / "cmdline").read_bytes():
                found.append(int(entry.name))
        except OSError:
            continue
    return found


def unmount_under(path: Path) -> int:
    """Unmount everything mounted below `path` (overlay layers, shm, network namespaces of the
    containers), deepest first; returns how many."""
    points = []
    for line in Path("/proc/self/mountinfo").read_text().splitlines():
        point = line.split()[4].replace("\\040", " ")
        if point == str(path) or point.startswith(f"{path}/"):
            points.append(point)
    for point in sorted(set(points), key=len, reverse=True):
        subprocess.run(["umount", "-l", point], capture_output=True, timeout=30)
    return len(set(points))


@dataclass
class NodeEngine:
    """dockerd inside one host's network namespace."""
    host: Host
    root: Path
    process: subprocess.Popen | None = None

    @property
    def socket(self) -> Path:
        return self.root / "docker.sock"

    @property
    def log_path(self) -> Path:
        return self.root / "dockerd.log"

    @property
    def pidfile(self) -> Path:
        return self.root / "docker.pid"

    def docker(self, *args: str, check: bool = True, timeout: float = 120,
               **kwargs) -> subprocess.CompletedProcess:
        return docker("-H", f"unix://{self.socket}", *args, check=check, timeout=timeout, **kwargs)

    def answers(self) -> bool:
        answer = self.docker("version", "--format", "{{.Server.Version}}", check=False, timeout=20)
        return answer.returncode == 0

    def start(self) -> None:
        for sub in ("data", "exec"):
            (self.root / sub).mkdir(parents=True, exist_ok=True)
        config = self.root / "daemon.json"
        config.write_text("{}\n")  # not this machine's /etc/docker/daemon.json
        # a UTS namespace too, named after the host: Swarm then lists each node by its own name
        command = ["nsenter", f"--net={self.host.netns_path}", "unshare", "--uts", "sh", "-c",
                   'hostname "$0" && exec dockerd "$@"', self.host.name,
                   "--config-file", str(config), "--data-root", str(self.root / "data"),
                   "--exec-root", str(self.root / "exec"), "--pidfile", str(self.pidfile),
                   "-H", f"unix://{self.socket}", "--bridge", "none", "--iptables=false",
                   # its containers under a cgroup of the node's own: found (and killed) by it
                   "--cgroup-parent", f"/{self.host.name}"]
        with open(self.log_path, "ab") as log:
            # nsenter, unshare and sh each exec the next: the child's PID is the engine's
            self.process = subprocess.Popen(command, stdout=log, stderr=subprocess.STDOUT,
                                            stdin=subprocess.DEVNULL, start_new_session=True)
        deadline = time.monotonic() + ENGINE_START_S
        while time.monotonic() < deadline:
            if self.answers():
                return
            if self.process.poll() is not None:
                break
            time.sleep(0.5)
        raise NodeFailure(f"dockerd of {self.host.name} did not answer within {ENGINE_START_S} s:\n"
                          f"{self.log_tail()}")

    def log_tail(self, chars: int = 2000) -> str:
        try:
            return self.log_path.read_text(errors="replace")[-chars:]
        except OSError:
            return "(no log)"

    def node_pids(self) -> list[int]:
        """Every process of this node: the engine, its containerd and shims (in the host's
        network namespace), and the containers (in the node's cgroup)."""
        pids = set(cgroup_pids(self.host.name)) | set(pids_mentioning(self.root))
        if self.host.netns_path.exists():
            pids |= set(pids_in_netns(self.host.name))
        if self.process is not None and self.process.poll() is None:
            pids.add(self.process.pid)
        return sorted(pids)

    def kill(self) -> int:
        """SIGKILL the engine by its PID and everything of the node with it (a machine losing
        power); returns the engine's PID."""
        pid = self.process.pid if self.process else int(self.pidfile.read_text())
        kill_all([pid, *self.node_pids()])
        if self.process is not None:
            self.process.wait(timeout=30)
        return pid


@dataclass
class SwarmNodes:
    """`count` hosts with an engine each: `open()` starts them, `form_swarm()` makes node 1 the
    manager and the others workers, `close()` removes everything whatever state it is in."""
    count: int
    network: HostNetwork = field(init=False)
    engines: list[NodeEngine] = field(default_factory=list)

    def __post_init__(self) -> None:
        self.network = HostNetwork(self.count)

    @property
    def manager(self) -> NodeEngine:
        return self.engines[0]

    @property
    def workers(self) -> list[NodeEngine]:
        return self.engines[1:]

    def open(self) -> SwarmNodes:
        remove_leftovers()
        try:
            STATE_ROOT.mkdir(parents=True)
            subprocess.run(["mount", "-t", "tmpfs", "-o", f"size={STATE_SIZE},mode=0700", "muzero-test-nodes",
                            str(STATE_ROOT)], check=True, capture_output=True, timeout=30)
            self.network.open()
            self.engines = [NodeEngine(host, STATE_ROOT / host.name) for host in self.network.hosts]
            for engine in self.engines:
                engine.start()
        except BaseException:
            self.close()
            raise
        return self

    def form_swarm(self) -> None:
        manager = self.manager
        address = manager.host.address
        manager.docker("swarm", "init", "--advertise-addr", address, "--listen-addr", f"{address}:2377")
        token = manager.docker("swarm", "join-token", "-q", "worker").stdout.strip()
        for worker in self.workers:
            worker.docker("swarm", "join", "--token", token, "--advertise-addr", worker.host.address,
                          "--listen-addr", f"{worker.host.address}:2377", f"{address}:2377")
        wait_until(lambda: self.nodes_ready() == self.count, 60, f"{self.count} Swarm nodes Ready",
                   interval=1, problem=lambda: manager.docker("node", "ls", check=False).stdout)

    def nodes(self) -> list[dict]:
        """The manager's view: hostname, role, status (ready/down), availability, address."""
        ids = self.manager.docker("node", "ls", "-q").stdout.split()
        return json.loads(self.manager.docker("node", "inspect", *ids).stdout) if ids else []

    def nodes_ready(self) -> int:
        return sum(n["Status"]["State"] == "ready" for n in self.nodes())

    def node_ids(self) -> dict[str, str]:
        """Swarm node id -> host name."""
        return {n["ID"]: n["Description"]["Hostname"] for n in self.nodes()}

    def load_images(self, tags: Sequence[str], engines: Sequence[NodeEngine], timeout: float = 600) -> None:
        """`docker save` from this machine's engine, one stream into every engine's `docker load`
        (the engines that already hold these image ids are left out)."""
        wanted = {tag: docker("image", "inspect", "--format", "{{.Id}}", tag).stdout.strip() for tag in tags}
        targets = [e for e in engines if any(
            e.docker("image", "inspect", "--format", "{{.Id}}", tag, check=False).stdout.strip() != image
            for tag, image in wanted.items())]
        if not targets:
            return
        save = subprocess.Popen(["docker", "save", *tags], stdout=subprocess.PIPE)
        loads = [subprocess.Popen(["docker", "-H", f"unix://{e.socket}", "load", "-q"], stdin=subprocess.PIPE,
                                  stdout=subprocess.DEVNULL, stderr=subprocess.PIPE) for e in targets]
        deadline = time.monotonic() + timeout
        try:
            while chunk := save.stdout.read(CHUNK):
                for load in loads:
                    load.stdin.write(chunk)
                if time.monotonic() > deadline:
                    raise NodeFailure(f"loading {tags} took over {timeout:.0f} s")
        finally:
            for load in loads:
                load.stdin.close()
            save.stdout.close()
        problems = [f"docker save: exit {save.returncode}"] if save.wait(timeout=60) else []
        for engine, load in zip(targets, loads):
            # a few lines of stderr at most: waiting before reading cannot block
            if load.wait(timeout=max(10, deadline - time.monotonic())):
                problems.append(f"load into {engine.host.name}: {load.stderr.read().decode()[-500:]}")
            load.stderr.close()
        if problems:
            raise NodeFailure("; ".join(problems))

    def close(self) -> None:
        started = time.monotonic()
        for engine in self.engines:
            if engine.process is not None:
                engine.kill()
        self.engines.clear()
        killed = time.monotonic()
        remove_leftovers()
        self.network.close()
        print(f"swarm nodes: closed: engines killed in {killed - started:.1f} s, state, mounts and "
              f"network removed in {time.monotonic() - killed:.1f} s", flush=True)


def remove_leftovers() -> list[str]:
    """Stop every engine and process an earlier run left, unmount its mounts, delete its state,
    then the namespaces, bridge and firewall rule; returns what was found."""
    found = []
    pids = set(pids_mentioning(STATE_ROOT))
    for host in Path("/sys/fs/cgroup/pids").glob(f"{PREFIX}*"):
        pids |= set(cgroup_pids(host.name))
    if Path("/run/netns").is_dir():
        for handle in Path("/run/netns").glob(f"{PREFIX}*"):
            pids |= set(pids_in_netns(handle.name))
    if pids:
        found.append(f"{len(pids)} processes")
        kill_all(sorted(pids))
    if STATE_ROOT.exists():
        if unmount_under(STATE_ROOT):
            found.append("mounts")
        shutil.rmtree(STATE_ROOT, ignore_errors=True)
        found.append(str(STATE_ROOT))
    for cgroup in Path("/sys/fs/cgroup").glob(f"*/{PREFIX}*"):
        # the node's cgroup parent and its containers' cgroups (their files are not files)
        groups = [cgroup, *(p for p in cgroup.rglob("*") if p.is_dir())]
        for group in sorted(groups, key=lambda p: len(str(p)), reverse=True):
            try:
                group.rmdir()
            except OSError:
                pass
    return found + remove_network_leftovers()
