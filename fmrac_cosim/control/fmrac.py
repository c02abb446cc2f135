"""The fuzzy model reference adaptive controller of Sections III–IV (docs/controllers.md).

Per link ``i``: ``e_i = x_mi - x_i``, ``s_i = b_cᵀ P e_i``, ``E_i = e_iᵀ P e_i``,
``z_i = [x1, x2, x3, x4, r_i]``, ``ξ_i`` the normalised firing strengths on ``q_i``;
PI law (37) ``Θ_i = γ_iP s_i ξ_iᵀ z_iᵀ + φ_i``, ``u_fi = ξ_i Θ_i z_i``; the coupling bound
(30)–(35) (a 2x2 solve for ``k_s``), the smoothed switching term (42) ``u_si`` and
``u_i = u_fi + u_si``. Sampled data: :meth:`Fmrac.control` at ``t_k``, then
:meth:`Fmrac.update` advances ``φ`` by one forward-Euler step with the sampled values.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from .membership import membership_function, normalised
from .params import FmracBounds, FmracParams
from .reference_model import lyapunov_p_diag

FMRAC_OUTPUTS = (
    "tau1", "tau2", "uf1", "uf2", "us1", "us2", "s1", "s2", "ks1", "ks2",
    "theta1_norm", "theta2_norm",
)  # fmt: skip


def coupling_bounds(
    uf: tuple[float, float], g: tuple[float, float], bounds: FmracBounds
) -> tuple[float, float]:
    """``k_s`` solving ``[[b_11, -b̄_12], [-b̄_21, b_22]] k_s = v`` with ``v`` of (35)."""
    b11, b22 = bounds.b_lower
    c12, c21 = bounds.b_coupling
    d1, d2 = bounds.d_bar
    v1 = c12 * (abs(uf[1]) + g[1]) + b11 * d1 + b11 * g[0]
    v2 = c21 * (abs(uf[0]) + g[0]) + b22 * d2 + b22 * g[1]
    det = b11 * b22 - c12 * c21
    return ((b22 * v1 + c12 * v2) / det, (c21 * v1 + b11 * v2) / det)


class Fmrac:
    """Two TS fuzzy controllers with PI adaptation; the state is ``phi`` (2 x 3 x 5)."""

    def __init__(self, params: FmracParams | None = None) -> None:
        self.phi = np.zeros((2, 3, 5))
        self._xi = np.zeros((2, 3))
        self._z = np.zeros((2, 5))
        self._xz = np.zeros((2, 3, 5))  # ξ_iᵀ z_iᵀ of the last sample
        self._theta = np.zeros((2, 3, 5))
        self._gain_p = np.zeros((2, 1, 1))  # γ_iP s_i of the last sample
        self._s = [0.0, 0.0]
        self._adapt = [True, True]
        self._out = np.zeros(len(FMRAC_OUTPUTS))
        self.params = params or FmracParams()

    @property
    def params(self) -> FmracParams:
        return self._params

    @params.setter
    def params(self, params: FmracParams) -> None:
        """Replace the parameters (e.g. between steps); the adaptive state ``phi`` is kept."""
        self._params = params
        self.P = lyapunov_p_diag(params.model, params.lyapunov_q)
        self._p_entries = tuple(float(v) for v in self.P.ravel())
        self._membership = membership_function(params.membership)

    def reset(self) -> None:
        """``φ_i(0) = 0``: no prior knowledge."""
        self.phi[:] = 0.0

    def control(self, x: Sequence[float], xm: Sequence[float], r: Sequence[float]) -> np.ndarray:
        """``u_k`` and the internals at a sample, in :data:`FMRAC_OUTPUTS` order.

        ``x = [q1, dq1, q2, dq2]``, ``xm = [qm1, dqm1, qm2, dqm2]``, ``r = [r1, r2]``. The
        returned array is reused by the next call: copy it to keep it.
        """
        p = self._params
        xs = np.asarray(x, dtype=float).tolist()
        xms = np.asarray(xm, dtype=float).tolist()
        rs = np.asarray(r, dtype=float).tolist()
        energy = [self._sample_link(i, xs, xms) for i in (0, 1)]
        self._z[:, :4] = xs
        self._z[:, 4] = rs
        np.multiply(self._xi[:, :, None], self._z[:, None, :], out=self._xz)
        xi_phi_z = np.einsum("ijk,ijk->i", self._xz, self.phi).tolist()
        self._gain_p[:, 0, 0] = (p.gamma_p[0] * self._s[0], p.gamma_p[1] * self._s[1])
        np.multiply(self._xz, self._gain_p, out=self._theta)
        self._theta += self.phi
        theta_norm = np.sqrt(np.einsum("ijk,ijk->i", self._theta, self._theta)).tolist()
        x_x = xs[0] * xs[0] + xs[1] * xs[1] + xs[2] * xs[2] + xs[3] * xs[3]
        uf, g = [0.0, 0.0], [0.0, 0.0]
        for i in (0, 1):
            xi = self._xi[i].tolist()
            xi_xi = xi[0] * xi[0] + xi[1] * xi[1] + xi[2] * xi[2]
            uf[i] = p.gamma_p[i] * self._s[i] * xi_xi * (x_x + rs[i] * rs[i]) + xi_phi_z[i]
            b_ii = p.bounds.b_lower[i]
            g[i] = p.bounds.beta[i] * abs(xs[3]) / (2.0 * b_ii**2) * energy[i]
        ks = (0.0, 0.0)
        if p.coupling_bound:
            ks = coupling_bounds((uf[0], uf[1]), (g[0], g[1]), p.bounds)
        us = self._switching_terms(uf, g, ks)
        self._out[:] = (
            uf[0] + us[0], uf[1] + us[1], uf[0], uf[1], us[0], us[1],
            self._s[0], self._s[1], ks[0], ks[1], theta_norm[0], theta_norm[1],
        )  # fmt: skip
        return self._out

    def _sample_link(self, i: int, x: list[float], xm: list[float]) -> float:
        """Store ``s_i``, ``ξ_i`` and the dead-zone flag of link ``i``; return ``E_i``."""
        p00, p01, p10, p11 = self._p_entries
        e0, e1 = xm[2 * i] - x[2 * i], xm[2 * i + 1] - x[2 * i + 1]
        self._s[i] = p10 * e0 + p11 * e1
        self._xi[i] = normalised(self._membership(x[2 * i], self._params.span))
        self._adapt[i] = math.hypot(e0, e1) > self._params.dead_zone[i]
        return e0 * (p00 * e0 + p01 * e1) + e1 * (p10 * e0 + p11 * e1)

    def _switching_terms(
        self, uf: list[float], g: list[float], ks: tuple[float, float]
    ) -> tuple[float, float]:
        """Smoothed switching (42) with ``σ_i = β_i = δ_i``; ``U_j = |u_fj| + k_sj + g_j``."""
        p = self._params
        b11, b22 = p.bounds.b_lower
        c12, c21 = p.bounds.b_coupling
        d1, d2 = p.bounds.d_bar
        u1_bound = abs(uf[0]) + ks[0] + g[0]
        u2_bound = abs(uf[1]) + ks[1] + g[1]
        us = []
        for s, gain, gi, delta in (
            (self._s[0], (1.0 / b11) * c12 * u2_bound + d1, g[0], p.delta[0]),
            (self._s[1], (1.0 / b22) * c21 * u1_bound + d2, g[1], p.delta[1]),
        ):
            sigma = beta = delta
            us.append(gain * (1.0 + sigma / beta) * s / (abs(s) + sigma) + gi)
        return (us[0], us[1])

    def update(self, h: float) -> None:
        """``φ_i ← φ_i + h γ_iI s_i ξ_iᵀ z_iᵀ`` with the last sample (skipped in the dead zone)."""
        for i in (0, 1):
            if self._adapt[i]:
                self.phi[i] += (h * self._params.gamma_i[i] * self._s[i]) * self._xz[i]

    def step(
        self, x: Sequence[float], xm: Sequence[float], r: Sequence[float], h: float
    ) -> np.ndarray:
        """:meth:`control` then :meth:`update`; returns a copy of the outputs."""
        out = self.control(x, xm, r).copy()
        self.update(h)
        return out
