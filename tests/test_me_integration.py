"""Model Exchange integration of real FMUs against independent tight integrations."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from fmrac_cosim.config.model import SolverConfig, VariableRef
from fmrac_cosim.master.algorithm import make_algorithm
from fmrac_cosim.master.execution import Execution, TimeGrid
from fmrac_cosim.master.system import System
from fmrac_cosim.observers import Recorder
from fmrac_cosim.slaves.fmu_me import ModelExchangeSlave

from mocks import MockSlave
from robot_model import PAPER, robot_rhs

pytestmark = pytest.mark.integration

H = 1e-3
STEPS = 1000


def torque(t: float) -> list[float]:
    return [8.0 + 5.0 * math.sin(3 * t), 2.0 * math.cos(2 * t)]


def simulate(slaves, connections, recorded, h=H, n=STEPS, order=None):
    system = System({s.name: s for s in slaves})
    system.resolve(
        [(VariableRef.parse(a), VariableRef.parse(b)) for a, b in connections],
        [VariableRef.parse(r) for r in recorded],
    )
    algo = make_algorithm("gauss_seidel", system, order or [s.name for s in slaves])
    rec = Recorder()
    outcome = Execution(system, algo, TimeGrid(0.0, n * h, h, n, 1), [rec]).run()
    assert outcome.ok, outcome.message
    return rec.result()


def robot_under_torque(fmu, mode, solver):
    source = MockSlave("src", outputs=["tau1", "tau2"], step=lambda t, dt, u: torque(t))
    robot = ModelExchangeSlave("robot", fmu, {"coulomb": mode}, solver)
    conns = [("src.tau1", "robot.tau1"), ("src.tau2", "robot.tau2")]
    return simulate([source, robot], conns, ["robot.q1", "robot.dq1", "robot.q2", "robot.dq2"])


def reference_under_torque(mode, h=H, n=STEPS):
    """Held torque per step, integrated tightly step by step."""
    x, out = np.zeros(4), [np.zeros(4)]
    for k in range(n):
        t = k * h
        tau = torque(t)
        sol = solve_ivp(
            lambda _t, y, tau=tau: robot_rhs(y, tau, PAPER, mode),
            (t, t + h),
            x,
            method="DOP853",
            rtol=1e-12,
            atol=1e-13,
        )
        x = sol.y[:, -1]
        out.append(x)
    return np.array(out)


@pytest.mark.parametrize("mode", [1, 2])
@pytest.mark.parametrize("version", [2, 3])
def test_robot_rk4_matches_a_tight_integration(mode, version, robot_fmu2, robot_fmu3):
    fmu = robot_fmu2 if version == 2 else robot_fmu3
    res = robot_under_torque(fmu, mode, SolverConfig(method="rk4", substeps=4))
    ref = reference_under_torque(mode)
    for j, name in enumerate(["q1", "dq1", "q2", "dq2"]):
        err = np.max(np.abs(res[f"robot.{name}"] - ref[:, j]))
        assert err < (1e-8 if name.startswith("q") else 1e-7), (name, err)


def test_robot_cvode_matches_a_tight_integration(robot_fmu2):
    res = robot_under_torque(robot_fmu2, 2, SolverConfig(method="cvode", rtol=1e-10))
    ref = reference_under_torque(2)
    assert np.max(np.abs(res["robot.q1"] - ref[:, 0])) < 1e-6


def swinging_torque(t: float) -> list[float]:
    """Large enough at every velocity reversal that no joint sticks (checked in the test)."""
    return [20.0 * math.sin(6 * t), 4.0 * math.cos(9 * t)]


def reference_sign_friction(h=H, n=STEPS, torque=swinging_torque):
    """Sign friction while sliding: integrate between velocity zero crossings (solve_ivp)."""
    x, out = np.zeros(4), [np.zeros(4)]

    def crossing(j):
        def ev(_t, y):
            return y[2 * j + 1]

        ev.terminal = True
        return ev

    for k in range(n):
        t, t_end, tau = k * h, (k + 1) * h, torque(k * h)
        while t < t_end:
            # the sign is frozen per segment, as seen just after the segment's start
            probe = x + 1e-9 * robot_rhs(x, tau, PAPER, 3)
            signs = np.sign([probe[1], probe[3]])

            def rhs(_t, y, signs=signs, tau=tau):
                fc = np.array([PAPER["kc1"], PAPER["kc2"]]) * signs
                return robot_rhs(y, tau, PAPER, fc=fc)

            sol = solve_ivp(
                rhs,
                (t, t_end),
                x,
                method="DOP853",
                rtol=1e-12,
                atol=1e-13,
                events=[crossing(0), crossing(1)],
            )
            if sol.status == 1:
                hit = next(j for j, e in enumerate(sol.t_events) if len(e))
                t, x = float(sol.t_events[hit][0]), sol.y_events[hit][0].copy()
                x[2 * hit + 1] = 0.0
                # step just past the crossing so the event does not fire again
                t_next = min(t + 1e-12, t_end)
                x = x + (t_next - t) * rhs(t, x)
                t = t_next
            else:
                t, x = t_end, sol.y[:, -1]
        out.append(x)
    return np.array(out)


def test_robot_sign_friction_locates_the_velocity_crossings(robot_fmu2):
    slave_holder = {}

    def make():
        source = MockSlave(
            "src", outputs=["tau1", "tau2"], step=lambda t, dt, u: swinging_torque(t)
        )
        robot = ModelExchangeSlave(
            "robot",
            robot_fmu2,
            {"coulomb": 0},
            SolverConfig(method="rk4", substeps=4, event_tolerance=1e-12),
        )
        slave_holder["robot"] = robot
        return [source, robot]

    conns = [("src.tau1", "robot.tau1"), ("src.tau2", "robot.tau2")]
    res = simulate(make(), conns, ["robot.q1", "robot.dq1", "robot.q2", "robot.dq2"])
    ref = reference_sign_friction()
    for j in (1, 3):  # each velocity reversed at least twice, and never stuck
        assert np.sum(np.diff(np.sign(ref[:, j])) != 0) >= 3
    assert np.count_nonzero(res["robot.dq1"] == 0.0) == 1  # only the initial rest
    assert slave_holder["robot"].integrator.n_events >= 4
    for j, name in enumerate(["q1", "q2"]):
        err = np.max(np.abs(res[f"robot.{name}"] - ref[:, 2 * j]))
        assert err < 1e-8, (name, err)


def test_robot_sign_friction_sticks_and_breaks_away_on_time(robot_fmu2):
    """At rest with gravity balanced, a joint sticks until its torque exceeds kc."""
    g1 = 1.5 * 9.41 + 9.41 / 2  # G(q = 0) of the paper's robot
    g2 = 9.41 / 2

    def torques(t, dt, u):  # joint 1's excess torque ramps through kc1 = 0.2 at t = 0.1 s
        return [g1 + 0.1 + t, g2 + 0.3]

    source = MockSlave("src", outputs=["tau1", "tau2"], step=torques)
    robot = ModelExchangeSlave(
        "robot",
        robot_fmu2,
        {"coulomb": 0},
        SolverConfig(method="rk4", substeps=1, event_tolerance=1e-12),
    )
    conns = [("src.tau1", "robot.tau1"), ("src.tau2", "robot.tau2")]
    res = simulate([source, robot], conns, ["robot.q1", "robot.dq1", "robot.q2"], n=200)
    t, q1 = res.time, res["robot.q1"]
    still = t <= 0.1
    assert np.max(np.abs(q1[still])) < 1e-15 and np.max(np.abs(res["robot.q2"][still])) < 1e-15
    moving = t[np.abs(q1) > 1e-15]
    # the held torque first exceeds kc1 over [0.101, 0.102): the joint moves from that step on
    assert moving[0] == pytest.approx(0.102, abs=1e-9)
    assert np.all(res["robot.dq1"][t > 0.1] > 0.0)
