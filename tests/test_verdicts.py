"""The verdict rules (siloflow.verdicts): each flips at its stated threshold, says "not
resolved" where the error exceeds the resolution, and the pair level grows with the number of
pairs as Bonferroni's correction does."""
import math

import pytest

from siloflow.verdicts import (AGREES, DIFFERS, NOT_RESOLVED, Outcome, bound_rule, different_rule, pair_level,
                               positive_rule, same_rule, value_rule, worst)

EPS = 1e-6


def test_pair_level_is_two_sigma_for_one_pair_and_bonferroni_beyond():
    assert pair_level(1) == pytest.approx(2.0)
    assert pair_level(10) == pytest.approx(2.837, abs=1e-3)
    assert pair_level(6) < pair_level(10) < pair_level(45)
    with pytest.raises(ValueError, match="at least one pair"):
        pair_level(0)


def test_value_rule_flips_at_two_sigma_beyond_the_tolerance():
    """0.5 +- 0.01 against 0.45 with tolerance 0.03: the excess 0.02 is 2 sigma."""
    assert value_rule(0.5 - EPS, 0.01, 0.45, 0.03).verdict == AGREES
    assert value_rule(0.5 + EPS, 0.01, 0.45, 0.03).verdict == DIFFERS
    assert value_rule(0.4 - EPS, 0.01, 0.45, 0.03).verdict == DIFFERS      # below as well
    assert value_rule(0.45, 0.01, 0.45).statistic == "pull +0.0, ratio 1.000"


def test_value_rule_is_not_resolved_by_an_error_beyond_the_resolution():
    assert value_rule(0.42, 0.39, 0.25, resolution=0.0625).verdict == NOT_RESOLVED
    assert value_rule(0.25, 0.0625 + EPS, 0.25, resolution=0.0625).verdict == NOT_RESOLVED
    assert value_rule(0.25, 0.0625 - EPS, 0.25, resolution=0.0625).verdict == AGREES
    # far beyond its error, a large error still differs
    assert value_rule(2.0, 0.39, 0.25, resolution=0.0625).verdict == DIFFERS
    assert value_rule(math.nan, 0.1, 0.25) is None and value_rule(0.3, 0.0, 0.25) is None


def test_positive_rule_needs_two_sigma_and_a_small_enough_error_to_differ():
    assert positive_rule(0.2 + EPS, 0.1).verdict == AGREES
    assert positive_rule(0.2 - EPS, 0.1, resolution=0.1).verdict == DIFFERS
    assert positive_rule(0.0, 0.1 + EPS, resolution=0.1).verdict == NOT_RESOLVED
    assert positive_rule(-1.0, 0.01, resolution=0.1).verdict == DIFFERS


def test_same_rule_flips_at_the_pair_level_beyond_a_relative_tolerance():
    """Two values 1 % + 2 sigma apart (relative, sigma of the difference 0.01 * sqrt(2))."""
    e = 0.001
    d = 0.01 * 1.0 + 2.0 * math.hypot(e, e)
    assert same_rule([([1.0 - d / 2, 1.0 + d / 2 - EPS], [e, e])], 0.01, relative=True).verdict == AGREES
    assert same_rule([([1.0 - d / 2, 1.0 + d / 2 + EPS], [e, e])], 0.01, relative=True).verdict == DIFFERS
    # five values: ten pairs, the level 2.84
    vals = [1.0, 1.0, 1.0, 1.0, 1.0 + 2.5 * math.hypot(e, e)]
    assert same_rule([(vals, [e] * 5)]).verdict == AGREES
    assert same_rule([(vals[3:], [e] * 2)]).verdict == DIFFERS
    # errors larger than the resolution: not resolved
    assert same_rule([([1.0, 1.0], [0.02, 0.02])], 0.01, resolution=0.01, relative=True).verdict == NOT_RESOLVED
    assert same_rule([([1.0], [0.1])]) is None


def test_different_rule_is_the_same_rule_turned_round():
    e = 0.01
    assert different_rule([([0.0, 2 * math.hypot(e, e) + EPS], [e, e])]).verdict == AGREES
    assert different_rule([([0.0, 2 * math.hypot(e, e) - EPS], [e, e])], resolution=0.1).verdict == DIFFERS
    assert different_rule([([0.0, 0.0], [0.1, 0.1])], resolution=0.1).verdict == NOT_RESOLVED


def test_bound_rule_and_worst():
    assert bound_rule(2.0 - EPS, 2.0).verdict == AGREES and bound_rule(2.0 + EPS, 2.0).verdict == DIFFERS
    a, d, n = Outcome(AGREES, "a"), Outcome(DIFFERS, "d"), Outcome(NOT_RESOLVED, "n")
    assert worst([a, n]).verdict == NOT_RESOLVED and worst([a, n, d]).verdict == DIFFERS
    assert worst([a, None]).statistic == "a" and worst([None]) is None
    with pytest.raises(ValueError, match="one of"):
        Outcome("agree", "x")
