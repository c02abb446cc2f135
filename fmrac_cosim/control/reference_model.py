"""The reference models (2) of both links and the Lyapunov matrix P of (10).

Each link ``i`` follows ``d/dt [qm_i, dqm_i] = A_m [qm_i, dqm_i] + b_m r_i(t)`` with
``A_m = [[0, 1], [-a0, -a1]]``, ``b_m = [0, b]``. :class:`ReferenceModel` integrates both over
``[t, t + h]`` by classical RK4 with ``substeps`` sub-steps, evaluating ``r(t)`` at every stage
time (the input is continuous inside the step, not held).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np
from scipy.linalg import solve_continuous_lyapunov

from .params import Pair, ReferenceModelParams

# r(times) -> array (2, len(times)) of the two links' reference inputs
SignalFunction = Callable[[np.ndarray], np.ndarray]


def companion_matrices(params: ReferenceModelParams) -> tuple[np.ndarray, np.ndarray]:
    """``(A_m, b_m)`` as arrays of shapes (2, 2) and (2,)."""
    a0, a1 = params.a_m
    return np.array([[0.0, 1.0], [-a0, -a1]]), np.array([0.0, params.b_m])


def lyapunov_p(a_m: np.ndarray, q: np.ndarray) -> np.ndarray:
    """``P`` solving ``A_mᵀ P + P A_m = -Q`` (10).

    scipy's ``solve_continuous_lyapunov(a, q)`` solves ``a X + X aᴴ = q``: pass ``a = A_mᵀ``
    and ``-Q``.
    """
    return solve_continuous_lyapunov(np.asarray(a_m, float).T, -np.asarray(q, float))


def lyapunov_p_diag(params: ReferenceModelParams, q_diag: Pair) -> np.ndarray:
    """``P`` for ``Q = diag(q_diag)`` and the reference model ``params``."""
    a_m, _ = companion_matrices(params)
    return lyapunov_p(a_m, np.diag(q_diag))


class ReferenceModel:
    """Both links' reference models; ``state = [qm1, dqm1, qm2, dqm2]``, ``x_m(0) = 0``."""

    def __init__(self, params: ReferenceModelParams | None = None, substeps: int = 10) -> None:
        self.params = params or ReferenceModelParams()
        self.substeps = substeps
        self.state = np.zeros(4)

    @property
    def substeps(self) -> int:
        """RK4 sub-steps per :meth:`advance`."""
        return self._substeps

    @substeps.setter
    def substeps(self, value: int) -> None:
        if isinstance(value, bool) or not isinstance(value, int) or value < 1:
            raise ValueError(f"parameter 'substeps': expected an integer >= 1, got {value!r}")
        self._substeps = value

    def reset(self, state: Sequence[float] = (0.0, 0.0, 0.0, 0.0)) -> None:
        """Set ``[qm1, dqm1, qm2, dqm2]``."""
        self.state[:] = state

    def acceleration(self, r: Sequence[float]) -> tuple[float, float]:
        """``ddqm_i = -a0 qm_i - a1 dqm_i + b r_i`` at the current state and input ``r``."""
        a0, a1 = self.params.a_m
        b = self.params.b_m
        qm1, dqm1, qm2, dqm2 = self.state.tolist()
        return (-a0 * qm1 - a1 * dqm1 + b * r[0], -a0 * qm2 - a1 * dqm2 + b * r[1])

    def stage_times(self, t: float, h: float) -> np.ndarray:
        """The ``2 substeps + 1`` times RK4 evaluates ``r`` at: ``t + j h / (2 substeps)``."""
        n2 = 2 * self.substeps
        return t + h * (np.arange(n2 + 1) / n2)

    def advance(self, t: float, h: float, signal: SignalFunction) -> np.ndarray:
        """Integrate from ``t`` to ``t + h``; return ``r`` at the stage times, shape (2, 2n+1)."""
        r_stages = np.asarray(signal(self.stage_times(t, h)), dtype=float)
        hs = h / self.substeps
        for link in (0, 1):
            q, dq = self.state[2 * link], self.state[2 * link + 1]
            q, dq = self._rk4_link(float(q), float(dq), r_stages[link].tolist(), hs)
            self.state[2 * link], self.state[2 * link + 1] = q, dq
        return r_stages

    def _rk4_link(self, q: float, dq: float, r: list[float], hs: float) -> tuple[float, float]:
        """RK4 sub-steps of one link; ``r[2j], r[2j+1], r[2j+2]``: start, middle, end of step j."""
        a0, a1 = self.params.a_m
        b = self.params.b_m
        half = 0.5 * hs
        for j in range(self.substeps):
            r0, rh, r1 = r[2 * j], r[2 * j + 1], r[2 * j + 2]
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
