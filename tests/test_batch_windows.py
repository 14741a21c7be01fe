"""The compiled gather of training windows (muzero_core/batch_windows.py) against the numpy
reference it replaces, bit for bit; and the replay's in-place batch encoding against the codec's."""

from __future__ import annotations

import numpy as np
import pytest

from muzero_core.game import GameRecord
from muzero_core.replay_buffer import ReplayBuffer
from services.batches.batch_encoding import write_batch
from services.wire import muzero_pb2 as pb
from services.wire.codec import decode_batch, encode_batch


def _game(rng: np.random.Generator, length: int, terminated: bool) -> GameRecord:
    return GameRecord(rng.standard_normal((length + 1, 4)).astype(np.float32), rng.integers(0, 3, length),
                      rng.standard_normal(length).astype(np.float32),
                      rng.dirichlet([1, 1, 1], length).astype(np.float32),
                      rng.standard_normal(length).astype(np.float32), terminated=terminated,
                      bootstrap_value=0.0 if terminated else float(rng.standard_normal()),
                      training_step=int(rng.integers(0, 100)))


@pytest.mark.parametrize("fresh_bootstrap", [False, True])
def test_compiled_windows_equal_the_numpy_reference(fresh_bootstrap: bool) -> None:
    rng = np.random.default_rng(3)
    buffer = ReplayBuffer(4, 3, max_games=12, unroll_steps=5, td_steps=3, discount=0.97, alpha=0.6,
                          beta=0.4, initial_capacity=64, fresh_bootstrap=fresh_bootstrap)
    for g in range(30):  # evictions move base and head ids; short games end inside windows
        buffer.add_game(_game(rng, int(rng.integers(1, 9)), terminated=bool(g % 3)))
    for _ in range(20):
        batch = buffer.sample_batch(64, rng)
        rows = batch.position_ids - buffer.base_id
        reference = buffer._windows_reference(rows, batch.weights)
        for name, got, want in zip(batch._fields, batch, reference):
            assert got.dtype == want.dtype and got.shape == want.shape, name
            np.testing.assert_array_equal(got, want, err_msg=name)
            # equal as bytes too (the sign of a masked zero included): what the wire carries
            assert got.tobytes() == np.ascontiguousarray(want).tobytes(), name


def test_the_replays_batch_encoding_is_the_codecs() -> None:
    rng = np.random.default_rng(4)
    buffer = ReplayBuffer(4, 3, max_games=10, unroll_steps=4, td_steps=2, discount=0.9, alpha=1.0,
                          beta=1.0, fresh_bootstrap=True)
    for g in range(6):
        buffer.add_game(_game(rng, 7, terminated=bool(g % 2)))
    batch = buffer.sample_batch(16, rng)
    message = pb.Batch()
    write_batch(message, batch)
    assert message.SerializeToString() == encode_batch(batch).SerializeToString()
    for name, got, want in zip(batch._fields, decode_batch(message), batch):
        np.testing.assert_array_equal(got, want, err_msg=name)
