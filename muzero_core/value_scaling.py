"""MuZero's invertible value scaling h(x) = sign(x)(sqrt(|x|+1)-1) + eps x, in plain math so that
the config (and everything that only reads configs) does not import torch."""

from __future__ import annotations

import math

EPS = 0.001


def transform(x: float) -> float:
    return math.copysign(math.sqrt(abs(x) + 1) - 1, x) + EPS * x
