"""User Python slaves in the compiled loop: the same ``step``, compiled, bit for bit.

The README's PD example is taken from README.md itself (its "Writing a Python slave" code
block), so what the README shows is what runs here.
"""

from __future__ import annotations

import re
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest
import yaml

from fmrac_cosim.config.loader import config_from_dict
from fmrac_cosim.master.compiled import FastPathUnsupported
from fmrac_cosim.runner import run_config

README = Path(__file__).resolve().parents[1] / "README.md"

USER_MODULE = '''
from fmrac_cosim.slaves.python_slave import PythonSlave


class Cart(PythonSlave):
    """A mass on a spring, explicit Euler: x'' = (f - k x) / m; outputs x, v at t + dt."""

    INPUTS = {"f": 0.0}
    OUTPUTS = {"x": 0.0, "v": 0.0}
    PARAMETERS = {"m": 2.0, "k": 3.0}
    STATES = {"x": 0.5, "v": 0.0}

    def step(self, t, dt, u):
        x, v = self.s[0], self.s[1]
        self.s[0] = x + dt * v
        self.s[1] = v + dt * (u[0] - self.p["k"] * x) / self.p["m"]
        return [self.s[0], self.s[1]]

    def initialize(self, t0):
        self.y[:] = self.s


class Stateful(PythonSlave):
    """Keeps its state in an attribute: outside the compiled subset."""

    OUTPUTS = {"y": 0.0}

    def initialize(self, t0):
        self.count = 0

    def step(self, t, dt, u):
        self.count += 1
        return [float(self.count)]


class TooMany(PythonSlave):
    OUTPUTS = {"y": 0.0}

    def step(self, t, dt, u):
        return [1.0, 2.0]
'''


def readme_pd_source() -> str:
    """The code block under "Writing a Python slave" in README.md."""
    text = README.read_text(encoding="utf-8")
    section = text.split("### Writing a Python slave", 1)[1]
    return re.search(r"```python\n(.*?)```", section, re.S).group(1)


@pytest.fixture
def user_module(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> str:
    """A module ``usermod`` with the README's PD and the classes above, importable."""
    name = f"usermod_{tmp_path.name}"
    (tmp_path / f"{name}.py").write_text(readme_pd_source() + textwrap.dedent(USER_MODULE))
    monkeypatch.syspath_prepend(str(tmp_path))
    yield name
    sys.modules.pop(name, None)


def run_both(document: dict, tmp_path: Path) -> dict:
    reports = {}
    for path in ("generic", "fast"):
        config = config_from_dict(document, source=tmp_path / "cfg.yaml")
        reports[path] = run_config(config, tmp_path / path, progress=False, path=path)
        assert reports[path].path == path and reports[path].outcome.ok, reports[path].outcome
    return reports


def assert_same(reports: dict, tmp_path: Path, name: str) -> None:
    generic, fast = reports["generic"].result, reports["fast"].result
    assert generic.outputs.keys() == fast.outputs.keys()
    for column in generic.outputs:
        assert np.array_equal(generic[column], fast[column]), column
    csv = [(tmp_path / p / f"{name}.csv").read_text() for p in ("generic", "fast")]
    assert csv[0] == csv[1]


def test_readme_pd_drives_the_robot_compiled_bit_for_bit(
    user_module: str, robot_fmu2: Path, tmp_path: Path
) -> None:
    document = {
        "name": "pd",
        "stop_time": 2.0,
        "step_size": 1e-3,
        "components": {
            "robot": {"fmu": str(robot_fmu2)},
            "ctrl": {"type": f"{user_module}:PD", "parameters": {"kp": 50.0, "kd": 10.0}},
        },
        "connections": [
            {"from": "robot.q1", "to": "ctrl.q"},
            {"from": "robot.dq1", "to": "ctrl.dq"},
            {"from": "ctrl.tau", "to": "robot.tau1"},
        ],
        "algorithm": {"order": ["ctrl", "robot"]},
    }
    reports = run_both(document, tmp_path)
    assert_same(reports, tmp_path, "pd")
    assert np.ptp(reports["fast"].result["ctrl.tau"]) > 1.0  # it did control something
    meta = yaml.safe_load((tmp_path / "fast" / "pd.meta.yaml").read_text())
    assert meta["coupling"]["path"] == "fast"


def test_states_parameters_and_events_compiled_bit_for_bit(user_module: str, tmp_path: Path):
    document = {
        "name": "cart",
        "stop_time": 3.0,
        "step_size": 0.01,
        "components": {
            "cart": {"type": f"{user_module}:Cart"},
            "pd": {"type": f"{user_module}:PD", "parameters": {"kp": 4.0, "kd": 1.5}},
        },
        "connections": [
            {"from": "cart.x", "to": "pd.q"},
            {"from": "cart.v", "to": "pd.dq"},
            {"from": "pd.tau", "to": "cart.f"},
        ],
        "events": [{"time": 1.5, "set": {"pd.kp": 9.0, "cart.m": 1.0}}],
    }
    reports = run_both(document, tmp_path)
    assert_same(reports, tmp_path, "cart")
    x = reports["fast"].result["cart.x"]
    assert x[0] == 0.5 and abs(x[-1]) < 0.5  # starts from the state, is regulated


def test_a_step_outside_the_subset_runs_generic_with_the_reason(user_module: str) -> None:
    document = {"stop_time": 0.05, "step_size": 0.01,
                "components": {"s": {"type": f"{user_module}:Stateful"}}}  # fmt: skip
    report = run_config(config_from_dict(document), None, progress=False)
    assert report.path == "generic" and report.outcome.ok
    assert "component 's': step is outside the compiled subset" in report.fast_path_reason
    assert report.result["s.y"].tolist() == [0.0, 1.0, 2.0, 3.0, 4.0, 5.0]
    with pytest.raises(FastPathUnsupported, match="component 's': step is outside"):
        run_config(config_from_dict(document), None, progress=False, path="fast")


def test_wrong_number_of_outputs_fails_the_compiled_run(user_module: str) -> None:
    document = {"stop_time": 0.05, "step_size": 0.01,
                "components": {"s": {"type": f"{user_module}:TooMany"}}}  # fmt: skip
    report = run_config(config_from_dict(document), None, progress=False, path="fast")
    assert report.outcome.status == "failed"
    assert report.outcome.message == (
        "component 's': step returned the wrong number of outputs (expected 1) at t = 0 s"
    )
