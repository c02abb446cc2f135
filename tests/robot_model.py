"""The tests' own numpy model of the two-link robot (paper eq. 49), independent of the C code."""

from __future__ import annotations

import numpy as np

PAPER = dict(l=1.0, m1=1.0, m2=1.0, g=9.41, kv1=0.3, kv2=0.5, kc1=0.2, kc2=0.5)


def coulomb(dq: np.ndarray, mode: int, eps: float) -> np.ndarray:
    if mode == 0:
        return np.sign(dq)
    if mode == 1:
        return np.sin(dq)
    if mode == 2:
        return np.tanh(dq / eps)
    return np.zeros_like(dq)


def robot_rhs(
    x: np.ndarray, tau: np.ndarray, p: dict, mode: int = 2, eps: float = 0.01, fc=None
) -> np.ndarray:
    """d/dt [q1, dq1, q2, dq2] for torques ``tau`` (``fc``: frozen Coulomb torques, if given)."""
    q1, dq1, q2, dq2 = x
    l, m1, m2, g = p["l"], p["m1"], p["m2"], p["g"]
    c2, s2 = np.cos(q2), np.sin(q2)
    d11 = (m1 / 3 + 4 * m2 / 3 + m2 * c2) * l**2
    d12 = (m2 / 3 + m2 * c2 / 2) * l**2
    d22 = m2 * l**2 / 3
    cdq = np.array([-m2 * l**2 * s2 * (dq1 * dq2 + dq2**2 / 2), m2 * l**2 * s2 * dq1**2 / 2])
    grav = np.array(
        [
            (m1 / 2 + m2) * g * l * np.cos(q1) + m2 * g * l * np.cos(q1 + q2) / 2,
            m2 * g * l * np.cos(q1 + q2) / 2,
        ]
    )
    dq = np.array([dq1, dq2])
    kc = np.array([p["kc1"], p["kc2"]])
    fc = kc * coulomb(dq, mode, eps) if fc is None else fc
    fric = np.array([p["kv1"], p["kv2"]]) * dq + fc
    ddq = np.linalg.solve(np.array([[d11, d12], [d12, d22]]), np.asarray(tau) - cdq - grav - fric)
    return np.array([dq1, ddq[0], dq2, ddq[1]])
