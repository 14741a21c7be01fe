"""Arrays, games, batches and weights to and from the wire messages, checked on the way in.

Every decoder raises `WireError` with the field named when a dtype is not allowed, a shape is
inconsistent with the bytes, values are not finite or the game's shapes disagree with the config.
Nothing here unpickles: bytes become arrays only through numpy.frombuffer."""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from muzero_core.game import GameRecord
from muzero_core.replay_buffer import Batch
from services.wire import muzero_pb2 as pb

if TYPE_CHECKING:  # torch only where weights are encoded (the learner); decoding needs none
    import torch

ALLOWED_DTYPES = {"float32", "float64", "int64", "int32", "uint8", "bool"}
MAX_ELEMENTS = 1 << 26
MAX_DIMENSIONS = 8


class WireError(ValueError):
    """A message is malformed: the text names the field and what is wrong."""


def encode_array(array: np.ndarray) -> pb.Tensor:
    a = np.ascontiguousarray(array)
    if a.dtype.name not in ALLOWED_DTYPES:
        raise WireError(f"dtype {a.dtype.name} cannot be sent")
    return pb.Tensor(dtype=a.dtype.name, shape=list(a.shape), data=a.astype(a.dtype.newbyteorder("<"),
                                                                          copy=False).tobytes())


def decode_array(tensor: pb.Tensor, field: str, dtype: str | None = None,
                 shape: tuple[int | None, ...] | None = None, finite: bool = False,
                 copy: bool = True) -> np.ndarray:
    """The array a Tensor holds; `shape` may use None for any size along an axis. copy=False:
    a read-only view of the message's bytes where the byte order allows (no copy), for callers
    that only read it (the replay copies a game's arrays into its index and Redis anyway)."""
    if tensor.dtype not in ALLOWED_DTYPES:
        raise WireError(f"{field}: dtype '{tensor.dtype}' is not one of {sorted(ALLOWED_DTYPES)}")
    if dtype is not None and tensor.dtype != dtype:
        raise WireError(f"{field}: dtype must be {dtype}, got {tensor.dtype}")
    dims = tuple(int(d) for d in tensor.shape)
    if len(dims) > MAX_DIMENSIONS:
        raise WireError(f"{field}: {len(dims)} dimensions, the limit is {MAX_DIMENSIONS}")
    if any(d < 0 for d in dims):
        raise WireError(f"{field}: negative dimension in shape {list(dims)}")
    count = math.prod(dims)  # Python ints: an int64 product wraps ([2**62, 4] gives 0)
    if count > MAX_ELEMENTS:
        raise WireError(f"{field}: {count} elements is more than the limit {MAX_ELEMENTS}")
    item = np.dtype(tensor.dtype).newbyteorder("<")
    data = tensor.data  # read once: each read of a bytes field makes a new bytes object
    if len(data) != count * item.itemsize:
        raise WireError(f"{field}: {len(data)} bytes do not hold shape {list(dims)} of "
                        f"{tensor.dtype} ({count * item.itemsize} bytes)")
    if shape is not None and (len(shape) != len(dims) or
                              any(e is not None and e != d for e, d in zip(shape, dims))):
        want = ", ".join("*" if e is None else str(e) for e in shape)
        raise WireError(f"{field}: shape must be [{want}], got {list(dims)}")
    array = np.frombuffer(data, dtype=item).reshape(dims).astype(item.newbyteorder("="), copy=copy)
    if finite and not np.isfinite(array).all():
        raise WireError(f"{field}: contains NaN or infinity")
    return array


def encode_game(game: GameRecord, game_key: str, actor_id: str = "", weights_version: int = 0) -> pb.Game:
    return pb.Game(
        game_key=game_key, observations=encode_array(game.observations.astype(np.float32)),
        actions=encode_array(game.actions.astype(np.int64)),
        rewards=encode_array(game.rewards.astype(np.float32)),
        policies=encode_array(game.policies.astype(np.float32)),
        root_values=encode_array(game.root_values.astype(np.float32)),
        terminated=game.terminated, bootstrap_value=game.bootstrap_value,
        weights_version=weights_version, training_step=game.training_step, actor_id=actor_id)


def decode_game(message: pb.Game, observation_dim: int, action_count: int) -> GameRecord:
    if not message.game_key:
        raise WireError("game_key: empty (every game needs a unique key)")
    # read-only views of the message's bytes: nothing downstream writes to a decoded game
    obs = decode_array(message.observations, "observations", "float32", (None, observation_dim), True,
                       copy=False)
    t = obs.shape[0] - 1
    if t < 1:
        raise WireError("observations: a game needs at least 2 observations (one step)")
    game = GameRecord(
        observations=obs,
        actions=decode_array(message.actions, "actions", "int64", (t,), copy=False),
        rewards=decode_array(message.rewards, "rewards", "float32", (t,), True, copy=False),
        policies=decode_array(message.policies, "policies", "float32", (t, action_count), True,
                              copy=False),
        root_values=decode_array(message.root_values, "root_values", "float32", (t,), True,
                                 copy=False),
        terminated=message.terminated, bootstrap_value=float(message.bootstrap_value),
        training_step=int(message.training_step))
    # shapes, dtypes and finiteness are checked above; what is left of GameRecord.validate
    if game.actions.min() < 0 or game.actions.max() >= action_count:
        raise WireError(f"game field 'actions': values must be in [0, {action_count})")
    if not math.isfinite(game.bootstrap_value):
        raise WireError("game field 'bootstrap_value': not finite")
    return game


BATCH_FIELDS = Batch._fields
# what the replay sends for each field (muzero_core/replay_buffer.py `_windows`): any other dtype
# is a peer that is not ours, and the learner's torch code would fail on it or, worse, cast it
BATCH_DTYPES = {name: "float32" for name in BATCH_FIELDS} | {
    "actions": "int64", "position_ids": "int64", "target_steps": "int64"}


@dataclass(frozen=True)
class BatchShape:
    """The shape a batch must have for this learner: rows B (None: any), K, O, A, and whether the
    replay leaves the bootstrap to the learner (a target network: [B, K+1, O] and [B, K+1]) or
    sends whole targets (both empty: [B, 0, O] and [B, 0])."""
    rows: int | None
    unroll_steps: int
    observation_dim: int
    action_count: int
    bootstrap: bool


def batch_shapes(shape: BatchShape, rows: int) -> dict[str, tuple[int, ...]]:
    b, k1, o, a = rows, shape.unroll_steps + 1, shape.observation_dim, shape.action_count
    kb = k1 if shape.bootstrap else 0
    return {"observations": (b, k1, o), "actions": (b, k1 - 1), "target_rewards": (b, k1),
            "target_values": (b, k1), "target_policies": (b, k1, a), "mask": (b, k1),
            "policy_mask": (b, k1), "weights": (b,), "position_ids": (b,), "target_mask": (b, k1),
            "target_steps": (b,), "bootstrap_observations": (b, kb, o), "bootstrap_discounts": (b, kb)}


def encode_batch(batch: Batch) -> pb.Batch:
    return pb.Batch(**{name: encode_array(getattr(batch, name)) for name in BATCH_FIELDS})


def _inferred_shape(message: pb.Batch) -> BatchShape:
    """Without a config to hold it to: the shape the batch's own leading fields declare, so that
    at least every field agrees with every other."""
    def dims(name: str, count: int) -> tuple[int, ...]:
        found = tuple(int(d) for d in getattr(message, name).shape)
        if len(found) != count:
            raise WireError(f"{name}: {len(found)} dimensions, must be {count}")
        return found
    _, k1, o = dims("observations", 3)
    a = dims("target_policies", 3)[2]
    kb = dims("bootstrap_discounts", 2)[1]
    if k1 < 1 or kb not in (0, k1):
        raise WireError(f"bootstrap_discounts: {kb} columns, must be 0 or K+1 = {k1}")
    return BatchShape(None, k1 - 1, o, a, bootstrap=kb > 0)


def decode_batch(message: pb.Batch, shape: BatchShape | None = None) -> Batch:
    """Every field with its dtype, its shape (from `shape`, or consistent with the others when it
    is None) and finite values where it is a float."""
    shape = shape or _inferred_shape(message)
    rows = shape.rows
    if rows is None:
        declared = tuple(message.position_ids.shape)
        if len(declared) != 1:
            raise WireError(f"position_ids: shape must be [B], got {list(declared)}")
        rows = int(declared[0])
    if rows < 1:
        raise WireError(f"position_ids: a batch needs at least one row, got {rows}")
    expected = batch_shapes(shape, rows)
    return Batch(**{name: decode_array(getattr(message, name), name, BATCH_DTYPES[name], expected[name],
                                       finite=BATCH_DTYPES[name] == "float32")
                    for name in BATCH_FIELDS})


def encode_state_dict(state: Mapping[str, torch.Tensor]) -> list[pb.NamedTensor]:
    return [pb.NamedTensor(name=name, tensor=encode_array(t.detach().cpu().numpy()))
            for name, t in state.items()]


def decode_weights(tensors, layout: Mapping[str, tuple[int, ...]]) -> dict[str, np.ndarray]:
    """Weights from the wire as float32 arrays, checked name by name against the local
    network's layout (NetworkShape.parameter_layout: names and shapes)."""
    received = {t.name: t.tensor for t in tensors}
    missing = sorted(set(layout) - set(received))
    extra = sorted(set(received) - set(layout))
    if missing or extra:
        raise WireError(f"weights: missing {missing}, unexpected {extra}")
    return {name: decode_array(received[name], f"weights[{name}]", "float32", tuple(shape), finite=True)
            for name, shape in layout.items()}
