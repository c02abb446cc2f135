"""Robust loading: missing optional functions, missing binaries, compiling sources, ``info``."""

from __future__ import annotations

import zipfile
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest
from fmpy import extract, simulate_fmu

from fmrac_cosim.cli import main
from fmrac_cosim.config.loader import config_from_dict
from fmrac_cosim.fmi import loading
from fmrac_cosim.runner import run_config


def lag_config(fmu: Path, **component: object) -> str:
    extra = "".join(f", {k}: {v}" for k, v in component.items())
    return f"stop_time: 2.0\nstep_size: 0.01\ncomponents:\n  lag: {{fmu: {fmu}{extra}}}\n"


@pytest.mark.parametrize("version", [2, 3])
def test_fmu_lacking_optional_functions_runs(
    test_model_fmu: Callable[..., Path], version: int, tmp_path: Path
) -> None:
    """Lag (CS only) has no FMU-state/derivative functions: fmpy refuses it, we run it."""
    fmu = test_model_fmu("Lag", version)
    unzipped = extract(str(fmu), str(tmp_path / "lag"))  # fmpy leaves its own when it fails
    with pytest.raises(Exception, match="undefined symbol"):
        simulate_fmu(unzipped, stop_time=1.0)
    doc = {"stop_time": 2.0, "step_size": 0.01, "components": {"lag": {"fmu": str(fmu)}}}
    report = run_config(config_from_dict(doc), progress=False)
    assert report.outcome.status == "completed"
    t, y = report.result.time, report.result.outputs["lag.y"]
    np.testing.assert_allclose(y, 1 - np.exp(-t / 0.5), atol=1e-9)  # RK4, 10 substeps of 1 ms


def test_cs_only_fmu_asked_for_me(test_model_fmu: Callable[..., Path], tmp_path, capsys) -> None:
    fmu = test_model_fmu("Lag", 2)
    cfg = tmp_path / "lag.yaml"
    cfg.write_text(lag_config(fmu, interface="model_exchange"))
    assert main(["validate", str(cfg)]) == 2
    assert capsys.readouterr().err.strip() == (
        f"error: {cfg}: components.lag.interface: Lag.fmu has no Model Exchange interface; "
        "it has Co-Simulation only"
    )


def test_missing_required_function(
    test_model_fmu: Callable[..., Path], tmp_path, capsys, monkeypatch
) -> None:
    fmu = test_model_fmu("Lag", 2)
    needed = [*loading.REQUIRED[(2, "co_simulation")], "fmi2GetFMUstate"]
    monkeypatch.setitem(loading.REQUIRED, (2, "co_simulation"), needed)
    cfg = tmp_path / "lag.yaml"
    cfg.write_text(lag_config(fmu))
    assert main(["run", str(cfg), "-o", str(tmp_path)]) == 2
    assert capsys.readouterr().err.strip() == (
        f"error: {fmu}: the binary lacks fmi2GetFMUstate (needed for co_simulation)"
    )


def without_binaries(fmu: Path, target: Path, keep_sources: bool, fake: str = "") -> Path:
    with zipfile.ZipFile(fmu) as src, zipfile.ZipFile(target, "w") as dst:
        for item in src.infolist():
            if item.filename.startswith("binaries/"):
                continue
            if item.filename.startswith("sources/") and not keep_sources:
                continue
            dst.writestr(item, src.read(item))
        if fake:
            dst.writestr(f"binaries/{fake}/Lag.dll", b"not a library")
    return target


@pytest.mark.parametrize("keep_sources", [True, False])
def test_no_binary_for_this_platform(
    test_model_fmu: Callable[..., Path], tmp_path, capsys, keep_sources: bool
) -> None:
    fmu = without_binaries(test_model_fmu("Lag", 2), tmp_path / "Lag.fmu", keep_sources, "win64")
    cfg = tmp_path / "lag.yaml"
    cfg.write_text(lag_config(fmu))
    assert main(["validate", str(cfg)]) == 2
    expected = f"error: {fmu}: no binary for this platform (linux64); it has binaries for: win64"
    if keep_sources:
        expected += f"; it ships sources: compile them with `fmrac-cosim compile {fmu}`"
    assert capsys.readouterr().err.strip() == expected


@pytest.mark.parametrize("version", [2, 3])
def test_compile_command_builds_the_shipped_sources(
    test_model_fmu: Callable[..., Path], tmp_path, capsys, version: int
) -> None:
    fmu = without_binaries(test_model_fmu("Lag", version), tmp_path / "Lag.fmu", True)
    assert main(["compile", str(fmu)]) == 0
    assert capsys.readouterr().out.strip() == str(fmu)
    cfg = tmp_path / "lag.yaml"
    cfg.write_text(lag_config(fmu))
    assert main(["run", str(cfg), "-o", str(tmp_path)]) == 0


def test_compile_without_sources_exits_2(test_model_fmu: Callable[..., Path], tmp_path, capsys):
    fmu = without_binaries(test_model_fmu("Lag", 2), tmp_path / "Lag.fmu", False)
    assert main(["compile", str(fmu)]) == 2
    assert capsys.readouterr().err.strip() == (f"error: {fmu}: the FMU ships no sources to compile")


def test_info_shows_interfaces_platforms_sources(test_model_fmu, tmp_path, capsys) -> None:
    assert main(["info", str(test_model_fmu("BouncingBall", 3))]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[0].startswith("BouncingBall  FMI 3.0  ME+CS  instantiationToken {")
    assert lines[1].startswith("platforms: x86_64-linux  sources: 7 files (`fmrac-cosim compile")
    assert any(line.split()[:4] == ["h", "output", "continuous", "Float64"] for line in lines)
    fmu = without_binaries(test_model_fmu("Lag", 2), tmp_path / "Lag.fmu", False)
    assert main(["info", str(fmu)]) == 0
    assert capsys.readouterr().out.splitlines()[1] == "platforms: none  sources: none"
