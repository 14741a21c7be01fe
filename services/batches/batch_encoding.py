"""A sampled batch written straight into the SampleBatch reply (the replay's side of the wire).

`codec.encode_batch` builds a Tensor message per field and copies each into a new Batch, which
the reply then copies again; with `dtype.name` looked up per field that was a quarter of a
SampleBatch's CPU (py-spy, issue 32). Here each field's bytes are set once, in place, in the
reply's own Batch. The bytes on the wire are those of `encode_batch` (tests/test_batch_encoding.py),
so `codec.decode_batch` reads them unchanged."""

from __future__ import annotations

import sys

import numpy as np

from muzero_core.replay_buffer import Batch
from services.wire import muzero_pb2 as pb
from services.wire.codec import ALLOWED_DTYPES, WireError

_LITTLE = sys.byteorder == "little"
_NAMES = {np.dtype(name): name for name in ALLOWED_DTYPES}  # native dtype -> its wire name


def write_array(tensor: pb.Tensor, array: np.ndarray) -> None:
    """`codec.encode_array`'s fields, set in place in a (fresh) Tensor."""
    name = _NAMES.get(array.dtype)
    if name is None:
        name = array.dtype.name
        if name not in ALLOWED_DTYPES:
            raise WireError(f"dtype {name} cannot be sent")
    tensor.dtype = name
    tensor.shape.extend(array.shape)
    if _LITTLE or array.dtype.itemsize == 1:
        tensor.data = array.tobytes()  # C order, as ascontiguousarray(...).tobytes()
    else:
        tensor.data = np.ascontiguousarray(array).astype(array.dtype.newbyteorder("<")).tobytes()


def write_batch(message: pb.Batch, batch: Batch) -> None:
    """Every field of the batch into `message` (a reply's empty Batch)."""
    for name, array in zip(Batch._fields, batch):
        write_array(getattr(message, name), array)
