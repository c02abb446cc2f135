"""Kernel slaves (fmrac_cosim.slaves.kernel): the contract a compiled loop relies on.

Unit tests on the example kernels of ``user_kernels`` (outputs and states against hand
computations, parameters, arrays, validation messages, a failing status) and YAML runs on the
generic path, one of them a PD kernel driving the robot FMU.
"""

from __future__ import annotations

import math
import textwrap
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("numba")

from numba import cfunc, types  # noqa: E402
from user_kernels import Failing, LowPass, RobotPD, low_pass_kernel  # noqa: E402

from fmrac_cosim.config.loader import load_config  # noqa: E402
from fmrac_cosim.errors import ConfigError, SimulationError  # noqa: E402
from fmrac_cosim.runner import run_config  # noqa: E402
from fmrac_cosim.slaves.base import CompiledForm  # noqa: E402
from fmrac_cosim.slaves.kernel import KERNEL_SIGNATURE, KernelSlave  # noqa: E402
from fmrac_cosim.slaves.registry import resolve_slave_class  # noqa: E402


def started(slave: KernelSlave, t0: float = 0.0) -> KernelSlave:
    slave.setup(t0, 10.0)
    slave.start_simulation()
    return slave


# -- outputs and states ---------------------------------------------------------------------------
def test_pd_outputs_match_a_hand_computation() -> None:
    pd = started(RobotPD("ctrl", {"kp": 50.0, "kd": 4}))
    pd.set_inputs(np.arange(6), np.array([0.1, -0.5, 0.3, 2.0, 1.0, -1.0]))
    pd.do_step(0.0, 1e-3)
    tau1 = 50.0 * (1.0 - 0.1) - 4.0 * -0.5
    tau2 = 50.0 * (-1.0 - 0.3) - 4.0 * 2.0
    assert pd.get_outputs(np.array([0, 1])).tolist() == [tau1, tau2]
    assert pd.output_handle("tau2") == 1 and pd.input_handle("qm1") == 4


def test_low_pass_exact_and_euler_steps() -> None:
    dt, tau = 0.1, 0.5
    exact = started(LowPass("lp", {"tau": tau}))
    euler = started(LowPass("lp", {"tau": tau, "exact": 0}))
    x_exact = x_euler = 0.0
    for k in range(5):
        for slave in (exact, euler):
            slave.set_inputs(np.array([0]), np.array([1.0]))
            slave.do_step(k * dt, dt)
        x_exact = 1.0 + (x_exact - 1.0) * math.exp(-dt / tau)
        x_euler = x_euler + dt * (1.0 - x_euler) / tau
        assert exact.s.tolist() == exact.y.tolist() == [x_exact]
        assert euler.s.tolist() == euler.y.tolist() == [x_euler]
    assert x_exact == pytest.approx(1.0 - math.exp(-0.5 / tau), abs=1e-15)
    exact.start_simulation()  # a new run starts from STATES
    assert exact.s.tolist() == exact.y.tolist() == [0.0]


def test_step_runs_the_kernel_on_given_inputs() -> None:
    pd = started(RobotPD("ctrl"))
    assert pd.step(0.0, 1e-3, np.array([1.0, 0, 0, 0, 0, 0])).tolist() == [-100.0, 0.0]


# -- arrays and parameters --------------------------------------------------------------------
def test_arrays_are_contiguous_float64_with_valid_pointers() -> None:
    lp, fail = LowPass("lp"), Failing("f")
    assert (lp.u.size, lp.y.size, lp.s.size, lp.pv.size) == (1, 1, 1, 2)
    assert (fail.u.size, fail.s.size) == (0, 0)  # empty groups: size 0, pointer still valid
    for slave in (lp, fail):
        for array in (slave.u, slave.y, slave.s, slave.pv):
            assert array.dtype == np.float64 and array.flags.c_contiguous
            assert array.ctypes.data != 0
    assert lp.kernel_address == low_pass_kernel.address == LowPass.KERNEL.address
    assert lp.description == {"kind": "kernel", "class": "user_kernels:LowPass"}


def test_set_parameter_keeps_pv_in_sync_without_reallocating() -> None:
    lp = started(LowPass("lp", {"tau": 2}))
    pointers = [a.ctypes.data for a in (lp.u, lp.y, lp.s, lp.pv)]
    assert lp.pv.tolist() == [2.0, 1.0] and lp.p == {"tau": 2.0, "exact": 1.0}
    lp.set_parameter("tau", 0.25)  # as a scenario event does during a run
    lp.set_parameter("u", 1)  # an input given as a start value
    lp.do_step(0.0, 0.1)
    assert lp.pv.tolist() == [0.25, 1.0] and lp.p["tau"] == 0.25
    assert lp.y[0] == 1.0 - math.exp(-0.1 / 0.25)
    assert [a.ctypes.data for a in (lp.u, lp.y, lp.s, lp.pv)] == pointers
    assert {v.name: v.type for v in lp.variables if v.causality == "parameter"} == {
        "tau": "Real",
        "exact": "Real",
    }
    with pytest.raises(KeyError):
        lp.set_parameter("x", 1.0)  # states are not parameters


def test_compiled_form_is_the_kernel_on_the_slaves_arrays() -> None:
    lp = started(LowPass("lp"))
    form = lp.compiled_form(np.array([0]), np.array([0]))
    assert isinstance(form, CompiledForm) and form.kernel == low_pass_kernel.address
    assert all(a is b for a, b in zip((form.u, form.y, form.s, form.p), (lp.u, lp.y, lp.s, lp.pv)))
    assert form.u_index.tolist() == form.y_index.tolist() == [0]

    class Traced(LowPass):
        def do_step(self, t: float, dt: float) -> None:
            super().do_step(t, dt)

    reason = Traced("t").compiled_form(np.array([0]), np.array([0]))
    assert reason == "Traced overrides do_step or step (its kernel is not its step)"
    with pytest.raises(SimulationError) as info:
        Failing("bad").compiled_failure(3, 0.25, 0.1)  # what do_step raises for status 3
    assert str(info.value) == "kernel of component 'bad' returned status 3 at t = 0.25 s"


# -- validation -------------------------------------------------------------------------------
def one_line(exc: pytest.ExceptionInfo[BaseException]) -> str:
    message = str(exc.value)
    assert "\n" not in message
    return message


def test_kernel_must_be_a_cfunc() -> None:
    class NotCompiled(KernelSlave):
        OUTPUTS = {"y": 0.0}
        KERNEL = staticmethod(lambda t, dt, u, y, s, p: 0)

    with pytest.raises(TypeError) as exc:
        NotCompiled("x")
    message = one_line(exc)
    assert "NotCompiled" in message and "KERNEL must be a numba cfunc" in message
    with pytest.raises(TypeError, match="KERNEL must be"):
        KernelSlave("x")  # the base class has no kernel


def test_kernel_signature_is_checked() -> None:
    @cfunc(types.int32(types.float64, types.float64, types.CPointer(types.float64)))
    def three_args(t, dt, u):  # noqa: ANN001, ANN202
        return 0

    class WrongSignature(KernelSlave):
        KERNEL = three_args

    with pytest.raises(TypeError) as exc:
        WrongSignature("x")
    message = one_line(exc)
    assert "WrongSignature" in message and str(KERNEL_SIGNATURE) in message
    assert "got signature (float64, float64, float64*) -> int32" in message


def test_parameters_must_be_numbers() -> None:
    class StringParameter(KernelSlave):
        PARAMETERS = {"mode": "fast"}
        KERNEL = low_pass_kernel

    with pytest.raises(TypeError) as exc:
        StringParameter("x")
    assert "parameter 'mode' must be a number" in one_line(exc)
    with pytest.raises(TypeError) as exc:
        LowPass("lp", {"tau": "slow"})
    assert "LowPass: parameter 'tau' must be a number (float or int), got 'slow'" in one_line(exc)
    with pytest.raises(TypeError, match="'exact' must be a number"):
        LowPass("lp").set_parameter("exact", True)


def test_names_are_unique_across_groups() -> None:
    class Clash(KernelSlave):
        INPUTS = {"k": 0.0}
        PARAMETERS = {"k": 1.0}
        KERNEL = low_pass_kernel

    with pytest.raises(ValueError, match="'k' is in both INPUTS and PARAMETERS"):
        Clash("x")


# -- failures ---------------------------------------------------------------------------------
def test_nonzero_status_raises_simulation_error() -> None:
    fail = started(Failing("boom", {"fail_at": 0.25}))
    fail.do_step(0.0, 0.25)
    with pytest.raises(SimulationError) as exc:
        fail.do_step(0.25, 0.25)
    assert str(exc.value) == "kernel of component 'boom' returned status 3 at t = 0.25 s"
    assert exc.value.time == 0.25
    lp = started(LowPass("lp", {"tau": 0}))
    with pytest.raises(SimulationError, match="'lp' returned status 1 at t = 0 s"):
        lp.do_step(0.0, 0.1)


# -- YAML runs (generic path) -----------------------------------------------------------------
LOW_PASS = """
stop_time: 1.0
step_size: 0.01
output_interval: 0.01
components:
  lp: {type: "user_kernels:LowPass", parameters: {tau: 0.5, u: 1.0}}
  fail: {type: "user_kernels:Failing", parameters: {fail_at: 5.0}}
events:
  - {time: 0.5, set: {lp.tau: 0.25, lp.u: 0.0}}
"""


def write(tmp_path: Path, text: str, name: str) -> Path:
    path = tmp_path / name
    path.write_text(textwrap.dedent(text))
    return path


def test_a_yaml_run_of_kernel_slaves(tmp_path: Path) -> None:
    assert resolve_slave_class("user_kernels:LowPass") is LowPass
    cfg = load_config(write(tmp_path, LOW_PASS, "lowpass.yaml"))
    report = run_config(cfg, tmp_path, progress=False, path="generic")
    assert report.outcome.status == "completed", report.outcome.message
    t, y = report.result.time, report.result["lp.y"]
    before, after = t <= 0.5 + 1e-12, t > 0.5 + 1e-12
    np.testing.assert_allclose(y[before], 1 - np.exp(-t[before] / 0.5), rtol=0, atol=1e-14)
    y_half = 1 - math.exp(-1.0)  # from 0.5 s on: u = 0, tau = 0.25
    expected = y_half * np.exp(-(t[after] - 0.5) / 0.25)
    np.testing.assert_allclose(y[after], expected, rtol=0, atol=1e-14)
    meta = Path(report.metadata).read_text()
    assert "kind: kernel" in meta and "user_kernels:LowPass" in meta


def test_a_failing_kernel_fails_the_run_and_keeps_the_data(tmp_path: Path) -> None:
    cfg = load_config(write(tmp_path, LOW_PASS, "lowpass.yaml"), ["fail.fail_at=0.3"])
    report = run_config(cfg, None, progress=False, path="generic")
    assert report.outcome.status == "failed"
    assert report.outcome.message == "kernel of component 'fail' returned status 3 at t = 0.3 s"
    assert report.result.time[-1] == pytest.approx(0.3)


def test_a_bad_parameter_in_yaml_is_a_config_error(tmp_path: Path) -> None:
    cfg = load_config(write(tmp_path, LOW_PASS.replace("tau: 0.5", "tau: slow"), "bad.yaml"))
    with pytest.raises(ConfigError) as exc:
        run_config(cfg, None, progress=False, path="generic")
    assert "components.lp.parameters" in str(exc.value) and "'tau' must be a number" in str(
        exc.value
    )


ROBOT_PD = """
stop_time: 0.2
step_size: 0.001
output_interval: 0.001
algorithm: {{type: gauss_seidel, order: [ctrl, robot]}}
components:
  robot:
    fmu: {fmu}
    solver: {{method: rk4, substeps: 1}}
  ctrl:
    type: "user_kernels:RobotPD"
    parameters: {{kp: 400.0, kd: 40.0, qm1: 0.5, qm2: -0.25}}  # inputs: start values
connections:
  - {{from: robot.q1, to: ctrl.q1}}
  - {{from: robot.dq1, to: ctrl.dq1}}
  - {{from: robot.q2, to: ctrl.q2}}
  - {{from: robot.dq2, to: ctrl.dq2}}
  - {{from: ctrl.tau1, to: robot.tau1}}
  - {{from: ctrl.tau2, to: robot.tau2}}
output:
  variables: [robot.q1, robot.dq1, robot.q2, robot.dq2, ctrl.tau1, ctrl.tau2]
"""


@pytest.mark.integration
def test_a_pd_kernel_drives_the_robot_fmu(tmp_path: Path, robot_fmu2: Path) -> None:
    cfg = load_config(write(tmp_path, ROBOT_PD.format(fmu=robot_fmu2), "pd.yaml"))
    report = run_config(cfg, None, progress=False, path="generic")
    assert report.outcome.status == "completed", report.outcome.message
    r = report.result
    # Gauss-Seidel ctrl -> robot: the row at t_k+1 holds the torque computed from q(t_k)
    for i, qm in ((1, 0.5), (2, -0.25)):
        q, dq, tau = r[f"robot.q{i}"], r[f"robot.dq{i}"], r[f"ctrl.tau{i}"]
        assert np.array_equal(tau[1:], 400.0 * (qm - q[:-1]) - 40.0 * dq[:-1])
    assert abs(r["robot.q1"][-1] - r["robot.q1"][0]) > 1e-3  # the robot moved
