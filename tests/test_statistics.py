"""Seed-level statistics: two-sided permutation tests, Holm's correction, effect sizes."""

from __future__ import annotations

import math

import pytest

from muzero_research.statistics import (
    bootstrap_interval,
    cohens_d,
    holm,
    permutation_p_value,
    sample_std,
    smallest_p_value,
)


def test_two_sided_permutation_counts_both_tails() -> None:
    # 3 vs 3: 20 splits; the observed one and its mirror are the two most extreme
    assert permutation_p_value([1.0, 2.0, 3.0], [4.0, 5.0, 6.0], two_sided=True) == pytest.approx(0.1)
    assert permutation_p_value([4.0, 5.0, 6.0], [1.0, 2.0, 3.0], two_sided=True) == pytest.approx(0.1)
    assert permutation_p_value([1.0, 2.0, 3.0], [4.0, 5.0, 6.0]) == pytest.approx(0.05)
    assert smallest_p_value(3, 3) == pytest.approx(0.1)
    assert smallest_p_value(5, 5) == pytest.approx(2 / 252)
    same = permutation_p_value([1.0, 2.0, 3.0], [1.0, 2.0, 3.0], two_sided=True)
    assert same == pytest.approx(1.0)


def test_holm_steps_down_and_stays_monotone() -> None:
    adjusted = holm([0.01, 0.04, 0.03, 0.5])
    assert adjusted == pytest.approx([0.04, 0.09, 0.09, 0.5])
    assert math.isnan(holm([0.2, float("nan")])[1]) and holm([0.2, float("nan")])[0] == 0.2


def test_cohens_d_uses_the_pooled_sample_std() -> None:
    assert cohens_d([1.0, 2.0, 3.0], [2.0, 3.0, 4.0]) == pytest.approx(1.0)
    assert math.isnan(cohens_d([1.0], [2.0, 3.0]))


def test_sample_std_is_ddof_1_as_the_papers_pandas() -> None:
    # squared deviations 2.25 + 0.25 + 0.25 + 2.25 = 5, over n - 1 = 3
    assert sample_std([1.0, 2.0, 3.0, 4.0]) == pytest.approx(math.sqrt(5 / 3))
    assert math.isnan(sample_std([5.0]))


def test_bootstrap_interval_on_cases_computed_by_hand() -> None:
    assert bootstrap_interval([7.0, 7.0, 7.0]) == (7.0, 7.0)
    # two values: resampled means are 0, 0.5 and 1 with chances 1/4, 1/2, 1/4
    assert bootstrap_interval([0.0, 1.0]) == (0.0, 1.0)
    assert bootstrap_interval([0.0, 1.0], level=0.4) == (0.5, 0.5)
    low, high = bootstrap_interval(list(range(100)))
    assert 43 < low < 46 and 53 < high < 56  # mean 49.5, standard error 2.9
