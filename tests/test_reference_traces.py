"""Co-simulated FMU runs against the independent monolithic reference traces.

Each trace in ``tests/reference/traces.yaml`` was computed by ``tests/reference/generate.py``
(its own numpy robot, reference models and controllers, tight ``solve_ivp``); here the same
experiment runs as a co-simulation: the robot FMU (ME, RK4), the reference-model slave and the
controller slave, coupled by the master. ``compare_traces`` is the same function the
``fmrac-cosim compare`` command uses.
"""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from fmrac_cosim.analysis.compare import compare_traces, load_trace
from fmrac_cosim.config.loader import config_from_dict
from fmrac_cosim.runner import run_config

pytestmark = pytest.mark.integration

REFERENCE = Path(__file__).parent / "reference"
TRACES = yaml.safe_load((REFERENCE / "traces.yaml").read_text())["traces"]
STATES = ["robot.q1", "robot.dq1", "robot.q2", "robot.dq2"]
INTERNAL_STEP = 5e-5  # the robot's RK4 step inside a control period


def cosim_document(entry: dict, fmu: Path) -> dict:
    """The co-simulation config of one trace's experiment."""
    plant, h = entry["plant"], entry["step_size"]
    start = {"coulomb": plant["coulomb_code"], "coulomb_eps": plant["coulomb_eps"]}
    if plant["payload_mass"]:
        start |= {"payload_mass": plant["payload_mass"], "payload_time": plant["payload_time"]}
    ctrl = entry["controller"]
    if ctrl == "fmrac":
        params = {"gains": entry["preset"], "delta": entry["delta"]}
        refs = ["qm1", "dqm1", "qm2", "dqm2", "r1", "r2"]
    else:
        params = {"delta": entry["delta"]}
        refs = ["qm1", "dqm1", "qm2", "dqm2", "ddqm1", "ddqm2"]
    links = [(f"robot.{v}", f"ctrl.{v}") for v in ("q1", "dq1", "q2", "dq2")]
    links += [(f"reference.{v}", f"ctrl.{v}") for v in refs]
    links += [("ctrl.tau1", "robot.tau1"), ("ctrl.tau2", "robot.tau2")]
    substeps = max(1, round(h / INTERNAL_STEP))
    return {
        "name": entry["file"].removesuffix(".csv"),
        "start_time": entry["start_time"],
        "stop_time": entry["stop_time"],
        "step_size": h,
        "output_interval": entry["output_interval"],
        "algorithm": {"type": "gauss_seidel", "order": ["ctrl", "robot", "reference"]},
        "components": {
            "robot": {
                "fmu": str(fmu),
                "start_values": start,
                "solver": {"method": "rk4", "substeps": substeps, "event_tolerance": 1e-12},
            },
            "reference": {
                "type": "reference_model",
                "parameters": {"signal": entry["experiment"], "substeps": substeps},
            },
            "ctrl": {"type": ctrl, "parameters": params},
        },
        "connections": [{"from": a, "to": b} for a, b in links],
        "output": {
            "variables": STATES + [f"reference.{v}" for v in refs[:4]] + ["ctrl.tau1", "ctrl.tau2"]
        },
    }


def run_trace(name: str, fmu: Path, path: str = "generic"):
    entry = TRACES[name]
    config = config_from_dict(cosim_document(entry, fmu))
    report = run_config(config, None, progress=False, path=path)
    assert report.outcome.ok, report.outcome.message
    assert report.path == path
    return report.result.to_structured(), load_trace(REFERENCE / entry["file"])


SMOOTH = [n for n, e in TRACES.items() if e["plant"]["coulomb"] != "sign"]
SIGN = [n for n, e in TRACES.items() if e["plant"]["coulomb"] == "sign"]


@pytest.mark.parametrize("path", ["generic", "fast"])
@pytest.mark.parametrize("name", SMOOTH)
def test_smooth_friction_runs_match_the_reference_to_1e_8_rad(name, path, robot_fmu2):
    result, reference = run_trace(name, robot_fmu2, path)
    tolerances = {s: (1e-8 if ".q" in s else 1e-6) for s in reference.dtype.names[1:]}
    tolerances |= {"ctrl.tau1": 1e-5, "ctrl.tau2": 1e-5}
    cmp = compare_traces(result, reference, abs_tol=tolerances)
    assert cmp.passed, cmp.format_report()
    assert not cmp.not_compared


@pytest.mark.parametrize("path", ["generic", "fast"])
@pytest.mark.parametrize("name", SIGN)
def test_sign_friction_runs_stay_within_the_tube(name, path, robot_fmu2):
    """Stick-slip: the FMU's located events and held slip modes against the script's
    Filippov solution; within the cross-check tube, and in fact to 1e-8 rad."""
    result, reference = run_trace(name, robot_fmu2, path)
    cmp = compare_traces(result, reference, signals=STATES, abs_tol=1.0, tube=True)
    assert cmp.passed, cmp.format_report()
    strict = compare_traces(result, reference, signals=["robot.q1", "robot.q2"], abs_tol=1e-8)
    assert strict.passed, strict.format_report()
