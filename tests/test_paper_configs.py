"""The shipped paper configs: all valid; at an unstable period they stop clearly, data kept."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml
from fmpy.util import read_csv

from fmrac_cosim.cli import main
from fmrac_cosim.config.loader import load_config

CONFIGS = sorted((Path(__file__).parents[1] / "configs").glob("*/*.yaml"))


@pytest.mark.parametrize("path", CONFIGS, ids=lambda p: f"{p.parent.name}/{p.stem}")
def test_every_shipped_config_loads(path):
    config = load_config(path)
    assert config.components and config.n_steps > 0


@pytest.mark.integration
def test_literal_gains_at_1_ms_stop_with_a_clear_divergence_and_keep_the_csv(
    tmp_path, capsys, robot_fmu2
):
    cfg = Path(__file__).parents[1] / "configs" / "paper" / "tracking_fmrac.yaml"
    code = main(
        ["run", str(cfg), "-o", str(tmp_path), "--set", "step_size=1e-3", "--set", "stop_time=3"]
    )
    err = capsys.readouterr().err.strip()
    assert code == 1 and len(err.splitlines()) == 1
    assert "tracking_fmrac: diverged at t = " in err
    assert "is not finite" in err or "exceeds the bound" in err
    t_div = float(err.split("diverged at t = ")[1].split(" s")[0])
    assert 0.1 < t_div < 3.0
    data = read_csv(str(tmp_path / "tracking_fmrac.csv"))
    assert data["time"][-1] == pytest.approx(t_div)  # every row up to the failure is kept
    assert len(data) > 50
    meta = yaml.safe_load((tmp_path / "tracking_fmrac.meta.yaml").read_text())
    assert meta["status"] == "diverged" and meta["end_time"] == pytest.approx(t_div)
