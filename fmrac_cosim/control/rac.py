"""The robust adaptive controller (52)–(53) in the Slotine–Li convention (docs/controllers.md).

``ẽ = q - q_d``, ``dq_r = dq_d - Λ ẽ``, ``ddq_r = ddq_d - Λ ẽ̇``, ``S = ẽ̇ + Λ ẽ``;
``u = Y θ̂ + F_v(dq) - K_d S - d0 ∘ sat(S/δ)`` and ``θ̂ ← θ̂ + h (-Γ Yᵀ S - σ Γ θ̂)`` with
Ioannou's switching σ; ``θ = (m1, m2)``, the reference model gives ``q_d, dq_d, ddq_d``.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from .params import PlantKnowns, RacParams

RAC_OUTPUTS = ("tau1", "tau2", "S1", "S2", "m1_hat", "m2_hat")

Regressor = tuple[float, float, float, float]  # (Y11, Y12, Y21, Y22), columns (m1, m2)


def regressor(
    q: Sequence[float],
    dq: Sequence[float],
    dq_r: Sequence[float],
    ddq_r: Sequence[float],
    plant: PlantKnowns,
) -> Regressor:
    """``Y`` with ``Y θ = D(q; θ) ddq_r + C(q, dq; θ) dq_r + G(q; θ)`` for the arm (49)."""
    l2, gl = plant.l**2, plant.g * plant.l
    c1, c2, s2 = math.cos(q[0]), math.cos(q[1]), math.sin(q[1])
    c12 = math.cos(q[0] + q[1])
    y11 = l2 / 3.0 * ddq_r[0] + gl * c1 / 2.0
    y12 = (
        (4.0 / 3.0 + c2) * l2 * ddq_r[0]
        + (1.0 / 3.0 + c2 / 2.0) * l2 * ddq_r[1]
        - l2 * s2 * (dq[1] * dq_r[0] + dq[1] * dq_r[1] / 2.0)
        + gl * (c1 + c12 / 2.0)
    )
    y22 = (
        (1.0 / 3.0 + c2 / 2.0) * l2 * ddq_r[0]
        + l2 / 3.0 * ddq_r[1]
        + l2 * s2 * dq[0] * dq_r[0] / 2.0
        + gl * c12 / 2.0
    )
    return (y11, y12, 0.0, y22)


def switching_sigma(theta_norm: float, sigma0: float, m0: float) -> float:
    """Ioannou's switching σ: 0 below ``M0``, linear up to ``σ0`` at ``2 M0``, then ``σ0``."""
    if theta_norm < m0:
        return 0.0
    if theta_norm < 2.0 * m0:
        return sigma0 * (theta_norm / m0 - 1.0)
    return sigma0


def _sat(v: float) -> float:
    return min(max(v, -1.0), 1.0)


class Rac:
    """The RAC; its state is ``theta = [m1_hat, m2_hat]``, ``θ̂(0) = params.theta0``."""

    def __init__(self, params: RacParams | None = None) -> None:
        self.params = params or RacParams()
        self.theta = np.array(self.params.theta0, dtype=float)
        self._y: Regressor = (0.0, 0.0, 0.0, 0.0)
        self._s = (0.0, 0.0)
        self._out = np.zeros(len(RAC_OUTPUTS))

    def reset(self) -> None:
        """``θ̂ = θ0``."""
        self.theta[:] = self.params.theta0

    def control(self, x: Sequence[float], xm: Sequence[float], ddqm: Sequence[float]) -> np.ndarray:
        """``u_k`` and internals in :data:`RAC_OUTPUTS` order (``m_hat``: the θ̂ used).

        ``x = [q1, dq1, q2, dq2]``, ``xm = [qm1, dqm1, qm2, dqm2]`` (``q_d, dq_d``),
        ``ddqm = [ddqm1, ddqm2]`` (``ddq_d``). The returned array is reused by the next call.
        """
        p = self.params
        q1, dq1, q2, dq2 = np.asarray(x, dtype=float).tolist()
        qd1, dqd1, qd2, dqd2 = np.asarray(xm, dtype=float).tolist()
        ddqd1, ddqd2 = np.asarray(ddqm, dtype=float).tolist()
        lam1, lam2 = p.lam
        e1, e2 = q1 - qd1, q2 - qd2
        de1, de2 = dq1 - dqd1, dq2 - dqd2
        dqr = (dqd1 - lam1 * e1, dqd2 - lam2 * e2)
        ddqr = (ddqd1 - lam1 * de1, ddqd2 - lam2 * de2)
        s1, s2 = dq1 - dqr[0], dq2 - dqr[1]
        y = regressor((q1, q2), (dq1, dq2), dqr, ddqr, p.plant)
        m1, m2 = self.theta.tolist()
        tau1 = (
            y[0] * m1 + y[1] * m2 + p.plant.kv1 * dq1 - p.kd[0] * s1
            - p.d0[0] * _sat(s1 / p.delta[0])
        )  # fmt: skip
        tau2 = (
            y[2] * m1 + y[3] * m2 + p.plant.kv2 * dq2 - p.kd[1] * s2
            - p.d0[1] * _sat(s2 / p.delta[1])
        )  # fmt: skip
        self._y, self._s = y, (s1, s2)
        self._out[:] = (tau1, tau2, s1, s2, m1, m2)
        return self._out

    def update(self, h: float) -> None:
        """``θ̂ ← θ̂ + h (-Γ Yᵀ S - σ Γ θ̂)`` with the last sample's ``Y``, ``S`` and ``θ̂``."""
        p = self.params
        y11, y12, y21, y22 = self._y
        s1, s2 = self._s
        m1, m2 = self.theta.tolist()
        sigma = switching_sigma(math.hypot(m1, m2), p.sigma0, p.M0)
        g1, g2 = p.gamma
        self.theta[0] = m1 + h * (-g1 * (y11 * s1 + y21 * s2) - sigma * g1 * m1)
        self.theta[1] = m2 + h * (-g2 * (y12 * s1 + y22 * s2) - sigma * g2 * m2)

    def step(
        self, x: Sequence[float], xm: Sequence[float], ddqm: Sequence[float], h: float
    ) -> np.ndarray:
        """:meth:`control` then :meth:`update`; returns a copy of the outputs."""
        out = self.control(x, xm, ddqm).copy()
        self.update(h)
        return out
