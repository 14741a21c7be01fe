"""The test hosts' own cleanup: what a killed run leaves (namespaces that processes still hold,
their veth pairs) must not stop the next run from making its hosts."""

from __future__ import annotations

import subprocess

import pytest
from netns_hosts import PREFIX, Host, HostNetwork, alive, ip, kill_all, links_named, skip_without_namespaces

# its namespaces and links are named like the multi-host and Swarm tests': under xdist, one worker
pytestmark = pytest.mark.xdist_group("host")


def stale_host(host: Host) -> subprocess.Popen:
    """A host as a killed run leaves it: its veth pair, and a process inside its namespace."""
    ip("netns", "add", host.name)
    ip("link", "add", host.outer_link, "type", "veth", "peer", "name", "eth0", "netns", host.name)
    return subprocess.Popen(["ip", "netns", "exec", host.name, "sleep", "300"])


def test_hosts_are_made_over_what_a_killed_run_left_in_held_namespaces() -> None:
    skip_without_namespaces("hosts cannot be made here")
    unnamed, named = Host(1), Host(2)
    holders = []
    try:
        holders = [stale_host(unnamed), stale_host(named)]
        # the name of one is gone, its process keeps it (and its veth end here) alive
        ip("netns", "del", unnamed.name)
        assert unnamed.outer_link in links_named(PREFIX), "the held veth should outlive `ip netns del`"
        network = HostNetwork(2).open()
        try:
            assert not alive(holders[1].pid), "a process left in a named namespace should be killed"
            assert alive(holders[0].pid), "a namespace without a name cannot be found: its process stays"
            inside = ip("-n", unnamed.name, "-o", "addr", "show", "dev", "eth0").stdout
            assert unnamed.address in inside, "the new host 1 should have its own eth0 and address"
            assert {h.outer_link for h in network.hosts} <= set(links_named(PREFIX))
        finally:
            network.close()
        assert links_named(PREFIX) == [], "close() should leave no link named with the prefix"
    finally:
        kill_all([h.pid for h in holders])
        for h in holders:
            h.wait(timeout=30)
        for host in (unnamed, named):
            ip("netns", "del", host.name, check=False)
            ip("link", "del", host.outer_link, check=False)
