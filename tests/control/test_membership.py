"""Fuzzy sets and normalised firing strengths at hand-picked points (the compiled functions,
called from Python)."""

import math

import pytest

from fmrac_cosim.control.membership import (
    firing_strengths,
    gaussian,
    membership_code,
    normalised,
    trapezoidal,
    triangular,
)
from fmrac_cosim.control.params import MEMBERSHIP_KINDS

C = math.pi / 2


@pytest.mark.parametrize(
    ("v", "expected"),
    [
        (-math.pi, (1.0, 0.0, 0.0)),  # beyond -c: N saturates
        (-C, (1.0, 0.0, 0.0)),
        (-math.pi / 4, (0.5, 0.5, 0.0)),
        (0.0, (0.0, 1.0, 0.0)),
        (math.pi / 8, (0.0, 0.75, 0.25)),
        (C, (0.0, 0.0, 1.0)),
        (3.0, (0.0, 0.0, 1.0)),
    ],
)
def test_triangular_default_sets(v, expected):
    assert triangular(v, C) == pytest.approx(expected, abs=1e-15)


def test_triangular_sums_to_one_everywhere():
    for k in range(-40, 41):
        mu = triangular(k * 0.1, C)
        assert sum(mu) == pytest.approx(1.0, abs=1e-15)
        assert min(mu) >= 0.0


def test_gaussian_width_is_half_the_span():
    e2 = math.exp(-2.0)
    assert gaussian(0.0, C) == pytest.approx((e2, 1.0, e2), rel=1e-14)
    assert gaussian(C, C) == pytest.approx((math.exp(-8.0), e2, 1.0), rel=1e-14)
    total = 1.0 + 2.0 * e2
    assert firing_strengths(membership_code("gaussian"), 0.0, C) == pytest.approx(
        (e2 / total, 1.0 / total, e2 / total), rel=1e-14
    )


@pytest.mark.parametrize(
    ("v", "expected"),
    [
        (0.1, (0.0, 1.0, 0.0)),  # inside the core |v| <= c/4 = 0.25
        (0.625, (0.0, 0.5, 0.5)),  # (1 - 0.625)/0.75 and (0.625 - 0.25)/0.75
        (-0.625, (0.5, 0.5, 0.0)),
        (1.0, (0.0, 0.0, 1.0)),
        (-2.0, (1.0, 0.0, 0.0)),
    ],
)
def test_trapezoidal_sets(v, expected):
    assert trapezoidal(v, 1.0) == pytest.approx(expected, abs=1e-15)


def test_normalised_divides_by_the_sum():
    assert normalised((1.0, 2.0, 1.0)) == pytest.approx((0.25, 0.5, 0.25))
    kind = membership_code("triangular")
    assert firing_strengths(kind, math.pi / 8, C) == pytest.approx((0.0, 0.75, 0.25))


def test_each_code_selects_its_shape():
    shapes = {"triangular": triangular, "gaussian": gaussian, "trapezoidal": trapezoidal}
    assert set(shapes) == set(MEMBERSHIP_KINDS)
    for name, shape in shapes.items():
        for v in (-2.0, -0.7, 0.0, 0.3, 1.2):
            assert firing_strengths(membership_code(name), v, C) == normalised(shape(v, C))
    assert firing_strengths(membership_code("trapezoidal"), 0.0, C) != firing_strengths(
        membership_code("gaussian"), 0.0, C
    )


def test_unknown_membership_names_the_parameter():
    with pytest.raises(ValueError, match="'membership'"):
        membership_code("cubic")
