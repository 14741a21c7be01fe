"""Seed-level statistics: two-sided permutation tests, Holm's correction, effect sizes."""

from __future__ import annotations

import math

import pytest

from muzero_research.statistics import (
    bootstrap_difference_interval,
    bootstrap_interval,
    clopper_pearson,
    cohens_d,
    fisher_exact_p,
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


def test_fisher_exact_two_sided_on_known_tables() -> None:
    # the tea-tasting table [[3, 1], [1, 3]]: 34 of the 70 tables are no more likely
    assert fisher_exact_p(3, 4, 1, 4) == pytest.approx(34 / 70)
    assert fisher_exact_p(10, 10, 0, 10) == pytest.approx(2 / math.comb(20, 10))
    assert fisher_exact_p(5, 10, 5, 10) == pytest.approx(1.0)
    assert fisher_exact_p(7, 10, 3, 10) == pytest.approx(fisher_exact_p(3, 10, 7, 10))


def test_clopper_pearson_matches_the_exact_interval() -> None:
    assert clopper_pearson(5, 10) == pytest.approx((0.18709, 0.81291), abs=1e-5)
    assert clopper_pearson(7, 10) == pytest.approx((0.34755, 0.93326), abs=1e-5)
    low, high = clopper_pearson(0, 10)
    assert low == 0.0 and high == pytest.approx(1 - 0.025 ** (1 / 10), abs=1e-9)
    low, high = clopper_pearson(10, 10)
    assert high == 1.0 and low == pytest.approx(0.025 ** (1 / 10), abs=1e-9)
    with pytest.raises(ValueError, match="11 of 10"):
        clopper_pearson(11, 10)


def test_the_bootstrap_difference_interval_is_of_other_minus_base() -> None:
    assert bootstrap_difference_interval([1.0, 1.0, 1.0], [3.0, 3.0, 3.0]) == (2.0, 2.0)
    base, other = [10.0, 12.0, 9.0, 14.0, 11.0], [20.0, 25.0, 18.0, 22.0, 24.0]
    low, high = bootstrap_difference_interval(base, other)
    assert low < sum(other) / 5 - sum(base) / 5 < high and low > 0
