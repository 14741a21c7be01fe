"""Hosts on one machine for the multi-node tests: a network namespace per host, each joined to a
bridge on this machine by a veth pair, with addresses from 198.18.0.0/15 (RFC 2544's benchmark
range: no real network and no Docker address pool uses it), so the hosts' traffic never leaves
this machine. A host's link can be cut and restored (a machine dropping off the network).

Everything made here is named with PREFIX, so that `remove_leftovers()` finds what an earlier,
killed run left: namespaces, links, and the firewall rule."""

from __future__ import annotations

import os
import shutil
import signal
import subprocess
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

PREFIX = "mzsw"
BRIDGE = f"{PREFIX}0"
SUBNET = "198.18.231"  # /24: the bridge .1, host i at .(10 + i)
NETNS_DIR = Path("/run/netns")
# A Docker engine on this machine sets the FORWARD policy to DROP, and bridged frames pass through
# iptables (br_netfilter): one ACCEPT rule for frames between the bridge's own ports
FORWARD_RULE = ("FORWARD", "-i", BRIDGE, "-o", BRIDGE, "-m", "comment", "--comment",
                f"{PREFIX}-test-hosts", "-j", "ACCEPT")


class NoNamespaces(RuntimeError):
    """Network namespaces (or the tools for them) cannot be had here; the message says why."""


def sh(*command: str, check: bool = True, timeout: float = 30) -> subprocess.CompletedProcess:
    result = subprocess.run(list(command), capture_output=True, text=True, timeout=timeout)
    if check and result.returncode != 0:
        raise RuntimeError(f"{' '.join(command)} failed ({result.returncode}): {result.stderr.strip()}")
    return result


def ip(*args: str, check: bool = True) -> subprocess.CompletedProcess:
    return sh("ip", *args, check=check)


def kill_all(pids: Sequence[int], wait_s: float = 20) -> None:
    for pid in pids:
        try:
            os.kill(pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
    deadline = time.monotonic() + wait_s
    while time.monotonic() < deadline and any(alive(pid) for pid in pids):
        time.sleep(0.2)


def alive(pid: int) -> bool:
    try:
        status = Path(f"/proc/{pid}/status").read_text()
    except OSError:
        return False
    return "\nState:\tZ" not in status  # a zombie has nothing left but its entry


def links_named(prefix: str) -> list[str]:
    """This machine's links whose names start with `prefix` (a veth end reads `name@ifN`)."""
    result = ip("-o", "link", "show", check=False)
    names = [line.split(": ")[1].split("@")[0] for line in result.stdout.splitlines() if ": " in line]
    return [name for name in names if name.startswith(prefix)]


def netns_inode(name: str) -> int:
    return os.stat(NETNS_DIR / name).st_ino


def pids_in_netns(name: str) -> list[int]:
    """Processes whose network namespace is this one (what `ip netns pids` lists)."""
    result = ip("netns", "pids", name, check=False)
    return [int(p) for p in result.stdout.split()] if result.returncode == 0 else []


@dataclass
class Host:
    index: int

    @property
    def name(self) -> str:
        return f"{PREFIX}{self.index}"

    @property
    def address(self) -> str:
        return f"{SUBNET}.{10 + self.index}"

    @property
    def netns_path(self) -> Path:
        return NETNS_DIR / self.name

    @property
    def outer_link(self) -> str:  # the veth end on the bridge, on this machine
        return f"{self.name}h"

    def create(self) -> None:
        ip("netns", "add", self.name)
        ip("link", "add", self.outer_link, "type", "veth", "peer", "name", "eth0", "netns", self.name)
        ip("link", "set", self.outer_link, "master", BRIDGE, "up")
        inside = ("-n", self.name)
        ip(*inside, "link", "set", "lo", "up")
        ip(*inside, "addr", "add", f"{self.address}/24", "dev", "eth0")
        ip(*inside, "link", "set", "eth0", "up")

    def cut_link(self) -> None:
        """The host drops off the network: neither side of the veth carries anything."""
        ip("link", "set", self.outer_link, "down")

    def restore_link(self) -> None:
        ip("link", "set", self.outer_link, "up")

    def remove(self) -> None:
        # the veth pair first, by its end here: a namespace goes (with its end) only once no
        # process holds it, and the kernel frees it later still, so its name could outlive this
        ip("link", "del", self.outer_link, check=False)
        ip("netns", "del", self.name, check=False)


@dataclass
class HostNetwork:
    """The bridge, the firewall rule and `count` hosts; `close()` removes them all."""
    count: int
    hosts: list[Host] = field(default_factory=list)
    rule_added: bool = False

    @staticmethod
    def check_available() -> None:
        if os.geteuid() != 0:
            raise NoNamespaces("network namespaces and veth links need root")
        missing = [tool for tool in ("ip", "nsenter", "iptables") if shutil.which(tool) is None]
        if missing:
            raise NoNamespaces(f"{', '.join(missing)} not installed "
                               "(apt-get install iproute2 util-linux iptables)")
        probe = f"{PREFIX}probe"
        result = ip("netns", "add", probe, check=False)
        if result.returncode != 0:
            raise NoNamespaces(f"`ip netns add` failed here: {result.stderr.strip()}")
        ip("netns", "del", probe, check=False)

    def open(self) -> HostNetwork:
        remove_leftovers()
        try:
            ip("link", "add", BRIDGE, "type", "bridge")
            ip("addr", "add", f"{SUBNET}.1/24", "dev", BRIDGE)
            ip("link", "set", BRIDGE, "up")
            sh("iptables", "-I", *FORWARD_RULE[:1], "1", *FORWARD_RULE[1:])
            self.rule_added = True
            for index in range(1, self.count + 1):
                host = Host(index)
                self.hosts.append(host)
                host.create()
        except BaseException:
            self.close()
            raise
        return self

    def close(self) -> None:
        for host in reversed(self.hosts):
            host.remove()
        self.hosts.clear()
        ip("link", "del", BRIDGE, check=False)
        if self.rule_added:
            sh("iptables", "-D", *FORWARD_RULE, check=False)
            self.rule_added = False


def skip_without_namespaces(what: str) -> None:
    """Skip the calling test, saying why, where namespaces cannot be made here."""
    import pytest

    try:
        HostNetwork.check_available()
    except NoNamespaces as exc:
        pytest.skip(f"{what}: {exc}")


def remove_leftovers() -> list[str]:
    """Remove what an earlier (killed) run of these tests left behind: the processes still in its
    namespaces, the namespaces, every link named with PREFIX (a veth whose namespace a process
    still holds outlives `ip netns del`), the firewall rule; returns what was found."""
    found = []
    listing = ip("netns", "list", check=False).stdout.split("\n")
    for name in [line.split()[0] for line in listing if line.startswith(PREFIX)]:
        found.append(f"netns {name}")
        if pids := pids_in_netns(name):
            found.append(f"{len(pids)} processes in {name}")
            kill_all(pids)
        ip("netns", "del", name, check=False)
    for link in links_named(PREFIX):
        found.append(f"link {link}")
        ip("link", "del", link, check=False)
    for _ in range(10):  # bounded: one rule per earlier run
        if sh("iptables", "-D", *FORWARD_RULE, check=False).returncode != 0:
            break
        found.append("firewall rule")
    return found
