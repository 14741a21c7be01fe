"""The actor's push thread against a real replay service (real gRPC, real Redis): games that wait
together go in one AddGames, within the message limit; a request refused as malformed is sent
again game by game, so that only the malformed game is dropped; every other game is stored once."""

from __future__ import annotations

import argparse
import dataclasses
import threading

import numpy as np
from service_helpers import TINY, make_game, replay_server

from muzero_core.config import load_config
from muzero_core.game import GameRecord
from muzero_core.networks import NetworkShape
from services.actor import MAX_GAMES_PER_PUSH, ActorService
from services.runtime.context import ServiceContext
from services.runtime.grpc_runtime import Security, ServiceRuntime
from services.runtime.settings import add_serve_arguments, settings_from_args
from services.wire import muzero_pb2 as pb
from services.wire.codec import encode_game


def pusher(replay_port: int, fingerprint: pb.ConfigFingerprint, tmp_path, max_message_bytes: int = 0):
    """An actor service whose push thread is driven by hand (no self-play, no learner)."""
    parser = argparse.ArgumentParser()
    add_serve_arguments(parser)
    settings = settings_from_args(parser.parse_args([
        "actor", "--grpc-port", "0", "--metrics-port", "0", "--replay-address", f"127.0.0.1:{replay_port}",
        "--learner-address", "127.0.0.1:1", "--out", str(tmp_path),
        *[x for item in TINY for x in ("--set", item)]]))
    if max_message_bytes:
        settings = dataclasses.replace(settings, max_message_bytes=max_message_bytes)
    config = load_config("cartpole", TINY)
    runtime = ServiceRuntime("actor", "127.0.0.1", 0, None, Security(), settings.max_message_bytes)
    shape = NetworkShape.from_config(config, 4, 2)
    service = ActorService(ServiceContext(settings, runtime, fingerprint, shape))
    service._drain_deadline = float("inf")
    sizes: list[int] = []
    add_games = service.replay.AddGames

    def recording(request, **kwargs):
        sizes.append(len(request.games))
        return add_games(request, **kwargs)
    service.replay.AddGames = recording
    return service, sizes


def push_all(service: ActorService, messages: list[pb.Game]) -> None:
    for message in messages:
        service.pending.put(message)
    service.pending.put(None)  # the end marker, as at shutdown
    thread = threading.Thread(target=service._push)
    thread.start()
    thread.join(60)
    assert not thread.is_alive(), "the push thread did not finish"


def malformed(rng: np.random.Generator) -> GameRecord:
    game = make_game(6, -1.0, rng)
    return dataclasses.replace(game, observations=game.observations[:, :3])  # 3 features, not 4


def stored_tags(r) -> list[float]:
    return sorted(float(game.observations[0, 0]) for _, game in r.store.load())


def test_waiting_games_go_together_and_a_malformed_one_costs_only_itself(redis_server, tmp_path) -> None:
    rng = np.random.default_rng(0)
    with replay_server(redis_server.url, ["min_replay_positions=1"]) as r:
        service, sizes = pusher(r.runtime.port, r.fingerprint, tmp_path)
        games = [make_game(8, float(i), rng) for i in range(20)]
        records = games[:5] + [malformed(rng)] + games[5:]
        push_all(service, [encode_game(g, f"k{i}", actor_id="a") for i, g in enumerate(records)])
        # 16 waiting games in one request, refused for the malformed one: then one by one; the
        # last 5 together
        assert sizes == [MAX_GAMES_PER_PUSH] + [1] * MAX_GAMES_PER_PUSH + [5], sizes
        assert stored_tags(r) == [float(i) for i in range(20)]
        assert (service.pushed, service.unacknowledged) == (20, 0)
        assert service.push_done.is_set()


def test_a_request_stays_within_its_share_of_the_message_limit(redis_server, tmp_path) -> None:
    rng = np.random.default_rng(1)
    with replay_server(redis_server.url, ["min_replay_positions=1"]) as r:
        messages = [encode_game(make_game(8, float(i), rng), f"k{i}", actor_id="a") for i in range(10)]
        size = messages[0].ByteSize()
        # half the limit (PUSH_BYTES_SHARE) holds three of these games, not four
        limit = 2 * (3 * size + size // 2)
        service, sizes = pusher(r.runtime.port, r.fingerprint, tmp_path, max_message_bytes=limit)
        push_all(service, messages)
        assert sizes == [3, 3, 3, 1], sizes
        assert stored_tags(r) == [float(i) for i in range(10)]
        assert service.pushed == 10
