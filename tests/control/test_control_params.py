"""Parameter dataclasses: the paper's defaults, the two gain readings, validation messages."""

import dataclasses
import math

import numpy as np
import pytest

from fmrac_cosim.control.fmrac import FMRAC_RECORD, fmrac_record
from fmrac_cosim.control.membership import GAUSSIAN
from fmrac_cosim.control.params import (
    GAIN_PRESETS,
    FmracBounds,
    FmracParams,
    PlantKnowns,
    RacParams,
    as_pair,
    make_record,
)
from fmrac_cosim.control.rac import rac_record


def test_gain_presets_are_the_two_readings():
    assert GAIN_PRESETS["A"].gamma_p == (7.0, 300.0)
    assert GAIN_PRESETS["A"].gamma_i == (7.0, 300.0)
    assert GAIN_PRESETS["B"].gamma_p == (7.0, 7.0)
    assert GAIN_PRESETS["B"].gamma_i == (300.0, 300.0)


def test_fmrac_defaults_are_the_papers():
    p = FmracParams()
    assert (p.gamma_p, p.gamma_i, p.delta) == ((7.0, 300.0), (7.0, 300.0), (0.1, 0.1))
    assert (p.membership, p.span, p.dead_zone) == ("triangular", math.pi / 2, (0.0, 0.0))
    assert p.coupling_bound is True
    b = p.bounds
    assert (b.b_lower, b.b_coupling, b.d_bar, b.beta) == (
        (1.7, 2.0), (1.3, 1.3), (1.36, 2.46), (0.8, 6.5)
    )  # fmt: skip
    assert b.coupling_determinant == pytest.approx(1.71)


def test_rac_defaults_are_the_papers():
    p = RacParams()
    assert (p.lam, p.kd, p.gamma, p.d0, p.delta) == (
        (20.0, 15.0), (2.0, 2.0), (0.05, 0.05), (0.2, 0.5), (0.1, 0.1)
    )  # fmt: skip
    assert (p.sigma0, p.M0, p.theta0) == (0.1, 5.0, (0.8, 1.2))
    assert p.plant == PlantKnowns(l=1.0, g=9.41, kv1=0.3, kv2=0.5)


def test_params_are_frozen():
    with pytest.raises(dataclasses.FrozenInstanceError):
        FmracParams().delta = (1.0, 1.0)  # type: ignore[misc]


def test_scalars_stand_for_both_links():
    assert FmracParams(delta=0.3).delta == (0.3, 0.3)
    assert RacParams(lam=[5, 6]).lam == (5.0, 6.0)
    assert as_pair("x", 2) == (2.0, 2.0)


def test_from_preset_with_overrides():
    p = FmracParams.from_preset("B", gamma_p=(1.0, 2.0))
    assert (p.gamma_p, p.gamma_i) == ((1.0, 2.0), (300.0, 300.0))


@pytest.mark.parametrize(
    ("build", "name"),
    [
        (lambda: FmracParams(delta=[1, 2, 3]), "delta"),
        (lambda: FmracParams(gamma_p=-1.0), "gamma_p"),
        (lambda: FmracParams(span="wide"), "span"),
        (lambda: FmracParams(membership="cubic"), "membership"),
        (lambda: FmracParams(coupling_bound="yes"), "coupling_bound"),
        (lambda: FmracParams(dead_zone=-0.1), "dead_zone"),
        (lambda: FmracParams(bounds=FmracBounds(b_lower=(0.75, 3.75), b_coupling=4.3)), "b_lower"),
        (lambda: FmracParams.from_preset("C"), "gains"),
        (lambda: RacParams(lam=0.0), "lambda"),
        (lambda: RacParams(theta0=[1.0]), "theta0"),
        (lambda: RacParams(M0=True), "M0"),
        (lambda: PlantKnowns(g=float("nan")), "g"),
    ],
)
def test_invalid_values_name_the_parameter(build, name):
    with pytest.raises(ValueError, match=f"'{name}'") as info:
        build()
    assert "\n" not in str(info.value)


def test_paper_bounds_without_coupling_bound_are_accepted():
    bounds = FmracBounds(b_lower=(0.75, 3.75), b_coupling=4.3)
    assert FmracParams(bounds=bounds, coupling_bound=False).bounds.coupling_determinant < 0


def test_records_hold_the_parameters_by_name():
    params = FmracParams.from_preset("B", delta=0.2, membership="gaussian", coupling_bound=False)
    r = fmrac_record(params).view(np.recarray)[0]
    assert (r.gamma_p.tolist(), r.gamma_i.tolist(), r.delta.tolist()) == (
        [7.0, 7.0], [300.0, 300.0], [0.2, 0.2]
    )  # fmt: skip
    assert np.max(np.abs(r.P - [[155 / 16, 15 / 32], [15 / 32, 95 / 256]])) < 1e-12
    assert (r.b_lower.tolist(), r.b_coupling.tolist(), r.d_bar.tolist(), r.beta.tolist()) == (
        [1.7, 2.0], [1.3, 1.3], [1.36, 2.46], [0.8, 6.5]
    )  # fmt: skip
    assert (r.membership, r.span, r.dead_zone.tolist()) == (GAUSSIAN, math.pi / 2, [0.0, 0.0])
    assert not r.coupling_bound
    rac = rac_record(RacParams(plant=PlantKnowns(kv2=0.7))).view(np.recarray)[0]
    assert (rac.lam.tolist(), rac.sigma0, rac.M0, rac.g, rac.kv.tolist()) == (
        [20.0, 15.0], 0.1, 5.0, 9.41, [0.3, 0.7]
    )  # fmt: skip


def test_make_record_rejects_unknown_fields():
    with pytest.raises(TypeError, match="'gamma'"):
        make_record(FMRAC_RECORD, gamma=(1.0, 2.0))
