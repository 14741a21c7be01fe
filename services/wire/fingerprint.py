"""The run's config fingerprint: what peers must agree on to exchange data."""

from __future__ import annotations

from muzero_core.config import MuZeroConfig
from services.wire import muzero_pb2 as pb

# what the stored games depend on: a Redis prefix keeps the first run's and refuses others
FIELDS = ("env_id", "observation_shape", "action_count", "state_dim", "hidden",
          "reward_support_size", "value_support_size", "unroll_steps", "td_steps", "discount")
# what peers must also agree on to exchange batches (not the stored games: a run may restart
# with or without a target network on the same games; nor on how a network's heads are read,
# which its weights do)
PEER_FIELDS = (*FIELDS, "bootstrap_from_target_network", "support_space")


def make_fingerprint(config: MuZeroConfig, observation_dim: int, action_count: int) -> pb.ConfigFingerprint:
    # a variant of the environment (env_variant) is another environment, and so is a decision
    # every N frames (action_repeat: a stored step is N frames, its reward their sum): both travel
    # in env_id, so that services playing differently refuse each other's games and weights
    parts = [config.env_id]
    if config.env_variant:
        parts.append(config.env_variant)
    if config.action_repeat > 1:
        parts.append(f"action_repeat={config.action_repeat}")
    env = "/".join(parts)
    return pb.ConfigFingerprint(
        env_id=env, observation_shape=[observation_dim], action_count=action_count,
        state_dim=config.state_dim, hidden=list(config.hidden),
        reward_support_size=config.reward_support_size, value_support_size=config.value_support_size,
        unroll_steps=config.unroll_steps, td_steps=config.td_steps, discount=config.discount,
        bootstrap_from_target_network=config.target_network_interval > 0,
        support_space=config.support_space)


def _value(fp: pb.ConfigFingerprint, name: str) -> object:
    value = getattr(fp, name)
    if name == "support_space":
        return value or "transformed"
    return list(value) if name in ("observation_shape", "hidden") else value


def differences(local: pb.ConfigFingerprint, remote: pb.ConfigFingerprint) -> list[str]:
    """'name: here X, peer Y' for each field that differs; empty when they agree."""
    if remote.ByteSize() == 0:
        return ["no config fingerprint in the request"]
    return [f"{name}: here {_value(local, name)!r}, peer {_value(remote, name)!r}"
            for name in PEER_FIELDS if _value(local, name) != _value(remote, name)]
