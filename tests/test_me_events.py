"""The ME slave lands time events exactly and locates state events, for every integrator."""

from __future__ import annotations

import math

import numpy as np
import pytest

from fmrac_cosim.config.model import SolverConfig, VariableRef
from fmrac_cosim.master.algorithm import make_algorithm
from fmrac_cosim.master.execution import Execution, TimeGrid
from fmrac_cosim.master.system import System
from fmrac_cosim.observers import Recorder
from fmrac_cosim.slaves.fmu_me import ModelExchangeSlave

pytestmark = pytest.mark.integration

SOLVERS = {
    "rk4": SolverConfig(method="rk4", substeps=5, event_tolerance=1e-12),
    "cvode": SolverConfig(method="cvode", rtol=1e-10),
    "scipy": SolverConfig(method="scipy", rtol=1e-11, atol=1e-12, event_tolerance=1e-12),
}
TOLERANCE = {"rk4": 1e-9, "cvode": 1e-6, "scipy": 1e-8}


def run_alone(slave, names, h, n):
    system = System({slave.name: slave})
    system.resolve([], [VariableRef(slave.name, v) for v in names])
    rec = Recorder()
    algo = make_algorithm("gauss_seidel", system, [slave.name])
    outcome = Execution(system, algo, TimeGrid(0.0, n * h, h, n, 1), [rec]).run()
    assert outcome.ok, outcome.message
    return slave, rec.result()


def ball_height(t: np.ndarray, h0=1.0, g=9.81, e=0.7) -> np.ndarray:
    """Analytical height until the impacts accumulate (the README of tests/models)."""
    v0 = math.sqrt(2 * g * h0)
    impacts = [v0 / g]
    while len(impacts) < 12:
        impacts.append(impacts[-1] + 2 * e ** len(impacts) * v0 / g)
    out = np.where(t < impacts[0], h0 - g * t**2 / 2, 0.0)
    for n in range(len(impacts) - 1):
        tau = t - impacts[n]
        inside = (t >= impacts[n]) & (t < impacts[n + 1])
        out = np.where(inside, e ** (n + 1) * v0 * tau - g * tau**2 / 2, out)
    return out


@pytest.mark.parametrize("method", list(SOLVERS))
@pytest.mark.parametrize("version", [2, 3])
def test_bouncing_ball_state_events_are_located(method, version, test_model_fmu):
    fmu = test_model_fmu("BouncingBall", version)
    slave = ModelExchangeSlave("ball", fmu, {}, SOLVERS[method])
    slave, res = run_alone(slave, ["h", "v"], h=0.01, n=180)  # 1.8 s: impacts 0.45, 1.08, 1.53
    t = res.time
    err = np.abs(res["ball.h"] - ball_height(t))
    assert err.max() < TOLERANCE[method], (t[err.argmax()], err.max())
    assert slave.integrator.n_events == 3
    assert np.all(res["ball.h"] >= -1e-12)


@pytest.mark.parametrize("method", list(SOLVERS))
@pytest.mark.parametrize("version", [2, 3])
def test_time_events_cut_the_step_exactly(method, version, test_model_fmu):
    fmu = test_model_fmu("TimeEvents", version)
    slave = ModelExchangeSlave("clock", fmu, {}, SOLVERS[method])
    slave, res = run_alone(slave, ["x"], h=0.25, n=4)  # events at 0.3, 0.6, 0.9: inside steps
    t = res.time
    k = np.floor(t / 0.3 + 1e-12)
    exact = 0.3 * k * (k - 1) / 2 + k * (t - 0.3 * k)
    np.testing.assert_allclose(res["clock.x"], exact, atol=1e-12, rtol=0)
    assert res["clock.x"][-1] == pytest.approx(1.2, abs=1e-12)
    assert slave.integrator.n_events == 3
