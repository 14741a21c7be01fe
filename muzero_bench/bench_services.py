"""`muzero bench services`: the distributed path on loopback, printed as one JSON object.

It starts a redis-server of its own (append-only, fsync every second, as `muzero up` does), the
real replay service (`muzero serve replay`) and, for the learner figures, the real learner
service, then drives them from processes of its own (muzero_bench/load_generator.py):

- ingest: N simulated actors (1, 8, 64, 256), one connection each, push recorded CartPole games
  (`--games-per-call` per request: 1 by default, up to 16 as an actor sends the games waiting
  for its push) while a sampler takes batches at full speed; games and
  positions per second acknowledged (in Redis), AddGames and SampleBatch latency, batches per
  second, and the CPU each party used (cores = CPU seconds / wall seconds);
- ingest_alone: the same rows with no sampler (what one replay takes);
- learner: the learner service's steps/s fed by replay over gRPC against the same learner on
  in-process batches (same batch, K and losses), and where a replay-fed step's time goes
  (SampleBatch call, decoding, UpdatePriorities, the training step itself);
- weights: publish-to-follower latency through WatchWeights (8 followers, decoded as actors do);
- redis: bytes per stored position and per game, and the memory the preset's full window takes."""

from __future__ import annotations

import multiprocessing as mp
import os
import signal
import statistics
import subprocess
import tempfile
import threading
import time
import urllib.request
import uuid
from collections.abc import Callable
from pathlib import Path

import gymnasium as gym
import numpy as np

from muzero_bench.load_generator import (
    ADD_GAMES,
    ActorLoad,
    FollowerLoad,
    SamplerLoad,
    StartGate,
    add_games_request,
    own_channel,
    request_parts,
    run_actors,
    run_follower,
    run_sampler,
)
from muzero_core.config import MuZeroConfig, load_config
from muzero_core.game import GameRecord
from muzero_core.network_shape import NetworkShape
from services.launcher import service_command
from services.runtime.local_redis import LocalRedis
from services.runtime.parent_death import die_with_parent
from services.runtime.ports import free_port
from services.runtime.system_view import check_health, parse_metrics
from services.wire import muzero_pb2 as pb
from services.wire.codec import encode_game
from services.wire.fingerprint import make_fingerprint

OVERRIDES = ["reconstruction_weight=1", "consistency_weight=1", "batch_size=128", "unroll_steps=10",
             "train_steps_per_env_step=0", "min_replay_positions=1000", "reanalyze=false"]
GAME_STEPS = 200  # CartPole's games as a trained agent plays them (v1 caps at 500)
ACTOR_COUNTS = (1, 8, 64, 256)
TICKS = os.sysconf("SC_CLK_TCK")


# games ----------------------------------------------------------------------------------------
def record_games(count: int, steps: int = GAME_STEPS, seed: int = 0) -> list[GameRecord]:
    """Real CartPole-v1 transitions, played by a balancing controller (so that games last
    `steps`, as a trained agent's do), with search-like policies and root values."""
    env = gym.make("CartPole-v1", max_episode_steps=steps)
    rng = np.random.default_rng(seed)
    games = []
    for g in range(count):
        obs, _ = env.reset(seed=seed + g)
        observations, actions, rewards = [obs], [], []
        done = False
        while not done:
            # push the cart under the pole; a little noise so that games differ
            action = int(obs[2] + 0.5 * obs[3] + 0.05 * rng.standard_normal() > 0)
            obs, reward, terminated, truncated, _ = env.step(action)
            observations.append(obs)
            actions.append(action)
            rewards.append(reward)
            done = terminated or truncated
        t = len(actions)
        policies = rng.dirichlet([4.0, 4.0], t).astype(np.float32)
        returns = np.cumsum(np.array(rewards, np.float32)[::-1])[::-1]
        games.append(GameRecord(observations=np.array(observations, np.float32), actions=np.array(actions),
                                rewards=np.array(rewards, np.float32), policies=policies,
                                root_values=returns.astype(np.float32), terminated=terminated))
    env.close()
    return games


# processes ------------------------------------------------------------------------------------
def cpu_seconds(pid: int) -> float:
    with open(f"/proc/{pid}/stat") as f:
        fields = f.read().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / TICKS  # utime + stime


def percentiles_ms(values: list[float]) -> dict[str, float | None]:
    if not values:
        return {"p50_ms": None, "p99_ms": None}
    a = np.array(values) * 1000.0
    return {"p50_ms": round(float(np.percentile(a, 50)), 3), "p99_ms": round(float(np.percentile(a, 99)), 3)}


CTX = mp.get_context("spawn")  # no forked gRPC state


def new_gate() -> StartGate:
    return StartGate(CTX.Value("i", 0), CTX.Event())


def _worker(target: Callable, load, results: mp.Queue) -> None:
    results.put(target(load))  # each reports its CPU seconds from "go" on (start-up is not load)


def run_in_processes(jobs: list[tuple[Callable, object]], gate: StartGate, arrivals: int, timeout: float,
                     on_go: Callable[[], None] | None = None) -> list[dict]:
    """Start the workers, say go once `arrivals` connections are ready, return their reports."""
    results: mp.Queue = CTX.Queue()
    processes = [CTX.Process(target=_worker, args=(target, load, results), daemon=True)
                 for target, load in jobs]
    for p in processes:
        p.start()
    deadline = time.monotonic() + 180
    while gate.ready.value < arrivals:
        if time.monotonic() > deadline or any(p.exitcode not in (None, 0) for p in processes):
            raise RuntimeError(f"load workers not ready: {gate.ready.value} of {arrivals} connections")
        time.sleep(0.01)
    gate.go.set()
    if on_go is not None:
        on_go()
    out = [results.get(timeout=timeout) for _ in processes]
    for p in processes:
        p.join(10)
    return out


class Service:
    """`muzero serve KIND` as a process of the bench, on free loopback ports."""

    def __init__(self, kind: str, overrides: list[str], extra: list[str], directory: Path,
                 name: str | None = None) -> None:
        self.grpc_port, self.metrics_port = free_port(), free_port()
        command = service_command(kind, "cartpole", overrides, self.grpc_port, self.metrics_port, extra)
        self.log = open(directory / f"{name or kind}.log", "wb")
        # a killed or interrupted bench takes its services with it (else they serve on, orphaned)
        self.process = subprocess.Popen(command, stdout=self.log, stderr=subprocess.STDOUT,
                                        preexec_fn=die_with_parent(signal.SIGTERM))
        self.kind = kind

    @property
    def address(self) -> str:
        return f"127.0.0.1:{self.grpc_port}"

    def metrics(self) -> dict[str, float]:
        with urllib.request.urlopen(f"http://127.0.0.1:{self.metrics_port}/metrics", timeout=5) as reply:
            return parse_metrics(reply.read().decode())

    def wait_serving(self, timeout: float = 120.0) -> None:
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if self.process.poll() is not None:
                raise RuntimeError(f"{self.kind} exited with {self.process.returncode}; see {self.log.name}")
            if check_health(self.address, 1.0)[0] == "SERVING":
                return
            time.sleep(0.3)
        raise RuntimeError(f"{self.kind} did not answer SERVING within {timeout:.0f} s")

    def stop(self) -> None:
        if self.process.poll() is None:
            self.process.terminate()
            try:
                self.process.wait(30)
            except subprocess.TimeoutExpired:
                self.process.kill()
                self.process.wait()
        self.log.close()


# measurements ---------------------------------------------------------------------------------
def fill(address: str, fingerprint: bytes, games: list[bytes], count: int, timeout: float = 120.0) -> None:
    """Push `count` games on one connection, so that sampling starts from a full window."""
    fp = pb.ConfigFingerprint.FromString(fingerprint)
    parts = [request_parts(fp, pb.Game.FromString(g)) for g in games]
    channel = own_channel(address)
    call = channel.unary_unary(ADD_GAMES, request_serializer=None,
                               response_deserializer=pb.AddGamesResponse.FromString)
    stored, deadline = 0, time.monotonic() + timeout
    while stored < count and time.monotonic() < deadline:
        head, rest = parts[stored % len(parts)]
        stored += call(add_games_request(head, [rest], [uuid.uuid4().hex.encode()]), timeout=30,
                       wait_for_ready=True).stored
    channel.close()


def ingest(replays: list[Service], redis_pid: int, fingerprint: bytes, games: list[bytes],
           positions_per_game: float, actors: int, seconds: float, batch_size: int,
           sampler: bool = True, games_per_call: int = 1, samplers: int = 1) -> dict:
    """One row: `actors` simulated actors pushing as fast as acknowledged, beside `samplers`
    learner-like samplers, each a process of its own (a learner keeps several batches in flight,
    one client in series measures its own latency, not what the replay serves); sampler=False:
    ingest alone, what one replay takes with nobody sampling."""
    processes = 1 if actors == 1 else 2  # the machine's cores; more only add contention
    split = [actors // processes + (1 if k < actors % processes else 0) for k in range(processes)]
    address = ",".join(r.address for r in replays)  # actors dealt out over the shards in turn
    gate = new_gate()
    jobs: list[tuple[Callable, object]] = [
        (run_actors, ActorLoad(address, fingerprint, games, n, 0.0, gate, seconds, sum(split[:k]),
                               games_per_call))
        for k, n in enumerate(split)]
    if sampler:
        jobs += [(run_sampler, SamplerLoad(address, fingerprint, batch_size, gate, seconds, seed=k))
                 for k in range(samplers)]
    cpu = {}

    def mark() -> dict[str, float]:
        return {"replay": [cpu_seconds(r.process.pid) for r in replays], "redis": cpu_seconds(redis_pid)}

    def sample_cpu() -> None:
        cpu["start"] = mark()
        time.sleep(seconds)
        cpu["end"] = mark()

    marker = threading.Thread(target=sample_cpu)
    results = run_in_processes(jobs, gate, actors + (samplers if sampler else 0), timeout=seconds + 120,
                               on_go=marker.start)
    marker.join()
    actor_results = [r for r in results if "acked_games" in r]
    sampler_results = [r for r in results if "batches" in r]
    sampled = {"batches": sum(r["batches"] for r in sampler_results),
               "sample_s": [x for r in sampler_results for x in r["sample_s"]],
               "cpu_s": sum(r["cpu_s"] for r in sampler_results)}
    latencies = [x for r in actor_results for x in r["latencies_s"]]
    acked = sum(r["acked_games"] for r in actor_results)
    return {
        "actors": actors,
        "games_per_call": games_per_call,
        "samplers": samplers if sampler else 0,
        "games_per_s": round(acked / seconds, 1),
        "positions_per_s": round(sum(r["acked_positions"] for r in actor_results) / seconds),
        "duplicates": sum(r["duplicates"] for r in actor_results),
        "errors": sum(r["errors"] for r in actor_results),
        "add_games": percentiles_ms(latencies),
        "sample_batches_per_s": round(sampled["batches"] / seconds, 1),
        "batches_per_sampler": [r["batches"] for r in sampler_results],
        "sample_batch": percentiles_ms(sampled["sample_s"]),
        "cores": {"load_generator": round(sum(r["cpu_s"] for r in actor_results) / seconds, 2),
                  "sampler": round(sampled["cpu_s"] / seconds, 2),
                  "replay": round((sum(cpu["end"]["replay"]) - sum(cpu["start"]["replay"])) / seconds, 2),
                  "replay_per_shard": [round((b - a) / seconds, 2) for a, b in
                                       zip(cpu["start"]["replay"], cpu["end"]["replay"])],
                  "redis": round((cpu["end"]["redis"] - cpu["start"]["redis"]) / seconds, 2)},
        "positions_per_game": positions_per_game,
    }


def learner_in_process(config: MuZeroConfig, seconds: float) -> tuple[float, float]:
    """(steps/s, ms per train_step) of the learner on in-process batches, as `muzero bench`."""
    import torch

    from muzero_bench.bench_command import synthetic_replay
    from muzero_core.learner import Learner

    torch.set_num_threads(1)
    replay = synthetic_replay(config, games=200, length=GAME_STEPS)
    rng = np.random.default_rng(0)
    learner = Learner(config, NetworkShape.from_config(config, 4, 2), seed=0)
    train_s = []

    def step() -> None:
        batch = replay.sample_batch(config.batch_size, rng)
        t0 = time.perf_counter()
        _, priorities = learner.train_step(batch)
        train_s.append(time.perf_counter() - t0)
        replay.update_priorities(batch.position_ids, priorities)

    for _ in range(5):
        step()
    train_s.clear()
    start, steps = time.perf_counter(), 0
    while time.perf_counter() - start < seconds:
        step()
        steps += 1
    return steps / (time.perf_counter() - start), 1000 * statistics.median(train_s)


def learner_fed_by_replay(replays: list[Service], overrides: list[str], directory: Path,
                          seconds: float) -> float:
    address = ",".join(r.address for r in replays)
    learner = Service("learner", overrides, ["--replay-address", address,
                                            "--checkpoint-dir", str(directory / "checkpoints"),
                                            "--out", str(directory)], directory)
    try:
        learner.wait_serving()
        # timed from 3 s after its first step, not after SERVING: on a loaded machine its start-up
        # (its batch feeder process's imports included) would otherwise fall into the window
        deadline = time.monotonic() + 120
        while learner.metrics().get("muzero_learner_steps_total", 0) < 1 and time.monotonic() < deadline:
            time.sleep(0.2)
        time.sleep(3.0)  # past the first steps (compilation, first batches)
        first = learner.metrics()["muzero_learner_steps_total"]
        t0 = time.monotonic()
        time.sleep(seconds)
        last = learner.metrics()["muzero_learner_steps_total"]
        return (last - first) / (time.monotonic() - t0)
    finally:
        learner.stop()


def weights_latency(config: MuZeroConfig, followers: int, seconds: float, per_s: float) -> dict:
    """Publish-to-follower latency: a real Parameters service here, followers in processes."""
    import torch

    from muzero_core.networks import MuZeroNetwork
    from services.learner import ParametersServicer
    from services.runtime.grpc_runtime import Security, ServiceRuntime
    from services.wire import muzero_pb2_grpc as pb_grpc

    shape = NetworkShape.from_config(config, 4, 2)
    fingerprint = make_fingerprint(config, 4, 2)
    runtime = ServiceRuntime("learner", "127.0.0.1", 0, None, Security(), 64 << 20, workers=32)
    servicer = ParametersServicer(fingerprint)
    pb_grpc.add_ParametersServicer_to_server(servicer, runtime.server)
    runtime.start(["muzero.v1.Parameters"])
    network = MuZeroNetwork(shape)
    state = {k: v.detach().clone() for k, v in network.state_dict().items()}
    expected = {k: v.numpy() for k, v in state.items()}
    address = f"127.0.0.1:{runtime.port}"
    published: dict[int, float] = {}

    def publish() -> None:
        time.sleep(0.5)  # the followers' streams are open by then
        version, end = 0, time.monotonic() + seconds
        while time.monotonic() < end:
            version += 1
            with torch.no_grad():
                for v in state.values():
                    v.add_(0.001)
            published[version] = time.monotonic()
            servicer.publish(version, version, version, state)
            time.sleep(1.0 / per_s)

    publisher = threading.Thread(target=publish)
    gate = new_gate()
    load = FollowerLoad(address, fingerprint.SerializeToString(), shape.parameter_layout(), gate,
                        seconds + 2.0)
    jobs = [(run_follower, load) for _ in range(followers)]
    try:
        results = run_in_processes(jobs, gate, followers, timeout=seconds + 120, on_go=publisher.start)
    finally:
        if publisher.is_alive():
            publisher.join()
        runtime.stop(grace=1.0)
    latencies = [t - published[v] for r in results for v, t in r["arrivals"].items() if v in published]
    received = [len([v for v in r["arrivals"] if v in published]) for r in results]
    return {"followers": followers, "published": len(published), "published_per_s": per_s,
            "received_per_follower": {"min": min(received), "max": max(received)},
            "tensor_bytes": int(sum(v.nbytes for v in expected.values())), **percentiles_ms(latencies)}


def redis_bytes(client, before: int, games: int, positions: int) -> dict:
    used = int(client.info("memory")["used_memory"])
    return {"bytes_per_position": round((used - before) / positions, 1),
            "bytes_per_game": round((used - before) / games), "games": games, "positions": positions}


def run_services_bench(quick: bool = False, actor_counts: tuple[int, ...] = ACTOR_COUNTS,
                       seconds: float | None = None, replay_shards: int = 1,
                       games_per_call: int = 1, samplers: int = 1) -> dict[str, object]:
    seconds = seconds or (1.5 if quick else 8.0)
    config = load_config("cartpole", OVERRIDES)
    fingerprint = make_fingerprint(config, 4, 2).SerializeToString()
    recorded = record_games(16 if quick else 64)
    games = [encode_game(g, game_key="", actor_id="bench").SerializeToString() for g in recorded]
    positions_per_game = float(np.mean([g.length for g in recorded]))
    result: dict[str, object] = {
        "machine": {"cpus": os.cpu_count()},
        "replay_shards": replay_shards,
        "games": {"env": "CartPole-v1", "steps": positions_per_game, "recorded": len(recorded),
                  "request_bytes": int(np.mean([len(g) for g in games]))},
        "config": {"batch_size": config.batch_size, "unroll_steps": config.unroll_steps,
                   "replay_buffer_size": config.replay_buffer_size, "losses": "l^r+l^v+l^p+l^g+l^c"},
    }
    with tempfile.TemporaryDirectory(prefix="muzero-bench-services-") as tmp:
        directory = Path(tmp)
        redis = LocalRedis(directory / "redis").start()
        replays: list[Service] = []
        try:
            client = redis.client()
            redis_pid = int(client.info("server")["process_id"])
            before = int(client.info("memory")["used_memory"])
            for i in range(replay_shards):  # one Redis, a key prefix per shard
                extra = ["--redis-url", redis.url, "--redis-prefix", f"bench-shard{i}"]
                replays.append(Service("replay", OVERRIDES, extra, directory, name=f"replay-{i}"))
            for replay in replays:
                replay.wait_serving()
            window = config.replay_buffer_size
            for replay in replays:
                fill(replay.address, fingerprint, games, window)
            stored = sum(int(r.metrics()["muzero_replay_positions"]) for r in replays)
            result["redis"] = redis_bytes(client, before, window * replay_shards, stored)
            result["redis"]["full_window_mb"] = round(
                result["redis"]["bytes_per_position"] * window * positions_per_game / 2**20, 1)
            result["ingest"] = [ingest(replays, redis_pid, fingerprint, games, positions_per_game, n,
                                       seconds, config.batch_size, games_per_call=games_per_call,
                                       samplers=samplers)
                                for n in actor_counts]
            # what the replay takes with nobody sampling (issue 32's "cheaper games")
            result["ingest_alone"] = [ingest(replays, redis_pid, fingerprint, games, positions_per_game, n,
                                             seconds, config.batch_size, sampler=False,
                                             games_per_call=games_per_call)
                                      for n in actor_counts]
            in_process, train_ms = learner_in_process(config, 3.0 if quick else 10.0)
            fed = learner_fed_by_replay(replays, OVERRIDES, directory, 3.0 if quick else 15.0)
            # one learner-like client alone: what each part of a replay-fed step costs
            gate = new_gate()
            alone_load = SamplerLoad(",".join(r.address for r in replays), fingerprint, config.batch_size,
                                     gate, 2.0 if quick else 5.0)
            alone = run_in_processes([(run_sampler, alone_load)], gate, 1, timeout=120)[0]
            result["learner"] = {
                "in_process_steps_per_s": round(in_process, 1), "fed_by_replay_steps_per_s": round(fed, 1),
                "ratio": round(fed / in_process, 3),
                "per_step_ms": {"train_step": round(train_ms, 3),
                                "sample_batch_rpc": percentiles_ms(alone["sample_s"])["p50_ms"],
                                "decode": percentiles_ms(alone["decode_s"])["p50_ms"],
                                "update_priorities_rpc": percentiles_ms(alone["update_s"])["p50_ms"]},
                "device": "cpu (no H2D copy)"}
        finally:
            for replay in replays:
                replay.stop()
            redis.stop()
    result["weights"] = weights_latency(config, 8, 2.0 if quick else 10.0, 20.0)
    return result
