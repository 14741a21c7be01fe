"""Issue 32 item 4: `muzero status --prometheus` names each replay replica by the shard slot it
holds (its muzero_replay_shard_slot; slot 0 stays `replay@`, as one replay always was), and
leaves named services as they are."""

from __future__ import annotations

from muzero_cli.status_command import with_shard_names
from services.runtime.system_view import Endpoint, ServiceState


def state(name: str, slot: float | None) -> ServiceState:
    samples = {} if slot is None else {"muzero_replay_shard_slot": slot}
    return ServiceState(Endpoint(name, name.split("@")[0].split("-")[0], None, None), "SCRAPED", samples)


def test_replicas_found_through_prometheus_are_named_by_their_slot() -> None:
    states = [state("replay@10.0.0.5:9101", 1.0), state("replay@10.0.0.4:9101", 0.0),
              state("replay@10.0.0.6:9101", None), state("replay-0", 0.0),
              state("learner@10.0.0.7:9102", None)]
    assert [s.endpoint.name for s in with_shard_names(states)] == [
        "replay-shard1@10.0.0.5:9101", "replay@10.0.0.4:9101", "replay@10.0.0.6:9101", "replay-0",
        "learner@10.0.0.7:9102"]
    assert all(s.endpoint.kind == t.endpoint.kind for s, t in zip(with_shard_names(states), states))
