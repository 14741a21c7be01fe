"""Seed-level statistics for comparing runs: permutation tests, Holm's correction, effect sizes.

Seeds are the unit: each run gives one number (e.g. its mean reward over the final window) and
two sets of runs are compared through those numbers, as the paper's spread is across runs."""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable

import numpy as np


def permutation_p_value(base: list[float], other: list[float], draws: int = 20000,
                        two_sided: bool = False) -> float:
    """p of mean(other) - mean(base) under random relabelling of the pooled values: one-sided (the
    share of labellings whose difference is at least the observed one) or two-sided (at least its
    size, either sign). Exact over every split when there are at most `draws` of them, else from
    `draws` seeded shuffles."""
    if not base or not other:
        return float("nan")
    pooled = np.array(base + other, np.float64)
    size, n = len(pooled), len(other)
    exact = math.comb(size, n) <= draws
    if exact:
        picks = np.array(list(itertools.combinations(range(size), n)))
    else:
        rng = np.random.default_rng(0)
        picks = np.array([rng.permutation(size)[:n] for _ in range(draws)])
    # a split's difference of means from the sum of the values labelled "other"
    picked = pooled[picks].sum(axis=1)
    diffs = picked / n - (pooled.sum() - picked) / (size - n)
    observed = float(np.mean(other) - np.mean(base))
    if two_sided:
        above = int(np.sum(np.abs(diffs) >= abs(observed) - 1e-9))
    else:
        above = int(np.sum(diffs >= observed - 1e-9))
    # sampled: count the observed labelling itself, so p is never 0 (Phipson and Smyth)
    return above / len(picks) if exact else (above + 1) / (draws + 1)


def smallest_p_value(n_base: int, n_other: int, two_sided: bool = True) -> float:
    """The smallest p an exact permutation test can give with these seed counts: below it no
    difference can be established, whatever the data."""
    return (2 if two_sided else 1) / math.comb(n_base + n_other, n_other)


def holm(p_values: list[float]) -> list[float]:
    """Holm's step-down adjustment for a family of tests (NaN p-values are left out of it)."""
    order = [i for i in np.argsort(p_values) if not math.isnan(p_values[i])]
    m = len(order)
    adjusted = [float("nan")] * len(p_values)
    running = 0.0
    for rank, i in enumerate(order):
        running = max(running, min(1.0, (m - rank) * p_values[i]))
        adjusted[i] = running
    return adjusted


def cohens_d(base: list[float], other: list[float]) -> float:
    """(mean(other) - mean(base)) over the pooled std (ddof=1)."""
    if len(base) < 2 or len(other) < 2:
        return float("nan")
    pooled = ((len(base) - 1) * np.var(base, ddof=1) + (len(other) - 1) * np.var(other, ddof=1)) / (
        len(base) + len(other) - 2)
    return float((np.mean(other) - np.mean(base)) / math.sqrt(pooled)) if pooled > 0 else float("nan")


def sample_std(values: list[float]) -> float:
    """The std with ddof=1 (pandas' default, the paper's table script's); NaN below 2 values."""
    return float(np.std(values, ddof=1)) if len(values) > 1 else float("nan")


def bootstrap_interval(values: list[float], level: float = 0.95, draws: int = 10000,
                       seed: int = 0) -> tuple[float, float]:
    """Percentile bootstrap interval of the mean: resample the values with replacement `draws`
    times (seeded), take the (1 - level) / 2 and (1 + level) / 2 quantiles of the means."""
    if not values:
        return float("nan"), float("nan")
    a = np.asarray(values, np.float64)
    rng = np.random.default_rng(seed)
    means = a[rng.integers(0, len(a), (draws, len(a)))].mean(axis=1)
    low, high = np.quantile(means, [(1 - level) / 2, (1 + level) / 2])
    return float(low), float(high)


def bootstrap_difference_interval(base: list[float], other: list[float], level: float = 0.95,
                                  draws: int = 10000, seed: int = 0) -> tuple[float, float]:
    """Percentile bootstrap interval of mean(other) - mean(base): each group resampled with
    replacement on its own (seeded), `draws` times."""
    if not base or not other:
        return float("nan"), float("nan")
    a, b = np.asarray(base, np.float64), np.asarray(other, np.float64)
    rng = np.random.default_rng(seed)
    diffs = (b[rng.integers(0, len(b), (draws, len(b)))].mean(axis=1)
             - a[rng.integers(0, len(a), (draws, len(a)))].mean(axis=1))
    low, high = np.quantile(diffs, [(1 - level) / 2, (1 + level) / 2])
    return float(low), float(high)


def fisher_exact_p(successes_a: int, n_a: int, successes_b: int, n_b: int) -> float:
    """Two-sided Fisher's exact test of two proportions: the probability, with the margins fixed,
    of every table no more likely than the observed one (the usual two-sided rule)."""
    total, successes = n_a + n_b, successes_a + successes_b
    denominator = math.comb(total, n_a)

    def probability(k: int) -> float:  # k successes in group a
        return math.comb(successes, k) * math.comb(total - successes, n_a - k) / denominator

    observed = probability(successes_a)
    low, high = max(0, successes - n_b), min(successes, n_a)
    return min(1.0, sum(p for k in range(low, high + 1)
                        if (p := probability(k)) <= observed * (1 + 1e-9)))


def _binomial_cdf(k: int, n: int, p: float) -> float:
    return sum(math.comb(n, i) * p ** i * (1 - p) ** (n - i) for i in range(k + 1))


def clopper_pearson(successes: int, n: int, level: float = 0.95) -> tuple[float, float]:
    """The exact (Clopper-Pearson) binomial interval of successes / n, by bisection on the
    binomial tails (no scipy): the p at which P(X >= k) and P(X <= k) reach (1 - level) / 2."""
    if n <= 0 or not 0 <= successes <= n:
        raise ValueError(f"clopper_pearson: need 0 <= successes <= n and n > 0, got {successes} of {n}")
    tail = (1 - level) / 2

    def bisect(below: Callable[[float], bool]) -> float:
        lo, hi = 0.0, 1.0
        for _ in range(100):
            mid = (lo + hi) / 2
            lo, hi = (mid, hi) if below(mid) else (lo, mid)
        return (lo + hi) / 2

    # lower: the p where P(X >= k | p) = tail (it rises with p); upper: where P(X <= k | p) = tail
    lower = 0.0 if successes == 0 else bisect(lambda p: 1 - _binomial_cdf(successes - 1, n, p) < tail)
    upper = 1.0 if successes == n else bisect(lambda p: _binomial_cdf(successes, n, p) > tail)
    return lower, upper
