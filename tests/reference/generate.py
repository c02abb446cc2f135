"""Independent monolithic closed-loop reference for fmrac-cosim (does NOT import fmrac_cosim).

The robot (49), the two reference models, the FMRAC and the RAC are written again here from
docs/controllers.md and simulated as one sampled-data system:

* at ``t_k = k h``: sample the plant and reference-model states and ``r(t_k)``, compute
  ``u_k``, then advance the controller's adaptive state by one forward-Euler step;
* integrate plant + reference models together over ``[t_k, t_k + h]`` with ``u_k`` held.

Two integrators, kept apart:

* ``tight`` (the reference traces): scipy ``solve_ivp`` DOP853, rtol = atol = 1e-12, per
  control period, split exactly at ``payload_time``; with ``coulomb = sign`` the velocity
  zero crossings are located with terminal events and the integration is restarted there
  (hybrid integration with a friction mode per link).
* ``rk4`` (the stability sweep only): fixed-step classical RK4, sign(dq) evaluated directly.

Usage::

    python tests/reference/generate.py            # write the traces, traces.yaml
    python tests/reference/generate.py sweep      # stability sweep over h and delta (RK4)
    python tests/reference/generate.py check      # traces vs a run at tighter tolerances
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path

import numpy as np
import yaml
from scipy.integrate import solve_ivp

HERE = Path(__file__).resolve().parent
COLUMNS = (
    "robot.q1",
    "robot.dq1",
    "robot.q2",
    "robot.dq2",
    "reference.qm1",
    "reference.dqm1",
    "reference.qm2",
    "reference.dqm2",
    "ctrl.tau1",
    "ctrl.tau2",
)
COULOMB_CODES = {"sign": 0, "sin": 1, "tanh": 2, "none": 3}
# DOP853 settings of the tight mode; "max_step" None = one attempted step per period
SOLVER: dict = {"rtol": 1e-12, "atol": 1e-12, "max_step": None}
STATS = {"events": 0}
MAX_EVENTS = 1000
DIVERGENCE_BOUND = 1e6

# Reference model (2): A_m = [[0, 1], [-16, -8]], b_m = [0, 16]; P from (10), Q = diag(15, 5).
P00, P01, P11 = 155.0 / 16.0, 15.0 / 32.0, 95.0 / 256.0

Vec = Sequence[float]


# --------------------------------------------------------------------------- plant (49)
@dataclass(frozen=True)
class Plant:
    """Two-link arm (49) with the paper's parameters and the payload time event."""

    m1: float = 1.0
    m2: float = 1.0
    l: float = 1.0  # noqa: E741 - the paper's name
    g: float = 9.41
    kv1: float = 0.3
    kv2: float = 0.5
    kc1: float = 0.2
    kc2: float = 0.5
    coulomb: str = "tanh"
    coulomb_eps: float = 0.01
    payload_mass: float = 0.0
    payload_time: float = math.inf

    def m2_at(self, t: float) -> float:
        """Link-2 mass in effect on an interval starting at ``t``."""
        return self.m2 + self.payload_mass if t >= self.payload_time else self.m2

    def friction(self, dq: float) -> float:
        """The Coulomb shape f(dq) (sign(0) = 0)."""
        if self.coulomb == "sign":
            return float((dq > 0.0) - (dq < 0.0))
        if self.coulomb == "sin":
            return math.sin(dq)
        if self.coulomb == "tanh":
            return math.tanh(dq / self.coulomb_eps)
        return 0.0


def plant_terms(p: Plant, m2: float, y: Vec, tau: Vec) -> tuple[float, ...]:
    """D11, D12, D22 and b = tau - C dq - G - F_v of (49) (everything except Coulomb)."""
    q1, dq1, q2, dq2 = y[0], y[1], y[2], y[3]
    l2 = p.l * p.l
    c2, s2 = math.cos(q2), math.sin(q2)
    d11 = (p.m1 / 3.0 + 4.0 * m2 / 3.0 + m2 * c2) * l2
    d12 = (m2 / 3.0 + m2 * c2 / 2.0) * l2
    d22 = m2 * l2 / 3.0
    cor1 = -m2 * l2 * s2 * (dq1 * dq2 + dq2 * dq2 / 2.0)
    cor2 = m2 * l2 * s2 * dq1 * dq1 / 2.0
    c12 = math.cos(q1 + q2)
    gr1 = (p.m1 / 2.0 + m2) * p.g * p.l * math.cos(q1) + m2 * p.g * p.l * c12 / 2.0
    gr2 = m2 * p.g * p.l * c12 / 2.0
    b1 = tau[0] - cor1 - gr1 - p.kv1 * dq1
    b2 = tau[1] - cor2 - gr2 - p.kv2 * dq2
    return d11, d12, d22, b1, b2


def plant_accel(
    p: Plant, m2: float, y: Vec, tau1: float, tau2: float, f1: float, f2: float
) -> tuple[float, float]:
    """Joint accelerations of (49) for Coulomb shape values ``f1``, ``f2``."""
    d11, d12, d22, b1, b2 = plant_terms(p, m2, y, (tau1, tau2))
    b1 -= p.kc1 * f1
    b2 -= p.kc2 * f2
    det = d11 * d22 - d12 * d12
    return (d22 * b1 - d12 * b2) / det, (d11 * b2 - d12 * b1) / det


# --------------------------------------------------------------------------- references
def r_tracking(t: float) -> tuple[float, float]:
    """Tracking references of Section V."""
    return (
        math.pi * (math.sin(t / 2.0) + 0.1 * math.sin(2.0 * t)),
        math.pi * (0.5 * math.sin(t) + 0.1 * math.sin(3.0 * t)),
    )


def r_step(t: float) -> tuple[float, float]:
    """Step references r1 = r2 = pi/2 for t >= 0."""
    return (math.pi / 2.0, math.pi / 2.0)


REFERENCES: dict[str, Callable[[float], tuple[float, float]]] = {
    "tracking": r_tracking,
    "step": r_step,
}


def closed_loop_derivs(
    p: Plant, m2: float, t: float, y: Vec, tau: Vec, f: Vec, ref: Callable
) -> list[float]:
    """Time derivative of [q1, dq1, q2, dq2, qm1, dqm1, qm2, dqm2] with ``tau`` held."""
    dd1, dd2 = plant_accel(p, m2, y, tau[0], tau[1], f[0], f[1])
    r1, r2 = ref(t)
    return [
        y[1],
        dd1,
        y[3],
        dd2,
        y[5],
        -16.0 * y[4] - 8.0 * y[5] + 16.0 * r1,
        y[7],
        -16.0 * y[6] - 8.0 * y[7] + 16.0 * r2,
    ]


# --------------------------------------------------------------------------- controllers
FMRAC_PRESETS = {"A": ((7.0, 7.0), (300.0, 300.0)), "B": ((7.0, 300.0), (7.0, 300.0))}


def memberships(v: float, c: float = math.pi / 2.0) -> np.ndarray:
    """Normalised triangular N, Z, P firing strengths on the premise ``v``."""
    mu = np.array(
        [min(max(-v / c, 0.0), 1.0), max(0.0, 1.0 - abs(v) / c), min(max(v / c, 0.0), 1.0)]
    )
    return mu / mu.sum()


class Fmrac:
    """FMRAC (Sections III-IV) with the PI law (37), coupling bound (34) and smoothing (42)."""

    b11, b22, b12, b21 = 1.7, 2.0, 1.3, 1.3
    d1, d2 = 1.36, 2.46

    def __init__(self, preset: str = "A", delta: float = 0.1) -> None:
        (self.gp1, self.gi1), (self.gp2, self.gi2) = FMRAC_PRESETS[preset]
        self.delta = delta
        self.phi = [np.zeros((3, 5)), np.zeros((3, 5))]

    def sample(self, x: Vec, xm: Vec, r: Vec, h: float) -> tuple[float, float]:
        """Torque u_k from the samples at t_k; then one Euler step of the integral terms."""
        e = ((xm[0] - x[0], xm[1] - x[1]), (xm[2] - x[2], xm[3] - x[3]))
        s = [P01 * ei[0] + P11 * ei[1] for ei in e]
        big_e = [P00 * ei[0] ** 2 + 2.0 * P01 * ei[0] * ei[1] + P11 * ei[1] ** 2 for ei in e]
        xi = [memberships(x[0]), memberships(x[2])]
        z = [np.array([x[0], x[1], x[2], x[3], r[0]]), np.array([x[0], x[1], x[2], x[3], r[1]])]
        gp, gi = (self.gp1, self.gp2), (self.gi1, self.gi2)
        uf = [
            gp[i] * s[i] * float(xi[i] @ xi[i]) * float(z[i] @ z[i])
            + float(xi[i] @ self.phi[i] @ z[i])
            for i in range(2)
        ]
        u1, u2 = self._switching(uf, s, big_e, abs(x[3]))
        for i in range(2):
            self.phi[i] += (h * gi[i] * s[i]) * np.outer(xi[i], z[i])
        return u1, u2

    def _switching(
        self, uf: list[float], s: list[float], big_e: list[float], ax4: float
    ) -> tuple[float, float]:
        """u_i = u_fi + u_si with k_s from (34) solved with equality."""
        g1 = 0.8 * ax4 / (2.0 * self.b11**2) * big_e[0]
        g2 = 6.5 * ax4 / (2.0 * self.b22**2) * big_e[1]
        v1 = self.b12 * (abs(uf[1]) + g2) + self.b11 * self.d1 + self.b11 * g1
        v2 = self.b21 * (abs(uf[0]) + g1) + self.b22 * self.d2 + self.b22 * g2
        det = self.b11 * self.b22 - self.b12 * self.b21
        ks1 = (self.b22 * v1 + self.b12 * v2) / det
        ks2 = (self.b21 * v1 + self.b11 * v2) / det
        big_u1, big_u2 = abs(uf[0]) + ks1 + g1, abs(uf[1]) + ks2 + g2
        dl = self.delta
        sat1 = 2.0 * s[0] / (abs(s[0]) + dl)  # (1 + sigma/beta) with sigma = beta = delta
        sat2 = 2.0 * s[1] / (abs(s[1]) + dl)
        us1 = (self.b12 * big_u2 / self.b11 + self.d1) * sat1 + g1
        us2 = (self.b21 * big_u1 / self.b22 + self.d2) * sat2 + g2
        return uf[0] + us1, uf[1] + us2


class Rac:
    """RAC (52)-(53), Slotine-Li convention, switching-sigma modification."""

    lam = (20.0, 15.0)
    kd = (2.0, 2.0)
    gamma = (0.05, 0.05)
    d0 = (0.2, 0.5)
    kv = (0.3, 0.5)
    sigma0, m0 = 0.1, 5.0

    def __init__(self, delta: float = 0.1, l: float = 1.0, g: float = 9.41) -> None:  # noqa: E741
        self.delta, self.l, self.g = delta, l, g
        self.theta = [0.8, 1.2]

    def regressor(self, q: Vec, dq: Vec, dqr: Vec, ddqr: Vec) -> tuple[Vec, Vec]:
        """Rows of Y with D ddq_r + C dq_r + G = Y (m1, m2); C is the matrix printed in (49)."""
        l2, gl = self.l * self.l, self.g * self.l
        c1, c2, s2, c12 = math.cos(q[0]), math.cos(q[1]), math.sin(q[1]), math.cos(q[0] + q[1])
        y11 = l2 / 3.0 * ddqr[0] + gl * c1 / 2.0
        y12 = (
            (4.0 / 3.0 + c2) * l2 * ddqr[0]
            + (1.0 / 3.0 + c2 / 2.0) * l2 * ddqr[1]
            - l2 * s2 * dq[1] * (dqr[0] + dqr[1] / 2.0)
            + gl * c1
            + gl * c12 / 2.0
        )
        y22 = (
            (1.0 / 3.0 + c2 / 2.0) * l2 * ddqr[0]
            + l2 / 3.0 * ddqr[1]
            + l2 * s2 * dq[0] * dqr[0] / 2.0
            + gl * c12 / 2.0
        )
        return (y11, y12), (0.0, y22)

    def sample(self, x: Vec, xm: Vec, r: Vec, h: float) -> tuple[float, float]:
        """Torque u_k; then one Euler step of theta_hat."""
        q, dq = (x[0], x[2]), (x[1], x[3])
        qd, dqd = (xm[0], xm[2]), (xm[1], xm[3])
        ddqd = [-16.0 * xm[2 * i] - 8.0 * xm[2 * i + 1] + 16.0 * r[i] for i in range(2)]
        et = [q[i] - qd[i] for i in range(2)]
        edt = [dq[i] - dqd[i] for i in range(2)]
        dqr = [dqd[i] - self.lam[i] * et[i] for i in range(2)]
        ddqr = [ddqd[i] - self.lam[i] * edt[i] for i in range(2)]
        ss = [edt[i] + self.lam[i] * et[i] for i in range(2)]
        rows = self.regressor(q, dq, dqr, ddqr)
        th = self.theta
        u = [
            rows[i][0] * th[0]
            + rows[i][1] * th[1]
            + self.kv[i] * dq[i]
            - self.kd[i] * ss[i]
            - self.d0[i] * min(max(ss[i] / self.delta, -1.0), 1.0)
            for i in range(2)
        ]
        sig = self._sigma(math.hypot(th[0], th[1]))
        for j in range(2):
            yts = rows[0][j] * ss[0] + rows[1][j] * ss[1]
            th[j] += h * (-self.gamma[j] * yts - sig * self.gamma[j] * th[j])
        return u[0], u[1]

    def _sigma(self, norm: float) -> float:
        if norm < self.m0:
            return 0.0
        if norm < 2.0 * self.m0:
            return self.sigma0 * (norm / self.m0 - 1.0)
        return self.sigma0


# --------------------------------------------------------------------------- integrators
# Sign friction as a hybrid system. Each link has a mode: +1 / -1 (sliding, F_c = kc * mode)
# or 0 (stuck: dq_i = 0 exactly and F_c_i = the friction that keeps ddq_i = 0, valid while
# it is within [-kc_i, kc_i]; the Filippov solution of sign friction at a velocity zero).
def hybrid_accel(
    p: Plant, m2: float, y: Vec, tau: Vec, modes: Sequence[int]
) -> tuple[float, float, float, float]:
    """Accelerations and the friction torques of stuck links (0 for sliding ones)."""
    d11, d12, d22, b1, b2 = plant_terms(p, m2, y, tau)
    kc = (p.kc1, p.kc2)
    if modes[0] != 0 and modes[1] != 0:
        a1, a2 = plant_accel(p, m2, y, tau[0], tau[1], float(modes[0]), float(modes[1]))
        return a1, a2, 0.0, 0.0
    if modes[0] == 0 and modes[1] == 0:
        return 0.0, 0.0, b1, b2
    if modes[0] == 0:  # link 1 stuck, link 2 slides
        a2 = (b2 - kc[1] * modes[1]) / d22
        return 0.0, a2, b1 - d12 * a2, 0.0
    a1 = (b1 - kc[0] * modes[0]) / d11
    return a1, 0.0, 0.0, b2 - d12 * a1


def select_modes(
    p: Plant, m2: float, y: Vec, tau: Vec, modes: Sequence[int], free: Sequence[int]
) -> list[int]:
    """Consistent modes for the links in ``free`` (all at zero velocity)."""
    kc = (p.kc1, p.kc2)
    choices = [(0, 1, -1) if i in free else (modes[i],) for i in range(2)]
    for m0 in choices[0]:
        for m1 in choices[1]:
            a1, a2, f1, f2 = hybrid_accel(p, m2, y, tau, (m0, m1))
            acc, fr, cand = (a1, a2), (f1, f2), (m0, m1)
            if all(abs(fr[i]) <= kc[i] if cand[i] == 0 else acc[i] * cand[i] > 0.0 for i in free):
                return [m0, m1]
    raise RuntimeError(f"no consistent friction mode at velocity zero, state {list(y)}")


def _event(fun: Callable, direction: float) -> Callable:
    fun.terminal = True
    fun.direction = direction
    return fun


def _hybrid_events(p: Plant, m2: float, tau: Vec, modes: list[int]) -> list[tuple]:
    """(event function, kind, link, sign): velocity zeros of sliding links, and the friction
    bound of stuck links (release in the direction of the required friction)."""
    kc = (p.kc1, p.kc2)
    out = []
    for i in range(2):
        if modes[i] != 0:
            fun = _event(lambda t, y, i=i: y[2 * i + 1], -float(modes[i]))
            out.append((fun, "zero", i, 0))
            continue
        for sgn in (1, -1):

            def g(t: float, y: np.ndarray, i: int = i, sgn: int = sgn) -> float:
                return kc[i] - sgn * hybrid_accel(p, m2, y, tau, modes)[2 + i]

            out.append((_event(g, -1.0), "release", i, sgn))
    return out


def _restart(p: Plant, m2: float, y: np.ndarray, tau: Vec, modes: list[int], ev: tuple):
    """New state and modes after a located hybrid event."""
    _, kind, i, sgn = ev
    new = list(modes)
    if kind == "zero":
        y[2 * i + 1] = 0.0
        free = [j for j in range(2) if j == i or new[j] == 0]
        return y, select_modes(p, m2, y, tau, new, free)
    new[i] = sgn
    others = [j for j in range(2) if new[j] == 0]
    return y, select_modes(p, m2, y, tau, new, others) if others else new


def _segment_tight(
    p: Plant, m2: float, ta: float, tb: float, y: np.ndarray, tau: Vec, modes: list[int], ref
) -> tuple[np.ndarray, list[int]]:
    """solve_ivp over [ta, tb] with a constant mass; sign friction as a hybrid system."""
    hybrid = p.coulomb == "sign"
    if hybrid and 0 in modes:
        modes = select_modes(p, m2, y, tau, modes, [i for i in range(2) if modes[i] == 0])
    max_step = SOLVER["max_step"] or math.inf
    for _ in range(MAX_EVENTS):
        events = _hybrid_events(p, m2, tau, modes) if hybrid else []

        def rhs(t: float, yy: np.ndarray, m: tuple = tuple(modes)) -> list[float]:
            if not hybrid:
                ff = (p.friction(yy[1]), p.friction(yy[3]))
                return closed_loop_derivs(p, m2, t, yy, tau, ff, ref)
            a1, a2, _, _ = hybrid_accel(p, m2, yy, tau, m)
            d = closed_loop_derivs(p, m2, t, yy, tau, (0.0, 0.0), ref)
            d[0:4] = [yy[1], a1, yy[3], a2]
            return d

        sol = solve_ivp(
            rhs, (ta, tb), y, method="DOP853", rtol=SOLVER["rtol"], atol=SOLVER["atol"],
            events=[e[0] for e in events] or None, first_step=min(tb - ta, max_step),
            max_step=max_step,
        )  # fmt: skip
        if not sol.success:
            raise RuntimeError(f"solve_ivp failed at t={ta}: {sol.message}")
        if sol.status != 1:
            return sol.y[:, -1], modes
        k = min(
            (k for k, te in enumerate(sol.t_events) if len(te)), key=lambda k: sol.t_events[k][0]
        )
        ta = float(sol.t_events[k][0])
        y, modes = _restart(p, m2, sol.y_events[k][0].copy(), tau, modes, events[k])
        STATS["events"] += 1
    raise RuntimeError(f"more than {MAX_EVENTS} friction events in one period at t={ta}")


def advance_tight(
    p: Plant, ta: float, tb: float, y: np.ndarray, tau: Vec, modes: list[int], ref
) -> tuple[np.ndarray, list[int]]:
    """Plant + reference models over one control period, split exactly at payload_time."""
    cuts = [ta, p.payload_time, tb] if ta < p.payload_time < tb else [ta, tb]
    for a, b in zip(cuts[:-1], cuts[1:], strict=True):
        y, modes = _segment_tight(p, p.m2_at(a), a, b, y, tau, modes, ref)
    return y, modes


def advance_rk4(
    p: Plant, ta: float, tb: float, y: list[float], tau: Vec, ref, substeps: int
) -> list[float]:
    """Fixed-step RK4 (exploration only): f(dq) evaluated directly, mass at the step start."""
    dt = (tb - ta) / substeps
    m2 = p.m2_at(ta)

    def fd(t: float, yy: Vec) -> list[float]:
        return closed_loop_derivs(p, m2, t, yy, tau, (p.friction(yy[1]), p.friction(yy[3])), ref)

    t = ta
    for _ in range(substeps):
        k1 = fd(t, y)
        k2 = fd(t + dt / 2, [a + dt / 2 * b for a, b in zip(y, k1, strict=True)])
        k3 = fd(t + dt / 2, [a + dt / 2 * b for a, b in zip(y, k2, strict=True)])
        k4 = fd(t + dt, [a + dt * b for a, b in zip(y, k3, strict=True)])
        y = [
            a + dt / 6 * (b + 2 * c + 2 * d + e)
            for a, b, c, d, e in zip(y, k1, k2, k3, k4, strict=True)
        ]
        t += dt
    return y


# --------------------------------------------------------------------------- simulation
@dataclass(frozen=True)
class TraceSpec:
    """One closed-loop experiment (and, for the traces, one CSV file)."""

    name: str
    controller: str = "fmrac"  # "fmrac" or "rac"
    preset: str = "A"
    delta: float = 0.1
    step_size: float = 1e-4
    output_interval: float = 5e-3
    stop_time: float = 1.0
    experiment: str = "tracking"
    plant: Plant = field(default_factory=Plant)

    def make_controller(self) -> Fmrac | Rac:
        if self.controller == "fmrac":
            return Fmrac(self.preset, self.delta)
        return Rac(self.delta, self.plant.l, self.plant.g)


@dataclass
class RunResult:
    """Rows (time + COLUMNS) and a few summary numbers."""

    rows: list[list[float]]
    diverged_at: float | None
    rms_e: tuple[float, float]
    max_e_late: tuple[float, float]
    max_tau_late: float


def _diverged(y: Vec, u: Vec) -> bool:
    vals = list(y) + list(u)
    return not all(math.isfinite(v) and abs(v) < DIVERGENCE_BOUND for v in vals)


def simulate(spec: TraceSpec, mode: str = "tight", substep: float = 1e-4) -> RunResult:
    """Run the sampled-data closed loop; ``mode`` is "tight" or "rk4"."""
    h, p, ref = spec.step_size, spec.plant, REFERENCES[spec.experiment]
    n = round(spec.stop_time / h)
    every = round(spec.output_interval / h)
    ctrl = spec.make_controller()
    y: list[float] | np.ndarray = [0.0] * 8 if mode == "rk4" else np.zeros(8)
    modes = [0, 0]
    nsub = max(1, math.ceil(h / substep - 1e-9))
    rows = [[0.0, *map(float, y), 0.0, 0.0]]
    sq, late_e, late_tau, n_late = [0.0, 0.0], [0.0, 0.0], 0.0, n // 2
    for k in range(n):
        ta, tb = k * h, (k + 1) * h
        u = ctrl.sample(y[:4], y[4:], ref(ta), h)
        try:
            if _diverged(y, u):
                raise OverflowError
            if mode == "rk4":
                y = advance_rk4(p, ta, tb, y, u, ref, nsub)
            else:
                y, modes = advance_tight(p, ta, tb, y, u, modes, ref)
        except (OverflowError, ValueError, ZeroDivisionError):
            y = [math.inf] * 8
        if _diverged(y, u):
            return RunResult(rows, tb, (math.inf,) * 2, (math.inf,) * 2, math.inf)
        for i in range(2):
            ei = y[4 + 2 * i] - y[2 * i]
            sq[i] += ei * ei
            if k >= n_late:
                late_e[i] = max(late_e[i], abs(ei))
        if k >= n_late:
            late_tau = max(late_tau, abs(u[0]), abs(u[1]))
        if (k + 1) % every == 0:
            rows.append([round(tb, 12), *map(float, y), float(u[0]), float(u[1])])
    rms = tuple(math.sqrt(v / n) for v in sq)
    return RunResult(rows, None, rms, tuple(late_e), late_tau)


# --------------------------------------------------------------------------- traces
def trace_specs() -> list[TraceSpec]:
    """The reference traces written to tests/reference/ (see README.md for the choices)."""
    tanh, sin, sign = Plant(coulomb="tanh"), Plant(coulomb="sin"), Plant(coulomb="sign")
    # payload_time off every control and output grid, so that the FMU must split its step
    pay = Plant(coulomb="tanh", payload_mass=3.0, payload_time=0.50012)
    fm = TraceSpec("", step_size=5e-5, output_interval=5e-3, stop_time=1.0)
    rac = replace(fm, controller="rac", step_size=1e-3)
    return [
        replace(fm, name="fmrac_A_tracking_tanh", plant=tanh),
        replace(fm, name="fmrac_A_tracking_sin", plant=sin),
        replace(fm, name="fmrac_A_tracking_sign", plant=sign),
        replace(fm, name="fmrac_A_payload_tanh", plant=pay),
        replace(fm, name="fmrac_A_step_tanh", experiment="step", plant=tanh),
        replace(fm, name="fmrac_B_tracking_tanh", preset="B", step_size=2e-4, plant=tanh),
        replace(
            fm,
            name="fmrac_B_1kHz_delta0.5_tracking_tanh",
            preset="B",
            step_size=1e-3,
            delta=0.5,
            plant=tanh,
        ),  # fmt: skip
        replace(rac, name="rac_tracking_tanh", plant=tanh),
        replace(rac, name="rac_payload_tanh", plant=pay),
    ]


def write_csv(path: Path, rows: list[list[float]]) -> None:
    """Plain CSV readable by fmpy.util.read_csv, repr floats."""
    with path.open("w") as fh:
        fh.write(",".join(("time", *COLUMNS)) + "\n")
        for row in rows:
            fh.write(",".join(repr(v) for v in row) + "\n")


def spec_entry(spec: TraceSpec) -> dict:
    """Machine-readable settings of one trace (for building the matching co-simulation)."""
    plant = asdict(spec.plant)
    plant["coulomb_code"] = COULOMB_CODES[spec.plant.coulomb]
    if not math.isfinite(plant["payload_time"]):
        plant["payload_time"] = None
    entry = {
        "file": f"{spec.name}.csv",
        "controller": spec.controller,
        "experiment": spec.experiment,
        "delta": spec.delta,
        "step_size": spec.step_size,
        "output_interval": spec.output_interval,
        "start_time": 0.0,
        "stop_time": spec.stop_time,
        "plant": plant,
    }
    if spec.controller == "fmrac":
        (gp1, gi1), (gp2, gi2) = FMRAC_PRESETS[spec.preset]
        entry["preset"] = spec.preset
        entry["gains"] = {"gamma1P": gp1, "gamma1I": gi1, "gamma2P": gp2, "gamma2I": gi2}
    else:
        entry["rac"] = {
            "lambda": list(Rac.lam), "kd": list(Rac.kd), "gamma": list(Rac.gamma),
            "d0": list(Rac.d0), "theta0": list(Rac().theta), "sigma0": Rac.sigma0, "M0": Rac.m0,
        }  # fmt: skip
    return {spec.name: entry}


def generate(out_dir: Path = HERE) -> None:
    """Write every trace and traces.yaml."""
    entries: dict = {}
    for spec in trace_specs():
        t0 = time.perf_counter()
        res = simulate(spec, "tight")
        if res.diverged_at is not None:
            raise RuntimeError(f"{spec.name} diverged at t={res.diverged_at}")
        write_csv(out_dir / f"{spec.name}.csv", res.rows)
        entries.update(spec_entry(spec))
        dt = time.perf_counter() - t0
        print(f"{spec.name}: {len(res.rows)} rows, rms e = {res.rms_e}, {dt:.1f} s", flush=True)
    header = "# Generated by tests/reference/generate.py; do not edit by hand.\n"
    text = yaml.safe_dump({"columns": ["time", *COLUMNS], "traces": entries}, sort_keys=False)
    (out_dir / "traces.yaml").write_text(header + text)


def check(rtol: float = 1e-13, atol: float = 1e-14, substeps: int = 4) -> None:
    """Max difference of each written trace against a run at tighter tolerances with at
    least ``substeps`` DOP853 steps per control period (a different step sequence)."""
    for spec in trace_specs():
        SOLVER.update(rtol=rtol, atol=atol, max_step=spec.step_size / substeps)
        ref = np.loadtxt(HERE / f"{spec.name}.csv", delimiter=",", skiprows=1)
        new = np.array(simulate(spec, "tight").rows)
        err = np.max(np.abs(new - ref), axis=0)
        print(f"{spec.name}: max |diff| states {err[1:9].max():.2e}, tau {err[9:].max():.2e}")


# --------------------------------------------------------------------------- sweep
def _sweep_one(args: tuple) -> str:
    label, spec = args
    t0 = time.perf_counter()
    res = simulate(spec, "rk4")
    dt = time.perf_counter() - t0
    if res.diverged_at is not None:
        verdict = f"diverged at t={res.diverged_at:.4g} s"
    else:
        verdict = (
            f"bounded  rms e=({res.rms_e[0]:.2e}, {res.rms_e[1]:.2e})  "
            f"max|e| 2nd half=({res.max_e_late[0]:.2e}, {res.max_e_late[1]:.2e})  "
            f"max|tau| 2nd half={res.max_tau_late:.3g}"
        )
    return f"{label}: {verdict}  [{dt:.0f} s]"


def sweep(stop_time: float, jobs: int) -> None:
    """Largest stable h for FMRAC A/B x tanh/sign; smallest stable delta at 1 ms; RAC."""
    from multiprocessing import Pool

    hs = (1e-3, 5e-4, 2e-4, 1e-4, 5e-5, 2e-5, 1e-5)
    deltas = (0.1, 0.2, 0.5, 1.0, 2.0, 5.0, 10.0, 20.0, 50.0, 100.0)
    work = []
    for fr in ("tanh", "sign"):
        base = TraceSpec("", stop_time=stop_time, plant=Plant(coulomb=fr))
        for preset in ("A", "B"):
            for h in hs:
                work.append((f"FMRAC {preset} {fr} h={h:g} delta=0.1", replace(
                    base, preset=preset, step_size=h)))  # fmt: skip
            for d in deltas:
                work.append((f"FMRAC {preset} {fr} h=0.001 delta={d:g}", replace(
                    base, preset=preset, step_size=1e-3, delta=d)))  # fmt: skip
        for h in (1e-3, 1e-4):
            work.append((f"RAC {fr} h={h:g}", replace(base, controller="rac", step_size=h)))
    with Pool(jobs) as pool:
        for line in pool.imap(_sweep_one, work):
            print(line, flush=True)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument(
        "command", nargs="?", default="generate", choices=["generate", "sweep", "check"]
    )
    ap.add_argument("--stop-time", type=float, default=10.0, help="sweep horizon [s]")
    ap.add_argument("--jobs", type=int, default=2, help="sweep processes")
    a = ap.parse_args(argv)
    t0 = time.perf_counter()
    if a.command == "generate":
        generate()
    elif a.command == "check":
        check()
    else:
        sweep(a.stop_time, a.jobs)
    print(f"total {time.perf_counter() - t0:.1f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
