"""The fast path (fmrac_cosim.fast) against the generic path on the robot FMU.

Short FMRAC and RAC runs at 1 kHz with the payload's time event inside the horizon, for sign
(stick-slip, state events) and tanh friction: every recorded column agrees to 1e-12 (in
memory and in the CSV files). The first run compiles the kernels (about 15 s cold; numba's
cache makes later runs fast).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from fmpy.util import read_csv

pytest.importorskip("numba")

from fmrac_cosim.config.loader import load_config  # noqa: E402
from fmrac_cosim.fast import FastPathUnsupported, run_fast  # noqa: E402
from fmrac_cosim.fast.control import einsum_sum15  # noqa: E402
from fmrac_cosim.runner import run_config  # noqa: E402

CONFIGS = Path(__file__).resolve().parents[1] / "configs" / "1khz"
SHORT = ["stop_time=1.5", "robot.payload_time=0.7"]


def _max_difference(a: dict[str, np.ndarray], b: dict[str, np.ndarray]) -> float:
    return max(float(np.max(np.abs(a[name] - b[name]))) for name in b)


@pytest.mark.parametrize(
    ("config", "coulomb"),
    [("payload_fmrac.yaml", 0), ("payload_fmrac.yaml", 2), ("payload_rac.yaml", 0)],
)
def test_fast_and_generic_paths_agree(tmp_path: Path, config: str, coulomb: int) -> None:
    cfg = load_config(CONFIGS / config, [*SHORT, f"robot.coulomb={coulomb}"])
    generic = run_config(cfg, tmp_path / "generic", progress=False, path="generic")
    fast = run_fast(cfg, tmp_path / "fast", progress=False)
    assert generic.outcome.ok and fast.outcome.ok, fast.outcome.message
    assert generic.path == "generic" and "path: generic" in Path(generic.metadata).read_text()
    assert fast.path == "fast" and fast.n_events >= 1  # the payload's time event at least
    assert fast.outcome.steps_done == generic.outcome.steps_done == cfg.n_steps
    np.testing.assert_array_equal(fast.result.time, generic.result.time)
    assert set(fast.result.outputs) == set(generic.result.outputs)
    assert _max_difference(fast.result.outputs, generic.result.outputs) <= 1e-12
    g, f = read_csv(str(generic.csv)), read_csv(str(fast.csv))
    assert f.dtype.names == g.dtype.names and len(f) == len(g) == cfg.n_steps + 1
    names = g.dtype.names
    assert _max_difference({n: f[n] for n in names}, {n: g[n] for n in names}) <= 1e-12
    assert "path: fast" in Path(fast.metadata).read_text()
    assert fast.result["robot.m2_effective"][-1] == 4.0  # the payload's time event happened


def test_divergence_is_reported_like_the_generic_path(tmp_path: Path) -> None:
    cfg = load_config(CONFIGS / "payload_fmrac.yaml", ["stop_time=0.5", "divergence_bound=1.0"])
    generic = run_config(cfg, None, progress=False, path="generic")
    fast = run_fast(cfg, None, progress=False)
    assert generic.path == "generic" and fast.path == "fast"
    assert generic.outcome.status == fast.outcome.status == "diverged"
    assert generic.outcome.message == fast.outcome.message  # the same time and signal
    assert fast.outcome.end_time == pytest.approx(generic.outcome.end_time, abs=cfg.step_size)


def test_unsupported_configs_raise_before_writing(tmp_path: Path) -> None:
    cfg = load_config(CONFIGS / "payload_fmrac.yaml", ["stop_time=0.1", "algorithm.type=jacobi"])
    with pytest.raises(FastPathUnsupported, match="Gauss-Seidel"):
        run_fast(cfg, tmp_path, progress=False)
    assert not list(tmp_path.iterdir())
    assert issubclass(FastPathUnsupported, NotImplementedError)


def test_einsum_order_is_numpy_s() -> None:
    rng = np.random.default_rng(6)
    for _ in range(200):
        a, b = rng.standard_normal((2, 2, 3, 5))
        expected = np.einsum("ijk,ijk->i", a, b)
        got = [einsum_sum15((a[i] * b[i]).ravel()) for i in range(2)]
        assert got == expected.tolist()
