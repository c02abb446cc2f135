"""The fast path (the compiled loop) against the generic path: the same numbers, 0 difference.

The robot FMU (FMI 2 and 3, Model Exchange and a Co-Simulation build of it) with the built-in
controllers (every membership shape and reference signal), Jacobi and another Gauss-Seidel
order, scenario events; the test models under linear maps (vendor-style names and units), with
state and time events, discrete inputs set by events; the pythonfmu VendorRobot (CS); kernel
slaves (tests/user_kernels.py). Every recorded column agrees exactly (difference 0.0). The
first run compiles the kernels (about 15 s cold; numba's cache makes later runs fast).
"""

from __future__ import annotations

import math
import os
import re
import signal
import subprocess
import sys
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest
from fmpy.util import read_csv

pytest.importorskip("numba")

from fmrac_cosim.config.loader import config_from_dict, load_config, read_document  # noqa: E402
from fmrac_cosim.config.model import RunConfig  # noqa: E402
from fmrac_cosim.master.compiled import FastPathUnsupported  # noqa: E402
from fmrac_cosim.runner import RunReport, run_config  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
CONFIGS = ROOT / "configs" / "1khz"
pytestmark = pytest.mark.usefixtures("robot_fmu2")  # the configs name fmus/TwoLinkRobot.fmu
SHORT = ["stop_time=1.5", "robot.payload_time=0.7"]


def run_fast(cfg: RunConfig, outdir: Path | None, **options: object) -> RunReport:
    return run_config(cfg, outdir, path="fast", **options)


def _max_difference(a: dict[str, np.ndarray], b: dict[str, np.ndarray]) -> float:
    return max((float(np.max(np.abs(a[n] - b[n]), initial=0.0)) for n in b), default=0.0)


def agree(cfg: RunConfig, outdir: Path | None = None) -> tuple[RunReport, RunReport]:
    """Run ``cfg`` on both paths; assert the same outcome and the same recorded values."""
    generic = run_config(cfg, outdir and outdir / "generic", progress=False, path="generic")
    fast = run_config(cfg, outdir and outdir / "fast", progress=False, path="fast")
    assert generic.path == "generic" and fast.path == "fast"
    g, f = generic.outcome, fast.outcome
    assert (f.status, f.message, f.steps_done) == (g.status, g.message, g.steps_done)
    np.testing.assert_array_equal(fast.result.time, generic.result.time)
    assert set(fast.result.outputs) == set(generic.result.outputs)
    assert _max_difference(fast.result.outputs, generic.result.outputs) == 0.0
    return generic, fast


def robot_config(config: str = "payload_fmrac.yaml", **changes: object) -> RunConfig:
    """A short 1 kHz robot config with the payload's time event inside the horizon."""
    document = read_document(CONFIGS / config)
    document["stop_time"] = 1.5
    robot = document["components"]["robot"]
    robot["start_values"]["payload_time"] = 0.7
    for key, value in changes.items():
        if key == "parameters":  # {component: {parameter: value}}
            for name, parameters in value.items():
                document["components"][name]["parameters"] |= parameters
        elif key in ("fmu", "interface", "start_values"):
            robot[key] = value if key != "start_values" else robot[key] | value
        else:
            document[key] = value
    if changes.get("interface") == "co_simulation":
        del robot["solver"]
    return config_from_dict(document, CONFIGS / config)


# -- the robot --------------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("config", "coulomb"),
    [("payload_fmrac.yaml", 0), ("payload_fmrac.yaml", 2), ("payload_rac.yaml", 0)],
)
def test_fast_and_generic_paths_agree(tmp_path: Path, config: str, coulomb: int) -> None:
    cfg = load_config(CONFIGS / config, [*SHORT, f"robot.coulomb={coulomb}"])
    generic, fast = agree(cfg, tmp_path)
    assert "path: generic" in Path(generic.metadata).read_text()
    assert fast.n_events >= 1  # the payload's time event at least
    assert fast.outcome.steps_done == cfg.n_steps
    g, f = read_csv(str(generic.csv)), read_csv(str(fast.csv))
    assert f.dtype.names == g.dtype.names and len(f) == len(g) == cfg.n_steps + 1
    names = g.dtype.names
    assert _max_difference({n: f[n] for n in names}, {n: g[n] for n in names}) == 0.0
    assert "path: fast" in Path(fast.metadata).read_text()
    assert fast.result["robot.m2_effective"][-1] == 4.0  # the payload's time event happened


@pytest.mark.parametrize("config", ["payload_fmrac.yaml", "payload_rac.yaml"])
def test_fmi3_robot(robot_fmu3: Path, config: str) -> None:
    cfg = robot_config(config, fmu=str(robot_fmu3), start_values={"coulomb": 2})
    generic, fast = agree(cfg)
    assert generic.outcome.ok and fast.result["robot.m2_effective"][-1] == 4.0


@pytest.mark.parametrize(
    "algorithm",
    [{"type": "jacobi"}, {"type": "gauss_seidel", "order": ["robot", "reference", "ctrl"]}],
)
def test_coupling_algorithms(tmp_path: Path, algorithm: dict) -> None:
    generic, fast = agree(robot_config(algorithm=algorithm), tmp_path)
    assert fast.outcome.ok
    meta = Path(fast.metadata).read_text()
    assert f"type: {algorithm['type']}" in meta and "path: fast" in meta


@pytest.mark.parametrize("version", [2, 3])
def test_robot_as_co_simulation(robot_cs: Callable[[int], Path], version: int) -> None:
    cfg = robot_config(fmu=str(robot_cs(version)), interface="co_simulation")
    generic, fast = agree(cfg)
    assert fast.outcome.ok and fast.n_events == 0  # the FMU handles its events itself


def test_scenario_events_on_controller_and_reference(tmp_path: Path) -> None:
    events = [
        {"time": 0.3, "set": {"ctrl.delta": 0.3, "ctrl.span": 1.2}},
        {"time": 0.9, "set": {"reference.signal": "step", "reference.amplitude": 0.5}},
    ]
    generic, fast = agree(robot_config(events=events), tmp_path)
    assert fast.outcome.ok
    assert fast.result["reference.r1"][-1] == 0.5  # the step reference after the event


SINES = {
    "signal": "sines",
    "amplitudes": [[1.0, 0.2], [0.5]],
    "frequencies": [[1.0, 4.0], [2.0]],
    "phases": [[0.0, 0.3], [1.0]],
}


@pytest.mark.parametrize(
    ("ctrl", "reference"),
    [({"membership": "gaussian"}, {}), ({"membership": "trapezoidal"}, {}), ({}, SINES)],
)
def test_memberships_and_reference_signals(ctrl: dict, reference: dict) -> None:
    cfg = robot_config(parameters={"ctrl": ctrl, "reference": reference})
    generic, fast = agree(cfg)
    assert fast.outcome.ok and np.ptp(fast.result["ctrl.tau1"]) > 1.0
    r1 = fast.result["reference.r1"][-1]
    if reference:
        assert r1 == pytest.approx(math.sin(1.5) + 0.2 * math.sin(6.0 + 0.3), abs=1e-15)
    else:
        assert r1 == pytest.approx(math.pi * (math.sin(0.75) + 0.1 * math.sin(3.0)), abs=1e-15)


def test_table_reference_and_events_to_other_signals_and_memberships(tmp_path: Path) -> None:
    """A table signal (the record points at the slave's table), then events that rebuild the
    records in place during the run: a sines signal, another membership, a new table."""
    first, second = tmp_path / "first.csv", tmp_path / "second.csv"
    first.write_text("time,r1,r2\n0,0,0\n1,1.5,-1\n2,0,0\n")
    second.write_text("time,r1,r2\n0,-1,1\n")
    events = [
        {"time": 0.4, "set": {"reference.signal": "sines", "ctrl.membership": "gaussian"}},
        {"time": 0.8, "set": {"reference.signal": "table", "reference.file": str(second)}},
    ]
    reference = {**SINES, "signal": "table", "file": str(first)}
    cfg = robot_config(parameters={"reference": reference}, events=events)
    generic, fast = agree(cfg)
    r = fast.result
    assert fast.outcome.ok
    assert r["reference.r1"][300] == pytest.approx(0.45, abs=1e-12)  # t = 0.3 in the first table
    assert (r["reference.r1"][-1], r["reference.r2"][-1]) == (-1.0, 1.0)


def test_divergence_is_reported_like_the_generic_path() -> None:
    cfg = load_config(CONFIGS / "payload_fmrac.yaml", ["stop_time=0.5", "divergence_bound=1.0"])
    generic, fast = agree(cfg)
    assert generic.outcome.status == "diverged"  # the same time and signal


# -- vendor-style FMUs ------------------------------------------------------------------------
@pytest.mark.parametrize("version", [2, 3])
@pytest.mark.parametrize("interface", ["model_exchange", "co_simulation"])
def test_event_models(test_model_fmu: Callable[..., Path], version: int, interface: str) -> None:
    """BouncingBall (state events) and TimeEvents (time events) on both interfaces."""
    for name, substeps, stop in (("BouncingBall", 10, 3.0), ("TimeEvents", 3, 2.0)):
        component: dict = {"fmu": str(test_model_fmu(name, version)), "interface": interface}
        if interface == "model_exchange":
            component["solver"] = {"method": "rk4", "substeps": substeps}
        document = {"stop_time": stop, "step_size": 0.01, "components": {"m": component}}
        document["output"] = {"variables": ["m.h", "m.v"] if name == "BouncingBall" else ["m.x"]}
        generic, fast = agree(config_from_dict(document))
        assert fast.outcome.ok
        assert interface == "co_simulation" or fast.n_events >= 5


@pytest.mark.parametrize("version", [2, 3])
def test_mapped_fmus_kernel_and_events(test_model_fmu: Callable[..., Path], version: int) -> None:
    """LagME (ME) and Lag (CS) under scale/offset maps, fed by a kernel low-pass; events set a
    kernel input and parameter and an FMU input."""
    lag_map = {
        "u_mV": {"name": "u", "scale": 1000.0, "unit": "mV"},
        "y_mV": {"name": "y", "scale": 1000.0, "offset": 3.0, "unit": "mV"},
    }
    cs_map = {"v_in": {"name": "u", "scale": 0.001, "unit": "mV"}, "v_out": {"name": "y"}}
    components = {
        "lag": {"fmu": str(test_model_fmu("LagME", version)), "map": lag_map},
        "cs": {"fmu": str(test_model_fmu("Lag", version)), "map": cs_map},
        "src": {"type": "user_kernels:LowPass", "parameters": {"tau": 0.2, "u": 1000.0}},
    }
    components["lag"]["solver"] = {"method": "rk4", "substeps": 2}
    document = {
        "stop_time": 2.0,
        "step_size": 0.01,
        "components": components,
        "connections": [
            {"from": "src.y", "to": "lag.u_mV"},
            {"from": "lag.y_mV", "to": "cs.v_in"},
        ],
        "events": [
            {"time": 0.5, "set": {"src.u": 2000.0, "src.tau": 0.1}},
            {"time": 1.0, "set": {"src.u": 500.0}},
        ],
    }
    generic, fast = agree(config_from_dict(document))
    assert fast.outcome.ok and fast.result["lag.y_mV"][-1] > 503.0


@pytest.mark.parametrize("version", [2, 3])
@pytest.mark.parametrize("interface", ["model_exchange", "co_simulation"])
def test_discrete_inputs_set_by_events(
    test_model_fmu: Callable[..., Path], version: int, interface: str
) -> None:
    """Logic's Integer and Boolean inputs changed by events (ME: in event mode, re-synced)."""
    component: dict = {"fmu": str(test_model_fmu("Logic", version)), "interface": interface}
    if interface == "model_exchange":
        component["solver"] = {"method": "rk4", "substeps": 2}
    events = [
        {"time": 0.25, "set": {"m.n": 3}},
        {"time": 0.5, "set": {"m.enable": False}},
        {"time": 0.75, "set": {"m.enable": True, "m.n": -2}},
    ]
    document = {"stop_time": 1.0, "step_size": 0.01, "components": {"m": component}}
    document |= {"output": {"variables": ["m.x"]}, "events": events}
    generic, fast = agree(config_from_dict(document))
    assert fast.result["m.x"][-1] == pytest.approx(0.25 + 0.75 - 0.5, abs=1e-12)


@pytest.fixture(scope="module")
def vendor_fmu(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """tests/vendor/VendorRobot.py built by pythonfmu (as tests/test_vendor_fmu.py does)."""
    builder = pytest.importorskip("pythonfmu.builder")
    out = tmp_path_factory.mktemp("vendor")
    cwd = os.getcwd()
    try:
        os.chdir(out)
        fmu = builder.FmuBuilder.build_FMU(ROOT / "tests" / "vendor" / "VendorRobot.py", dest=out)
        return Path(fmu).resolve()
    finally:
        os.chdir(cwd)


def test_pythonfmu_vendor_robot(vendor_fmu: Path) -> None:
    """A Python-implemented CS FMU called from compiled code (numba holds the GIL; the FMU's
    binary takes it again, which is allowed)."""
    from test_vendor_fmu import CONFIG, VENDOR_MAP, paper_document

    document = paper_document(0.3)
    document["components"]["robot"] |= {"fmu": str(vendor_fmu), "map": VENDOR_MAP}
    generic, fast = agree(config_from_dict(document, CONFIG))
    assert fast.outcome.ok and np.ptp(fast.result["robot.q1"]) > 0.0


# -- kernel slaves ----------------------------------------------------------------------------
def _pd_document() -> dict:
    document = read_document(CONFIGS / "payload_fmrac.yaml")
    document["stop_time"] = 1.0
    document["components"]["ctrl"] = {"type": "user_kernels:RobotPD", "parameters": {"kp": 50.0}}
    used = ("ctrl.q1", "ctrl.dq1", "ctrl.q2", "ctrl.dq2", "ctrl.qm1", "ctrl.qm2")
    document["connections"] = [
        c for c in document["connections"] if c["to"] in used or c["from"].startswith("ctrl.")
    ]
    document["output"]["variables"] = [
        v for v in document["output"]["variables"] if not v.startswith("ctrl.us")
        and not v.startswith("ctrl.theta")
    ]  # fmt: skip
    return document


def test_kernel_slave_controls_the_robot() -> None:
    document = _pd_document()
    document["events"] = [{"time": 0.5, "set": {"ctrl.kd": 5.0}}]
    generic, fast = agree(config_from_dict(document, CONFIGS / "payload_fmrac.yaml"))
    assert fast.outcome.ok and np.ptp(fast.result["ctrl.tau1"]) > 1.0


def test_built_in_pd_and_signal_sources_control_the_robot() -> None:
    """pd tracks two signal sources (a sine and a step); events change a gain and a kind."""
    document = read_document(CONFIGS / "payload_fmrac.yaml")
    document["stop_time"] = 1.0
    sine = {"kind": "sine", "amplitude": 0.5, "frequency": 3.0, "offset": 0.1}
    step = {"kind": "step", "amplitude": -0.3, "step_time": 0.25}
    document["components"] = {
        "robot": document["components"]["robot"],
        "ctrl": {"type": "pd", "parameters": {"kp": [80.0, 40.0], "kd": 15.0}},
        "ref1": {"type": "signal", "parameters": sine},
        "ref2": {"type": "signal", "parameters": step},
    }
    document["connections"] = [
        *({"from": f"robot.{v}", "to": f"ctrl.{v}"} for v in ("q1", "dq1", "q2", "dq2")),
        {"from": "ref1.y", "to": "ctrl.qd1"},
        {"from": "ref2.y", "to": "ctrl.qd2"},
        {"from": "ctrl.tau1", "to": "robot.tau1"},
        {"from": "ctrl.tau2", "to": "robot.tau2"},
    ]
    document["algorithm"] = {"type": "gauss_seidel", "order": ["ref1", "ref2", "ctrl", "robot"]}
    document["events"] = [{"time": 0.5, "set": {"ctrl.kd": 5.0, "ref1.kind": "constant"}}]
    document.pop("output", None)
    generic, fast = agree(config_from_dict(document, CONFIGS / "payload_fmrac.yaml"))
    assert fast.outcome.ok and np.ptp(fast.result["ctrl.tau2"]) > 1.0
    assert fast.result["ref2.y"][-1] == -0.3 and fast.result["ref1.y"][-1] == 0.6


def test_kernel_failure_is_reported_like_the_generic_path() -> None:
    document = _pd_document()
    failing = {"type": "user_kernels:Failing", "parameters": {"fail_at": 0.25}}
    document["components"]["bad"] = failing
    document["algorithm"]["order"].append("bad")
    generic, fast = agree(config_from_dict(document, CONFIGS / "payload_fmrac.yaml"))
    assert fast.outcome.status == "failed" and "returned status 3" in fast.outcome.message


@pytest.mark.parametrize(("crash", "sig"), [(1, signal.SIGSEGV), (2, signal.SIGABRT)])
def test_rows_survive_a_crashing_fmu(
    test_model_fmu: Callable[..., Path], tmp_path: Path, crash: int, sig: signal.Signals
) -> None:
    """The rows formatted in the current chunk are written before the process dies."""
    fmu = test_model_fmu("Faulty", 2)
    config = tmp_path / "f.yaml"
    values = f"{{crash: {crash}, fail_time: 0.5}}"
    lines = ["name: f", "stop_time: 1.0", "step_size: 0.1", "components:"]
    config.write_text("\n".join([*lines, f"  f: {{fmu: {fmu}, start_values: {values}}}", ""]))
    command = [sys.executable, "-m", "fmrac_cosim", "run", str(config), "-o", str(tmp_path)]
    (tmp := tmp_path / "tmp").mkdir()  # a crash leaves the extracted FMU: keep it in here
    env = dict(os.environ, TMPDIR=str(tmp))
    proc = subprocess.run([*command, "--path", "fast"], capture_output=True, text=True, env=env)
    assert proc.returncode == -sig, proc.stderr
    data = read_csv(str(tmp_path / "f.csv"))
    np.testing.assert_allclose(data["time"], np.arange(5) * 0.1)
    np.testing.assert_allclose(data["f.x"], data["time"], atol=1e-12)


# -- what falls back --------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("component", "change", "reason"),
    [
        ("robot", {"solver": {"method": "cvode"}}, "solver 'cvode'"),
        ("robot", {"solver": {"method": "scipy"}}, "solver 'scipy'"),
        ("robot", {"isolation": "process"}, "isolation 'process'"),
    ],
)
def test_unsupported_configs_raise_before_writing(
    tmp_path: Path, component: str, change: dict, reason: str
) -> None:
    document = read_document(CONFIGS / "payload_fmrac.yaml")
    document["stop_time"] = 0.1
    document["components"][component] |= change
    cfg = config_from_dict(document, CONFIGS / "payload_fmrac.yaml")
    with pytest.raises(FastPathUnsupported, match=re.escape(reason)):
        run_fast(cfg, tmp_path, progress=False)
    assert not list(tmp_path.iterdir())
    assert issubclass(FastPathUnsupported, NotImplementedError)


def test_unsupported_after_build_falls_back(test_model_fmu: Callable[..., Path]) -> None:
    """An Integer signal and a Python slave without a compiled form."""
    logic = {"fmu": str(test_model_fmu("Logic", 2)), "solver": {"method": "rk4"}}
    document = {"stop_time": 0.1, "step_size": 0.01, "components": {"m": logic}}
    document["output"] = {"variables": ["m.x", "m.twice"]}
    with pytest.raises(FastPathUnsupported, match="m.twice is Integer"):
        run_fast(config_from_dict(document), None, progress=False)
    assert run_config(config_from_dict(document), None, progress=False).path == "generic"
    counter = {
        "stop_time": 0.1,
        "step_size": 0.01,
        "components": {"c": {"type": "user_slaves:Counter"}},
    }
    with pytest.raises(FastPathUnsupported, match="'c': step is outside the compiled subset"):
        run_fast(config_from_dict(counter), None, progress=False)
    report = run_config(config_from_dict(counter), None, progress=False)
    assert report.path == "generic" and "outside the compiled subset" in report.fast_path_reason
