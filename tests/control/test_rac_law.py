"""The RAC (52)–(53) at one sample, against hand values (docs/controllers.md).

The compiled law is called from Python on its arrays: θ̂ and a parameter record.
"""

import math

import numpy as np
import pytest

from fmrac_cosim.control.params import PlantKnowns, RacParams
from fmrac_cosim.control.rac import (
    RAC_OUTPUTS,
    rac_control,
    rac_record,
    rac_step,
    regressor,
    switching_sigma,
)

G = 9.41


def record(params=None):
    return rac_record(params or RacParams())[0]


def control(x, xm, ddqm, theta=(0.8, 1.2)):
    """The outputs at one sample (θ̂ is not changed)."""
    y = np.zeros(len(RAC_OUTPUTS))
    rac_control(record(), np.array(theta), np.array(x), np.array(xm), np.array(ddqm), y)
    return y


def step(x, xm, ddqm, theta, params=None, h=0.01):
    y = np.zeros(len(RAC_OUTPUTS))
    rac_step(record(params), theta, np.array(x), np.array(xm), np.array(ddqm), y, h)
    return y


def test_one_step_by_hand_at_rest():
    """q = dq = 0, q_d = (0.1, 0): ẽ = (-0.1, 0), dq_r = (2, 0), ddq_r = 0, S = (-2, 0).

    At q = 0: Y11 = g/2, Y12 = 3g/2, Y21 = 0, Y22 = g/2 (no C terms: sin q2 = 0).
    """
    theta = np.array([0.8, 1.2])
    out = step([0.0, 0.0, 0.0, 0.0], [0.1, 0.0, 0.0, 0.0], [0.0, 0.0], theta)
    tau1 = G / 2 * 0.8 + 1.5 * G * 1.2 - 2 * (-2.0) - 0.2 * (-1.0)  # = 24.902
    tau2 = G / 2 * 1.2  # = 5.646, sat(0) = 0
    assert out.tolist() == pytest.approx([tau1, tau2, -2.0, 0.0, 0.8, 1.2], rel=1e-14)
    assert tau1 == pytest.approx(24.902)
    # then ‖θ̂‖ = 1.44 < M0: σ = 0; θ̂ -= h Γ Yᵀ S
    assert theta.tolist() == pytest.approx(
        [0.8 - 0.01 * 0.05 * (G / 2 * -2.0), 1.2 - 0.01 * 0.05 * (1.5 * G * -2.0)], rel=1e-14
    )


def test_boundary_layer_is_linear_inside():
    """q_d1 = 0.001: S1 = -0.02, sat(S1/0.1) = -0.2, so the d0 term adds 0.2*0.2 = 0.04."""
    out = control([0.0] * 4, [0.001, 0.0, 0.0, 0.0], [0.0, 0.0])
    assert out[2] == pytest.approx(-0.02, rel=1e-14)
    expected = G / 2 * 0.8 + 1.5 * G * 1.2 - 2 * (-0.02) + 0.04
    assert out[0] == pytest.approx(expected, rel=1e-14)


def test_slotine_li_sliding_variable_and_velocity_terms():
    """ẽ = (0.1, -0.2), ẽ̇ = (0.3, 0.4): S = ẽ̇ + Λẽ = (0.3 + 2, 0.4 - 3)."""
    x = [0.6, 0.8, 0.3, 0.9]
    xm = [0.5, 0.5, 0.5, 0.5]
    out = control(x, xm, [0.0, 0.0])
    assert out[2:4].tolist() == pytest.approx([2.3, -2.6], rel=1e-14)


def _d_c_g(q, dq, m1, m2, l=1.0, g=G):  # noqa: E741
    """The printed D, C (matrix) and G of (49), written out independently."""
    c2, s2 = math.cos(q[1]), math.sin(q[1])
    d = np.array([
        [m1 * l**2 / 3 + 4 * m2 * l**2 / 3 + m2 * l**2 * c2, m2 * l**2 / 3 + m2 * l**2 * c2 / 2],
        [m2 * l**2 / 3 + m2 * l**2 * c2 / 2, m2 * l**2 / 3],
    ])  # fmt: skip
    c = np.array([
        [-m2 * l**2 * s2 * dq[1], -0.5 * m2 * l**2 * s2 * dq[1]],
        [0.5 * m2 * l**2 * s2 * dq[0], 0.0],
    ])  # fmt: skip
    gv = np.array([
        0.5 * m1 * g * l * math.cos(q[0]) + 0.5 * m2 * g * l * math.cos(q[0] + q[1])
        + m2 * g * l * math.cos(q[0]),
        0.5 * m2 * g * l * math.cos(q[0] + q[1]),
    ])  # fmt: skip
    return d, c, gv


@pytest.mark.parametrize("l", [1.0, 0.7])
def test_regressor_reproduces_d_c_g(l):  # noqa: E741
    q, dq, dqr, ddqr = (0.4, -1.1), (0.7, -0.3), (1.2, 0.5), (-2.0, 3.0)
    y11, y12, y21, y22 = regressor(record(RacParams(plant=PlantKnowns(l=l))), q, dq, dqr, ddqr)
    for m1, m2 in ((1.0, 0.0), (0.0, 1.0), (0.8, 4.0)):
        d, c, gv = _d_c_g(q, dq, m1, m2, l=l)
        expected = d @ np.array(ddqr) + c @ np.array(dqr) + gv
        got = [y11 * m1 + y12 * m2, y21 * m1 + y22 * m2]
        assert got == pytest.approx(expected.tolist(), rel=1e-13)


def test_c_matrix_times_dq_is_the_coriolis_vector():
    q, dq = (0.2, 0.9), (1.5, -0.4)
    _, c, _ = _d_c_g(q, dq, 1.0, 1.0)
    s2 = math.sin(0.9)
    assert (c @ np.array(dq)).tolist() == pytest.approx(
        [-s2 * (1.5 * -0.4 + 0.16 / 2), s2 * 1.5**2 / 2], rel=1e-14
    )


@pytest.mark.parametrize(
    ("norm", "sigma"), [(4.9, 0.0), (5.0, 0.0), (7.5, 0.05), (9.99, 0.0998), (10.0, 0.1), (30, 0.1)]
)
def test_switching_sigma_regimes(norm, sigma):
    assert switching_sigma(norm, 0.1, 5.0) == pytest.approx(sigma, abs=1e-12)


def test_sigma_leakage_in_the_update():
    """S = 0 (on the reference), ‖θ̂‖ = 7.5: σ = 0.05, θ̂ ← θ̂ (1 - h σ Γ)."""
    theta = np.array([4.5, 6.0])
    step([0.0] * 4, [0.0] * 4, [0.0, 0.0], theta)
    factor = 1 - 0.01 * 0.05 * 0.05
    assert theta.tolist() == pytest.approx([4.5 * factor, 6.0 * factor], rel=1e-14)


def test_viscous_friction_is_fed_forward():
    """On the reference at q = 0 with dq = dq_d = (1, -1): S = 0; Y's C terms vanish (sin 0)."""
    out = control([0.0, 1.0, 0.0, -1.0], [0.0, 1.0, 0.0, -1.0], [0.0, 0.0])
    assert out[:2].tolist() == pytest.approx(
        [G / 2 * 0.8 + 1.5 * G * 1.2 + 0.3, G / 2 * 1.2 - 0.5], rel=1e-14
    )
