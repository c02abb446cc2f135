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
