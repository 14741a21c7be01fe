"""Ports for the processes `muzero up` starts: free, never handed out twice, and outside the
kernel's ephemeral range, so that no client socket can take one before a restarted service
binds it again."""

from __future__ import annotations

import socket

from services.runtime.ports import ephemeral_range, free_port


def test_ports_are_distinct_bindable_and_outside_the_ephemeral_range() -> None:
    low, high = ephemeral_range()
    ports = [free_port() for _ in range(200)]
    assert len(set(ports)) == len(ports)
    assert not [p for p in ports if low <= p <= high]
    with socket.socket() as s:
        s.bind(("127.0.0.1", ports[-1]))  # free when handed out


def test_a_port_in_use_is_not_handed_out(monkeypatch) -> None:
    import services.runtime.ports as ports

    low, _ = ephemeral_range()
    with socket.socket() as busy:
        for candidate in range(low - 5000, low - 4000):  # one outside the range that nobody holds
            try:
                busy.bind(("127.0.0.1", candidate))
                break
            except OSError:
                continue
        busy.listen()
        taken = busy.getsockname()[1]
        picks = iter([taken, taken, taken + 1])
        monkeypatch.setattr(ports._rng, "randint", lambda a, b: next(picks))
        monkeypatch.setattr(ports, "_handed_out", set())
        assert free_port() == taken + 1
