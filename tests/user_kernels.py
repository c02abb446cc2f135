"""Example kernel slaves (fmrac_cosim.slaves.kernel), loaded by ``type: user_kernels:Name``.

``RobotPD``: a joint-space PD controller for the two-link robot; ``LowPass``: a first-order
low-pass filter with one state, discretised exactly for inputs held over each step (ZOH) or
by explicit Euler; ``Failing``: returns status 3 from ``fail_at`` on (for the error path).
"""

from __future__ import annotations

import math

from numba import cfunc

from fmrac_cosim.slaves.kernel import KERNEL_SIGNATURE, KernelSlave


@cfunc(KERNEL_SIGNATURE, cache=True)
def robot_pd_kernel(t, dt, u, y, s, p):  # noqa: ANN001, ANN201, ARG001
    # u: q1, dq1, q2, dq2, qm1, qm2   y: tau1, tau2   p: kp, kd
    kp, kd = p[0], p[1]
    y[0] = kp * (u[4] - u[0]) - kd * u[1]
    y[1] = kp * (u[5] - u[2]) - kd * u[3]
    return 0


class RobotPD(KernelSlave):
    """tau_i = kp (qm_i - q_i) - kd dq_i, for both joints (references default to 0)."""

    INPUTS = {"q1": 0.0, "dq1": 0.0, "q2": 0.0, "dq2": 0.0, "qm1": 0.0, "qm2": 0.0}
    OUTPUTS = {"tau1": 0.0, "tau2": 0.0}
    PARAMETERS = {"kp": 100.0, "kd": 20.0}
    KERNEL = robot_pd_kernel


@cfunc(KERNEL_SIGNATURE, cache=True)
def low_pass_kernel(t, dt, u, y, s, p):  # noqa: ANN001, ANN201, ARG001
    # u: u   y: y   s: x   p: tau, exact
    tau = p[0]
    if not tau > 0.0:
        return 1  # tau must be positive
    if p[1] != 0.0:  # exact for u held over [t, t + dt)
        s[0] = u[0] + (s[0] - u[0]) * math.exp(-dt / tau)
    else:  # explicit Euler
        s[0] = s[0] + dt * (u[0] - s[0]) / tau
    y[0] = s[0]  # the value at t + dt, held over the step
    return 0


class LowPass(KernelSlave):
    """tau x' = u - x, y = x; the output of a step is x at its end (like an FMU's output).

    ``exact`` = 1: x(t + dt) = u + (x(t) - u) exp(-dt / tau), exact for u held over the step;
    ``exact`` = 0: explicit Euler. Fails with status 1 unless tau > 0.
    """

    INPUTS = {"u": 0.0}
    OUTPUTS = {"y": 0.0}
    STATES = {"x": 0.0}
    PARAMETERS = {"tau": 0.5, "exact": 1}
    KERNEL = low_pass_kernel

    def initialize(self, t0: float) -> None:
        self.y[0] = self.s[0]  # the output at t0 is the initial state


@cfunc(KERNEL_SIGNATURE, cache=True)
def failing_kernel(t, dt, u, y, s, p):  # noqa: ANN001, ANN201, ARG001
    y[0] = t
    return 3 if t >= p[0] else 0


class Failing(KernelSlave):
    OUTPUTS = {"y": 0.0}
    PARAMETERS = {"fail_at": 0.5}
    KERNEL = failing_kernel
