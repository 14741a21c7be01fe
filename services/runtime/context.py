"""What a service is handed: its settings, its server side, the run's fingerprint and network
shape, and the client connections every service opens the same way."""

from __future__ import annotations

import threading
from dataclasses import dataclass

import grpc

from muzero_core.config import MuZeroConfig
from muzero_core.network_shape import NetworkShape
from services.runtime.grpc_runtime import ServiceRuntime, connect
from services.runtime.settings import ServiceSettings
from services.runtime.weights_follower import WeightsFollower
from services.shards.shard_assignment import replay_addresses, shard_for
from services.wire import muzero_pb2 as pb
from services.wire import muzero_pb2_grpc as pb_grpc


@dataclass(frozen=True)
class ServiceContext:
    settings: ServiceSettings
    runtime: ServiceRuntime
    fingerprint: pb.ConfigFingerprint
    shape: NetworkShape

    @property
    def config(self) -> MuZeroConfig:
        return self.settings.config

    @property
    def stop(self) -> threading.Event:
        return self.runtime.stop_event

    def _channel(self, address: str) -> grpc.Channel:
        return connect(address, self.settings.security, self.settings.max_message_bytes)

    def replay_stubs(self) -> list[pb_grpc.ReplayStub]:
        """One per replay shard (--replay-address may list several), in the listed order."""
        return [pb_grpc.ReplayStub(self._channel(address))
                for address in replay_addresses(self.settings.replay_address)]

    def replay_stub(self) -> pb_grpc.ReplayStub:
        """The replay shard this process pushes to: the only one, or the actor id's by hash."""
        addresses = replay_addresses(self.settings.replay_address)
        address = addresses[shard_for(self.settings.actor_id, len(addresses))]
        return pb_grpc.ReplayStub(self._channel(address))

    def follow_weights(self) -> WeightsFollower:
        """Newest weights from the learner, in a background thread (call .start())."""
        return WeightsFollower(self._channel(self.settings.learner_address), self.fingerprint, self.shape,
                               self.stop, self.runtime.grpc_errors, board=self.runtime.board)

    def count_client_error(self, method: str, exc: grpc.RpcError) -> None:
        self.runtime.grpc_errors.labels(side="client", method=method, code=exc.code().name).inc()
