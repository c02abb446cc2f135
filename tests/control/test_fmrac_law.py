"""The FMRAC at one or two samples, against values worked out by hand (docs/controllers.md).

P = [[155/16, 15/32], [15/32, 95/256]], so s_i = 15/32 e_i[0] + 95/256 e_i[1]; the bounds are
b_11 = 1.7, b_22 = 2, b̄_12 = b̄_21 = 1.3, d̄ = (1.36, 2.46); det of (34) = 1.7*2 - 1.3^2 = 1.71.
The compiled law is called from Python on its arrays: φ (2, 3, 5) and a parameter record.
"""

import math

import numpy as np
import pytest

from fmrac_cosim.control.fmrac import (
    FMRAC_OUTPUTS,
    adapt_link,
    coupling_bounds,
    fmrac_control,
    fmrac_record,
    fmrac_step,
)
from fmrac_cosim.control.membership import TRAPEZOIDAL
from fmrac_cosim.control.params import FmracParams

PI = math.pi


def record(params=None):
    return fmrac_record(params or FmracParams())[0]


def control(x, xm, r, params=None, phi=None):
    """The outputs at one sample, by name (φ = 0 unless given; φ is not changed)."""
    y = np.zeros(len(FMRAC_OUTPUTS))
    phi = np.zeros((2, 3, 5)) if phi is None else phi
    fmrac_control(record(params), phi, np.array(x), np.array(xm), np.array(r), y)
    return dict(zip(FMRAC_OUTPUTS, y.tolist()))


def step(x, xm, r, phi, params=None, h=0.01):
    y = np.zeros(len(FMRAC_OUTPUTS))
    fmrac_step(record(params), phi, np.array(x), np.array(xm), np.array(r), y, h)
    return y


def test_coupling_bound_solves_the_2x2_system_by_hand():
    # uf = g = 0: v = (1.7*1.36, 2*2.46) = (2.312, 4.92)
    ks = coupling_bounds(record(), (0.0, 0.0), (0.0, 0.0))
    assert ks == pytest.approx((11.02 / 1.71, 11.3696 / 1.71), rel=1e-14)
    # uf = (1, -2), g = (0.5, 0.25): v1 = 1.3*2.25 + 2.312 + 0.85 = 6.087,
    # v2 = 1.3*1.5 + 4.92 + 0.5 = 7.37; ks1 = (2 v1 + 1.3 v2)/1.71, ks2 = (1.3 v1 + 1.7 v2)/1.71
    ks = coupling_bounds(record(), (1.0, -2.0), (0.5, 0.25))
    assert ks == pytest.approx((21.755 / 1.71, 20.4421 / 1.71), rel=1e-14)
    assert 1.7 * ks[0] - 1.3 * ks[1] == pytest.approx(6.087, rel=1e-14)
    assert -1.3 * ks[0] + 2.0 * ks[1] == pytest.approx(7.37, rel=1e-14)


# Case A: q1 = π/4 (ξ1 = (0, 1/2, 1/2)), q2 = 0 (ξ2 = (0, 1, 0)), x4 = 0 (g = 0),
# e1 = (0.2, 0.1), e2 = 0, r = (1, 0), preset A (γ1 = 7).
X_A, XM_A, R_A = [PI / 4, 0.0, 0.0, 0.0], [PI / 4 + 0.2, 0.1, 0.0, 0.0], [1.0, 0.0]
S1_A = 15 / 32 * 0.2 + 95 / 256 * 0.1  # = 0.130859375
ZZ_A = PI**2 / 16 + 1.0  # z1·z1


def test_first_sample_case_a():
    out = control(X_A, XM_A, R_A)
    uf1 = 7 * S1_A * 0.5 * ZZ_A  # φ = 0: γP s (ξ·ξ)(z·z)
    v1, v2 = 1.7 * 1.36, 1.3 * uf1 + 2 * 2.46
    ks1, ks2 = (2 * v1 + 1.3 * v2) / 1.71, (1.3 * v1 + 1.7 * v2) / 1.71
    us1 = (1.3 / 1.7 * ks2 + 1.36) * 2 * S1_A / (S1_A + 0.1)  # U2 = 0 + ks2 + 0
    expected = {
        "tau1": uf1 + us1, "tau2": 0.0, "uf1": uf1, "uf2": 0.0, "us1": us1, "us2": 0.0,
        "s1": S1_A, "s2": 0.0, "ks1": ks1, "ks2": ks2,
        "theta1_norm": 7 * S1_A * math.sqrt(0.5) * math.sqrt(ZZ_A), "theta2_norm": 0.0,
    }  # fmt: skip
    assert out == pytest.approx(expected, rel=1e-13, abs=1e-13)


def test_pi_update_then_second_sample_case_a():
    phi = np.zeros((2, 3, 5))
    step(X_A, XM_A, R_A, phi)
    z1 = np.array([PI / 4, 0.0, 0.0, 0.0, 1.0])
    row = 0.01 * 7 * S1_A * 0.5 * z1  # h γI s ξ_k z for ξ_Z = ξ_P = 1/2
    assert phi[0] == pytest.approx(np.array([0 * z1, row, row]), abs=1e-15)
    assert not phi[1].any()  # s2 = 0
    out = control(X_A, XM_A, R_A, phi=phi)
    # ξφz = 2 * 0.5 * (0.035 s z·z): uf1 = (3.5 + 0.035) s z·z ; Θ1 = 7.07 s ξ zᵀ
    assert out["uf1"] == pytest.approx(3.535 * S1_A * ZZ_A, rel=1e-13)
    assert out["theta1_norm"] == pytest.approx(7.07 * S1_A * math.sqrt(0.5 * ZZ_A), rel=1e-13)


def test_step_is_control_then_adaptation():
    stepped, controlled = np.zeros((2, 3, 5)), np.zeros((2, 3, 5))
    x, xm, r = np.array(X_A), np.array(XM_A), np.array(R_A)
    y = np.zeros(len(FMRAC_OUTPUTS))
    links = fmrac_control(record(), controlled, x, xm, r, y)
    assert not controlled.any()  # the control law reads φ only
    assert step(X_A, XM_A, R_A, stepped).tolist() == y.tolist()
    for i, link in enumerate(links):
        adapt_link(record(), controlled, i, link, 0.01)
    assert np.array_equal(stepped, controlled) and stepped.any()


def test_sample_with_gain_variation_terms_case_b():
    """x4 = 0.5 (g ≠ 0), errors on both links, preset B (γP = 7), δ = 0.2."""
    x, xm, r = [0.0, 0.0, -PI / 4, 0.5], [0.1, 0.0, -PI / 4, 0.3], [0.5, -1.0]
    out = control(x, xm, r, FmracParams.from_preset("B", delta=0.2))
    s1, e1 = 15 / 32 * 0.1, 155 / 16 * 0.01  # e1 = (0.1, 0)
    s2, e2 = 95 / 256 * -0.2, 95 / 256 * 0.04  # e2 = (0, -0.2)
    uf1 = 7 * s1 * 1.0 * (PI**2 / 16 + 0.5)  # ξ1 = (0, 1, 0), z1 = (0, 0, -π/4, .5, .5)
    uf2 = 7 * s2 * 0.5 * (PI**2 / 16 + 1.25)  # ξ2 = (1/2, 1/2, 0), z2 = (.., -1)
    g1, g2 = 0.8 * 0.5 / (2 * 1.7**2) * e1, 6.5 * 0.5 / (2 * 2.0**2) * e2
    v1 = 1.3 * (abs(uf2) + g2) + 1.7 * 1.36 + 1.7 * g1
    v2 = 1.3 * (abs(uf1) + g1) + 2 * 2.46 + 2 * g2
    ks1, ks2 = (2 * v1 + 1.3 * v2) / 1.71, (1.3 * v1 + 1.7 * v2) / 1.71
    u1_bound, u2_bound = abs(uf1) + ks1 + g1, abs(uf2) + ks2 + g2
    us1 = (1.3 / 1.7 * u2_bound + 1.36) * 2 * s1 / (abs(s1) + 0.2) + g1
    us2 = (1.3 / 2.0 * u1_bound + 2.46) * 2 * s2 / (abs(s2) + 0.2) + g2
    expected = {"uf1": uf1, "uf2": uf2, "s1": s1, "s2": s2, "ks1": ks1, "ks2": ks2,
                "us1": us1, "us2": us2, "tau1": uf1 + us1, "tau2": uf2 + us2}  # fmt: skip
    assert {k: out[k] for k in expected} == pytest.approx(expected, rel=1e-13)


def test_trapezoidal_memberships_reach_the_law():
    """q1 = π/4 = c/2 with core c/4: ξ1 = (0, 2/3, 1/3), ξ·ξ = 5/9 (triangular: 1/2)."""
    params = FmracParams(membership="trapezoidal")
    assert record(params)["membership"] == TRAPEZOIDAL
    out = control(X_A, XM_A, R_A, params)
    assert out["uf1"] == pytest.approx(7 * S1_A * 5 / 9 * ZZ_A, rel=1e-13)


def test_without_coupling_bound_ks_is_zero():
    out = control(X_A, XM_A, R_A, FmracParams(coupling_bound=False))
    assert (out["ks1"], out["ks2"]) == (0.0, 0.0)
    assert out["us1"] == pytest.approx(1.36 * 2 * S1_A / (S1_A + 0.1), rel=1e-14)


def test_dead_zone_freezes_phi_inside_and_not_outside():
    inside = np.zeros((2, 3, 5))  # ‖e1‖ = √0.05 ≈ 0.224 <= 0.5
    step(X_A, XM_A, R_A, inside, FmracParams(dead_zone=0.5))
    assert not inside.any()
    outside = np.zeros((2, 3, 5))
    step(X_A, XM_A, R_A, outside, FmracParams(dead_zone=0.2))
    assert outside[0, 1, 0] == pytest.approx(0.035 * S1_A * PI / 4, rel=1e-14)


def test_new_params_act_on_the_kept_phi():
    phi = np.zeros((2, 3, 5))
    step(X_A, XM_A, R_A, phi)
    out = control(X_A, XM_A, R_A, FmracParams(gamma_p=(1.0, 1.0)), phi=phi)
    assert out["uf1"] == pytest.approx((0.5 + 0.035) * S1_A * ZZ_A, rel=1e-13)
