"""MuZero's invertible value scaling h(x) = sign(x)(sqrt(|x|+1)-1) + eps x, in plain math and
numpy so that the config, and the processes that only search (they decode the heads with
`bin_values_array`), do not import torch. `support.py` has the torch versions for training."""

from __future__ import annotations

import functools
import math

import numpy as np

EPS = 0.001


def transform(x: float) -> float:
    return math.copysign(math.sqrt(abs(x) + 1) - 1, x) + EPS * x


@functools.lru_cache(maxsize=16)
def bin_values_array(size: int) -> np.ndarray:
    """h^-1(i) for the bins i = -size..size, in float64 (cast by the caller): the one definition
    of the values the bins stand for, for support.py's torch code and inference.py's compiled
    decoder alike. h^-1(y) = sign(y)(((sqrt(1 + 4 eps (|y| + 1 + eps)) - 1) / (2 eps))^2 - 1),
    its inner root written as 2c / (sqrt(1 + 4 eps c) + 1) without the cancelling subtraction."""
    bins = np.arange(-size, size + 1, dtype=np.float64)
    c = np.abs(bins) + 1 + EPS
    root = 2 * c / (np.sqrt(1 + 4 * EPS * c) + 1)
    values = np.sign(bins) * (root ** 2 - 1)
    values.flags.writeable = False  # cached: the loss asks for it every step
    return values
