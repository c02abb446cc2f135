"""A "vendor" robot (pythonfmu, CS, other names, degrees) swapped into a paper config."""

from __future__ import annotations

import math
import os
from pathlib import Path

import numpy as np
import pytest

from fmrac_cosim.config.loader import config_from_dict, read_document
from fmrac_cosim.runner import run_config

pytest.importorskip("pythonfmu")
ROOT = Path(__file__).resolve().parents[1]
CONFIG = ROOT / "configs" / "1khz" / "tracking_fmrac.yaml"
pytestmark = pytest.mark.usefixtures("robot_fmu2")  # CONFIG names fmus/TwoLinkRobot.fmu
RAD = math.pi / 180.0
VENDOR_MAP = {
    "q1": {"name": "joint1.phi", "scale": RAD},
    "dq1": {"name": "joint1.w", "scale": RAD},
    "q2": {"name": "joint2.phi", "scale": RAD},
    "dq2": {"name": "joint2.w", "scale": RAD},
    "tau1": "torque[1]",
    "tau2": "torque[2]",
    "m2_effective": "arm.m2_total",
    "coulomb": "friction.model",
    "coulomb_eps": "friction.eps",
    "payload_mass": "payload.mass",
    "payload_time": "payload.time",
}


@pytest.fixture(scope="session")
def vendor_fmu(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """tests/vendor/VendorRobot.py built by pythonfmu (offline: it packs its own binaries)."""
    from pythonfmu.builder import FmuBuilder

    out = tmp_path_factory.mktemp("vendor")
    cwd = os.getcwd()
    try:  # the builder works in the current folder
        os.chdir(out)
        return Path(FmuBuilder.build_FMU(ROOT / "tests" / "vendor" / "VendorRobot.py", dest=out))
    finally:
        os.chdir(cwd)


def paper_document(stop_time: float) -> dict:
    """The 1 kHz FMRAC tracking config, shortened, with sin friction (the vendor's model)."""
    document = read_document(CONFIG)
    document["stop_time"] = stop_time
    document["components"]["robot"]["start_values"] = {"coulomb": 1}
    return document


def run(document: dict) -> dict[str, np.ndarray]:
    report = run_config(config_from_dict(document, CONFIG), progress=False)
    assert report.outcome.status == "completed", report.outcome.message
    return {"time": report.result.time, **report.result.outputs}


def test_vendor_robot_reproduces_the_bundled_fmu(vendor_fmu: Path) -> None:
    bundled = run(paper_document(4.0))
    document = paper_document(4.0)
    document["components"]["robot"] |= {"fmu": str(vendor_fmu), "map": VENDOR_MAP}
    vendor = run(document)
    assert bundled.keys() == vendor.keys()
    assert np.ptp(bundled["robot.q1"]) > 0.5  # the arm tracks a real trajectory
    for name in ("robot.q1", "robot.q2", "robot.dq1", "robot.dq2", "ctrl.tau1", "ctrl.tau2"):
        error = np.max(np.abs(vendor[name] - bundled[name]))
        scale = np.max(np.abs(bundled[name]))
        # RK4 with 4 substeps inside the vendor FMU vs our RK4 with 1 substep over the ME FMU
        assert error <= 1e-8 * max(1.0, scale), f"{name}: {error:.3g}"  # measured <= 1e-9
    np.testing.assert_array_equal(vendor["robot.m2_effective"], bundled["robot.m2_effective"])


def test_info_shows_the_vendor_fmu(vendor_fmu: Path, capsys) -> None:
    """pythonfmu writes start values fmpy's validation rejects; info shows the FMU anyway."""
    from fmrac_cosim.cli import main

    assert main(["info", str(vendor_fmu)]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[0].startswith("VendorRobot  FMI 2.0  CS  GUID ")
    assert lines[1] == "platforms: linux64, win64  sources: none"
    assert any(line.split()[:4] == ["torque[1]", "input", "continuous", "Real"] for line in lines)


def test_string_start_value_and_connection(vendor_fmu: Path) -> None:
    """Strings are set through start_values (and events) but are not signals."""
    from fmrac_cosim.errors import ConfigError
    from fmrac_cosim.runner import build_system

    robot = {"fmu": str(vendor_fmu), "start_values": {"info.label": "arm 7", "info.tag": "x"}}
    doc = {"stop_time": 0.01, "step_size": 0.01, "components": {"robot": robot}}
    system = build_system(config_from_dict(doc))
    slave = system.slaves["robot"]
    try:
        slave.setup(0.0, 0.01)
        slave.start_simulation()
        vrs = {v.name: v.valueReference for v in slave.archive.model_description.modelVariables}
        assert slave.instance.get_value("String", vrs["info.label"]) == b"arm 7"
        assert slave.instance.get_value("String", vrs["info.tag_echo"]) == b"x"
    finally:
        slave.end_simulation()
    doc["components"]["other"] = {"fmu": str(vendor_fmu)}
    doc["connections"] = [{"from": "robot.info.tag_echo", "to": "other.info.tag"}]
    with pytest.raises(ConfigError) as info:
        build_system(config_from_dict(doc))
    assert str(info.value) == (
        "connections[0].from: String variable 'info.tag_echo' of 'robot' cannot be connected "
        "(numbers and Booleans are exchanged; set it in start_values or events)"
    )
