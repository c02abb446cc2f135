"""numba kernels of the built-in Python slaves: reference models, FMRAC and RAC.

Each mirrors its numpy original in :mod:`fmrac_cosim.control` operation for operation (same
formulas, same order), so the two agree to rounding; docs/controllers.md is the spec.
Parameters come as flat float64 vectors built by :mod:`fmrac_cosim.fast.plan`.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

# reference-model parameter vector
R_A0, R_A1, R_B, R_SUBSTEPS, R_SIGNAL, R_AMP1, R_AMP2, R_STEP_TIME = range(8)
SIGNAL_TRACKING, SIGNAL_STEP = 0.0, 1.0
# FMRAC parameter vector
(F_GP, F_GI, F_DELTA, F_P, F_B, F_C, F_D, F_BETA) = (0, 2, 4, 6, 10, 12, 14, 16)
F_SPAN, F_DZ, F_COUPLING, F_SIZE = 18, 19, 21, 22
# RAC parameter vector
(C_LAM, C_KD, C_GAMMA, C_D0, C_DELTA) = (0, 2, 4, 6, 8)
C_SIGMA0, C_M0, C_L, C_G, C_KV1, C_KV2, C_SIZE = 10, 11, 12, 13, 14, 15, 16
FMRAC_AUX = 46  # fmrac_step's aux: the samples (12), uf and g (4), the sums' terms (30)


@njit(cache=True)
def signal(rp: np.ndarray, t: float, r: np.ndarray) -> None:
    """``r(t)`` into ``r`` (2): the paper's tracking inputs or a step."""
    if rp[R_SIGNAL] == SIGNAL_STEP:
        on = 1.0 if t >= rp[R_STEP_TIME] else 0.0
        r[0] = rp[R_AMP1] * on
        r[1] = rp[R_AMP2] * on
        return
    r[0] = math.pi * (math.sin(t / 2) + 0.1 * math.sin(2 * t))
    r[1] = math.pi * (0.5 * math.sin(t) + 0.1 * math.sin(3 * t))


@njit(cache=True)
def reference_outputs(rp: np.ndarray, xm: np.ndarray, r: np.ndarray, y: np.ndarray) -> None:
    """Outputs ``qm1 dqm1 qm2 dqm2 r1 r2 ddqm1 ddqm2`` into ``y`` (8)."""
    a0, a1, b = rp[R_A0], rp[R_A1], rp[R_B]
    y[0:4] = xm
    y[4] = r[0]
    y[5] = r[1]
    y[6] = -a0 * xm[0] - a1 * xm[1] + b * r[0]
    y[7] = -a0 * xm[2] - a1 * xm[3] + b * r[1]


@njit(cache=True)
def _reference_substep(rp, q, dq, hs, r0, rh, r1):  # noqa: ANN001, ANN202
    """One RK4 substep of one link's ``(q, dq)``; ``r`` at its start, middle and end."""
    a0, a1, b = rp[R_A0], rp[R_A1], rp[R_B]
    half = 0.5 * hs
    k1q, k1v = dq, -a0 * q - a1 * dq + b * r0
    q2, v2 = q + half * k1q, dq + half * k1v
    k2q, k2v = v2, -a0 * q2 - a1 * v2 + b * rh
    q3, v3 = q + half * k2q, dq + half * k2v
    k3q, k3v = v3, -a0 * q3 - a1 * v3 + b * rh
    q4, v4 = q + hs * k3q, dq + hs * k3v
    k4q, k4v = v4, -a0 * q4 - a1 * v4 + b * r1
    q = q + hs / 6.0 * (k1q + 2.0 * k2q + 2.0 * k3q + k4q)
    dq = dq + hs / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v)
    return q, dq


@njit(cache=True)
def reference_advance(rp: np.ndarray, xm: np.ndarray, t: float, h: float, r: np.ndarray) -> None:
    """RK4 with substeps from ``t`` to ``t + h``, ``r`` at the stage times; ``r`` <- r(t + h).

    ``r`` is evaluated once at each of the ``2 substeps + 1`` times, in time order, and the
    links advance substep by substep (each link's operations are those of the numpy model)."""
    n = int(rp[R_SUBSTEPS])
    n2 = 2 * n
    hs = h / n
    q0, dq0, q1, dq1 = xm[0], xm[1], xm[2], xm[3]
    signal(rp, t + h * (0 / n2), r)
    start0, start1 = r[0], r[1]
    for j in range(n):
        signal(rp, t + h * ((2 * j + 1) / n2), r)
        mid0, mid1 = r[0], r[1]
        signal(rp, t + h * ((2 * j + 2) / n2), r)
        q0, dq0 = _reference_substep(rp, q0, dq0, hs, start0, mid0, r[0])
        q1, dq1 = _reference_substep(rp, q1, dq1, hs, start1, mid1, r[1])
        start0, start1 = r[0], r[1]
    xm[0], xm[1], xm[2], xm[3] = q0, dq0, q1, dq1


@njit(cache=True)
def einsum_sum15(p: np.ndarray) -> float:
    """Σ p (15 terms) in the order of numpy's einsum ``"ijk,ijk->i"`` on (2, 3, 5) arrays.

    numpy reduces a contiguous row with two SIMD lanes (SSE2, multiply then add): a 4x
    unrolled pass over the first 8 terms, then pairs, then lane 0 + lane 1 (checked
    against ``np.einsum`` in tests/test_fast_path.py).
    """
    lane0 = p[0] + (p[2] + (p[4] + (p[6] + 0.0)))
    lane1 = p[1] + (p[3] + (p[5] + (p[7] + 0.0)))
    for m in range(8, 15, 2):
        lane0 = p[m] + lane0
        if m + 1 < 15:
            lane1 = p[m + 1] + lane1
    return lane0 + lane1


@njit(cache=True)
def _fmrac_link(fp, phi, xz, i, x, xm, r, aux) -> None:  # noqa: ANN001
    """Link i's sample: aux[i] = s, aux[2+i] = E, aux[4+i] = ξ·ξ, aux[6+i] = ξφz, aux[8+i] = ‖Θ‖,
    aux[10+i] = outside the dead zone; aux[16:46] is scratch for the two 15-term sums."""
    p00, p01, p10, p11 = fp[F_P], fp[F_P + 1], fp[F_P + 2], fp[F_P + 3]
    e0, e1 = xm[2 * i] - x[2 * i], xm[2 * i + 1] - x[2 * i + 1]
    s = p10 * e0 + p11 * e1
    aux[i] = s
    aux[2 + i] = e0 * (p00 * e0 + p01 * e1) + e1 * (p10 * e0 + p11 * e1)
    aux[10 + i] = 1.0 if math.hypot(e0, e1) > fp[F_DZ + i] else 0.0
    v, c = x[2 * i], fp[F_SPAN]
    mu0 = min(max(-v / c, 0.0), 1.0)
    mu1 = max(0.0, 1.0 - abs(v) / c)
    mu2 = min(max(v / c, 0.0), 1.0)
    total = mu0 + mu1 + mu2
    xi = (mu0 / total, mu1 / total, mu2 / total)
    gain = fp[F_GP + i] * s
    p_xz, p_th = aux[16:31], aux[31:46]
    for j in range(3):
        for k in range(5):
            zk = x[k] if k < 4 else r[i]
            v_xz = xi[j] * zk
            xz[15 * i + 5 * j + k] = v_xz
            th = v_xz * gain + phi[15 * i + 5 * j + k]
            p_xz[5 * j + k] = v_xz * phi[15 * i + 5 * j + k]
            p_th[5 * j + k] = th * th
    aux[4 + i] = xi[0] * xi[0] + xi[1] * xi[1] + xi[2] * xi[2]
    aux[6 + i] = einsum_sum15(p_xz)
    aux[8 + i] = math.sqrt(einsum_sum15(p_th))


@njit(cache=True)
def fmrac_step(fp, phi, xz, aux, x, xm, r, h, out) -> None:  # noqa: ANN001
    """u_k and the 12 FMRAC outputs into ``out`` from the sample; then φ advanced by ``h``.

    ``phi`` and ``xz`` are (2, 3, 5) arrays flattened (C order); ``aux`` (``FMRAC_AUX``) holds
    the per-link samples and the step's scratch, so the step allocates nothing."""
    for i in range(2):
        _fmrac_link(fp, phi, xz, i, x, xm, r, aux)
    x_x = x[0] * x[0] + x[1] * x[1] + x[2] * x[2] + x[3] * x[3]
    uf, g = aux[12:14], aux[14:16]
    for i in range(2):
        uf[i] = fp[F_GP + i] * aux[i] * aux[4 + i] * (x_x + r[i] * r[i]) + aux[6 + i]
        b_ii = fp[F_B + i]
        g[i] = fp[F_BETA + i] * abs(x[3]) / (2.0 * b_ii**2) * aux[2 + i]
    b11, b22, c12, c21 = fp[F_B], fp[F_B + 1], fp[F_C], fp[F_C + 1]
    d1, d2 = fp[F_D], fp[F_D + 1]
    ks0, ks1 = 0.0, 0.0
    if fp[F_COUPLING] != 0.0:
        v1 = c12 * (abs(uf[1]) + g[1]) + b11 * d1 + b11 * g[0]
        v2 = c21 * (abs(uf[0]) + g[0]) + b22 * d2 + b22 * g[1]
        det = b11 * b22 - c12 * c21
        ks0, ks1 = (b22 * v1 + c12 * v2) / det, (c21 * v1 + b11 * v2) / det
    u1_bound = abs(uf[0]) + ks0 + g[0]
    u2_bound = abs(uf[1]) + ks1 + g[1]
    gains = ((1.0 / b11) * c12 * u2_bound + d1, (1.0 / b22) * c21 * u1_bound + d2)
    for i in range(2):
        s, delta = aux[i], fp[F_DELTA + i]
        us = gains[i] * (1.0 + delta / delta) * s / (abs(s) + delta) + g[i]
        out[i] = uf[i] + us
        out[2 + i], out[4 + i], out[6 + i], out[10 + i] = uf[i], us, s, aux[8 + i]
    out[8], out[9] = ks0, ks1
    for i in range(2):
        if aux[10 + i] != 0.0:
            a = h * fp[F_GI + i] * aux[i]
            for j in range(3):
                for k in range(5):
                    phi[15 * i + 5 * j + k] += a * xz[15 * i + 5 * j + k]


@njit(cache=True)
def _sat(v: float) -> float:
    return min(max(v, -1.0), 1.0)


@njit(cache=True)
def rac_step(cp, theta, x, xm, ddqm, h, out) -> None:  # noqa: ANN001
    """u_k and the 6 RAC outputs into ``out`` (``xm``, ``ddqm``: the reference); θ̂ advanced."""
    q1, dq1, q2, dq2 = x[0], x[1], x[2], x[3]
    lam1, lam2 = cp[C_LAM], cp[C_LAM + 1]
    e1, e2 = q1 - xm[0], q2 - xm[2]
    de1, de2 = dq1 - xm[1], dq2 - xm[3]
    dqr0, dqr1 = xm[1] - lam1 * e1, xm[3] - lam2 * e2
    ddqr0, ddqr1 = ddqm[0] - lam1 * de1, ddqm[1] - lam2 * de2
    s1, s2 = dq1 - dqr0, dq2 - dqr1
    l2, gl = cp[C_L] ** 2, cp[C_G] * cp[C_L]
    c1, c2, s2n = math.cos(q1), math.cos(q2), math.sin(q2)
    c12 = math.cos(q1 + q2)
    y11 = l2 / 3.0 * ddqr0 + gl * c1 / 2.0
    y12 = (
        (4.0 / 3.0 + c2) * l2 * ddqr0
        + (1.0 / 3.0 + c2 / 2.0) * l2 * ddqr1
        - l2 * s2n * (dq2 * dqr0 + dq2 * dqr1 / 2.0)
        + gl * (c1 + c12 / 2.0)
    )
    y22 = (
        (1.0 / 3.0 + c2 / 2.0) * l2 * ddqr0
        + l2 / 3.0 * ddqr1
        + l2 * s2n * dq1 * dqr0 / 2.0
        + gl * c12 / 2.0
    )
    m1, m2 = theta[0], theta[1]
    kd, d0, dl = cp[C_KD : C_KD + 2], cp[C_D0 : C_D0 + 2], cp[C_DELTA : C_DELTA + 2]
    out[0] = y11 * m1 + y12 * m2 + cp[C_KV1] * dq1 - kd[0] * s1 - d0[0] * _sat(s1 / dl[0])
    out[1] = 0.0 * m1 + y22 * m2 + cp[C_KV2] * dq2 - kd[1] * s2 - d0[1] * _sat(s2 / dl[1])
    out[2], out[3], out[4], out[5] = s1, s2, m1, m2
    norm, sigma0, m0 = math.hypot(m1, m2), cp[C_SIGMA0], cp[C_M0]
    sigma = 0.0 if norm < m0 else (sigma0 * (norm / m0 - 1.0) if norm < 2.0 * m0 else sigma0)
    g1, g2 = cp[C_GAMMA], cp[C_GAMMA + 1]
    theta[0] = m1 + h * (-g1 * (y11 * s1 + 0.0 * s2) - sigma * g1 * m1)
    theta[1] = m2 + h * (-g2 * (y12 * s1 + y22 * s2) - sigma * g2 * m2)


@njit(cache=True)
def pd_step(pp, u, y) -> None:  # noqa: ANN001
    """``PDController.step``: ``pp = (kp1, kp2, kd1, kd2)``, ``u = q1, dq1, q2, dq2, qd1,
    dqd1, qd2, dqd2``."""
    y[0] = pp[0] * (u[4] - u[0]) + pp[2] * (u[5] - u[1])
    y[1] = pp[1] * (u[6] - u[2]) + pp[3] * (u[7] - u[3])


@njit(cache=True)
def signal_source_value(sp, t: float) -> float:  # noqa: ANN001
    """``SignalSource.value``: ``sp = (kind: 0 constant, 1 step, 2 sine, amplitude,
    frequency, offset, step_time)``."""
    kind, amplitude, frequency, offset, step_time = sp[0], sp[1], sp[2], sp[3], sp[4]
    if kind == 0.0:
        shape = amplitude
    elif kind == 1.0:
        shape = amplitude if t >= step_time else 0.0
    else:
        shape = amplitude * math.sin(frequency * t)
    return offset + shape
