"""The ``sweep:`` section of a config: parameters, how they combine, and the metrics to collect.

::

    sweep:
      mode: grid                    # grid (default): the Cartesian product of the lists
      parameters:                   # list: the lists zipped (all of one length)
        step_size: [1.0e-4, 2.0e-4] # random: `samples` draws with `seed`
        ctrl.delta: {logspace: [0.05, 1.0, 5]}
      windows: {steady: [50, 100]}  # named time windows for the metrics
      metrics:
        - {name: rms_e1, kind: rms, signal: "reference.qm1 - robot.q1", window: steady}

A parameter key is anything ``--set`` accepts: ``component.variable`` or a top-level key.
Grid and list values: a list of values, ``{linspace: [start, stop, num]}`` or
``{logspace: [start, stop, num]}`` (start and stop are values, not exponents). Random values:
``{uniform: [low, high]}``, ``{loguniform: [low, high]}``, ``{normal: [mean, std]}`` or
``{choice: [a, b, ...]}``; each parameter draws from its own stream, seeded by ``seed`` and
its key, so adding a parameter or raising ``samples`` keeps the earlier draws.
"""

from __future__ import annotations

import hashlib
import math
import re
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..analysis.metrics import MetricSpec, parse_metrics, parse_window
from ..config.overrides import config_error, did_you_mean, show

MODES = ("grid", "list", "random")
DISTRIBUTIONS = ("uniform", "loguniform", "normal", "choice")
SPACES = ("linspace", "logspace")
MAX_POINTS = 100_000
_KEYS = ("mode", "parameters", "samples", "seed", "windows", "metrics")
_RESERVED = ("run_id", "status", "error", "end_time", "wall_time")  # summary columns
_PARAMETER = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*(\.[^=\s](?:[^=]*[^=\s])?)?$")


@dataclass(frozen=True)
class Distribution:
    """A random parameter: ``kind`` one of DISTRIBUTIONS with its ``args``."""

    kind: str
    args: tuple[Any, ...]

    def sample(self, rng: np.random.Generator, n: int) -> list[Any]:
        """``n`` draws (plain Python values)."""
        if self.kind == "choice":
            return [self.args[i] for i in rng.integers(0, len(self.args), size=n)]
        a, b = self.args
        if self.kind == "uniform":
            draws = rng.uniform(a, b, size=n)
        elif self.kind == "loguniform":
            draws = np.exp(rng.uniform(math.log(a), math.log(b), size=n))
        else:
            draws = rng.normal(a, b, size=n)
        return [float(x) for x in draws]


@dataclass(frozen=True)
class Parameter:
    """One swept key: its ``values`` (grid, list) or its ``distribution`` (random)."""

    key: str
    values: tuple[Any, ...] = ()
    distribution: Distribution | None = None


@dataclass(frozen=True)
class SweepSpec:
    """A parsed, validated ``sweep:`` section."""

    mode: str
    parameters: tuple[Parameter, ...]
    metrics: tuple[MetricSpec, ...] = ()
    samples: int = 0
    seed: int | None = None
    windows: Mapping[str, tuple[float, float]] = field(default_factory=dict)

    @property
    def keys(self) -> list[str]:
        return [p.key for p in self.parameters]

    @property
    def size(self) -> int:
        """The number of run points (before merging duplicates)."""
        if self.mode == "random":
            return self.samples
        if self.mode == "list":
            return len(self.parameters[0].values)
        return math.prod(len(p.values) for p in self.parameters)

    def rng(self, key: str) -> np.random.Generator:
        """The random stream of parameter ``key``: from ``seed`` and a stable hash of the key."""
        salt = int.from_bytes(hashlib.sha256(key.encode()).digest()[:8], "little")
        return np.random.default_rng([self.seed or 0, salt])


def parse_sweep(raw: Any, file: object = None, key: str = "sweep") -> SweepSpec:
    """The SweepSpec of a ``sweep:`` mapping; a ConfigError names the file, key and rule."""
    if not isinstance(raw, dict):
        problem = "expected a mapping with parameters (and metrics, mode, ...)"
        raise config_error(file, key, f"{problem}, got {show(raw)}")
    for extra in (k for k in raw if k not in _KEYS):
        raise config_error(file, f"{key}.{extra}", "unknown key" + did_you_mean(extra, _KEYS))
    mode = raw.get("mode", "grid")
    if mode not in MODES:
        close = did_you_mean(str(mode), MODES)
        problem = f"expected one of {', '.join(MODES)}, got {show(mode)}"
        raise config_error(file, f"{key}.mode", problem + (close if "did" in close else ""))
    samples, seed = _random_settings(raw, mode, file, key)
    windows = _windows(raw.get("windows", {}), file, f"{key}.windows")
    parameters = _parameters(raw.get("parameters"), mode, file, f"{key}.parameters")
    metrics = parse_metrics(raw.get("metrics", []), windows, file, f"{key}.metrics")
    clash = [m.name for m in metrics if m.name in _RESERVED]
    if clash:
        raise config_error(file, f"{key}.metrics", f"{clash[0]!r} is a summary column name")
    spec = SweepSpec(mode, parameters, metrics, samples, seed, windows)
    if spec.size > MAX_POINTS:
        problem = f"expected at most {MAX_POINTS} run points, got {spec.size}"
        raise config_error(file, f"{key}.parameters", problem)
    return spec


def _random_settings(raw: dict[str, Any], mode: str, file: object, key: str) -> tuple[int, Any]:
    if mode != "random":
        for name in ("samples", "seed"):
            if name in raw:
                raise config_error(file, f"{key}.{name}", f"only for mode random, not {mode}")
        return 0, None
    checks = (("samples", 1, "the number of draws"), ("seed", 0, "so the draws can be repeated"))
    for name, low, why in checks:
        value = raw.get(name)
        if not isinstance(value, int) or isinstance(value, bool) or value < low:
            problem = "required key missing" if value is None else f"got {show(value)}"
            raise config_error(
                file, f"{key}.{name}", f"{problem}; expected an integer >= {low} ({why})"
            )
    return raw["samples"], raw["seed"]


def _windows(raw: Any, file: object, key: str) -> dict[str, tuple[float, float]]:
    if not isinstance(raw, dict):
        raise config_error(file, key, f"expected a mapping of name: [t0, t1], got {show(raw)}")
    windows: dict[str, tuple[float, float]] = {}
    for name, value in raw.items():
        where = f"{key}.{name}"
        if value is None or isinstance(value, str):
            problem = f"expected a window [t0, t1] with t0 < t1, got {show(value)}"
            raise config_error(file, where, problem)
        window = parse_window(value, {}, file, where)
        assert window is not None
        windows[str(name)] = window
    return windows


def _parameters(raw: Any, mode: str, file: object, key: str) -> tuple[Parameter, ...]:
    if not isinstance(raw, dict) or not raw:
        problem = "required key missing" if raw is None else f"got {show(raw)}"
        expected = "a non-empty mapping of 'component.variable' or top-level key: values"
        raise config_error(file, key, f"{problem}; expected {expected}")
    parameters = []
    for name, value in raw.items():
        where = f"{key}.{name}"
        if not isinstance(name, str) or not _PARAMETER.match(name) or name == "sweep":
            expected = "'component.variable' or a top-level key such as step_size"
            raise config_error(file, where, f"invalid parameter name; expected {expected}")
        if mode == "random":
            parameters.append(Parameter(name, distribution=_distribution(value, file, where)))
        else:
            parameters.append(Parameter(name, values=_values(value, file, where)))
    if mode == "list":
        _check_lengths(parameters, file, key)
    return tuple(parameters)


def _check_lengths(parameters: list[Parameter], file: object, key: str) -> None:
    first = parameters[0]
    for p in parameters[1:]:
        if len(p.values) != len(first.values):
            expected = f"{len(first.values)} values (as many as {first.key}, mode list zips them)"
            raise config_error(file, f"{key}.{p.key}", f"expected {expected}, got {len(p.values)}")


def _values(raw: Any, file: object, key: str) -> tuple[Any, ...]:
    """A grid's or list's values: a non-empty list, or linspace / logspace."""
    if isinstance(raw, list) and raw:
        return tuple(raw)
    if isinstance(raw, dict) and len(raw) == 1 and next(iter(raw)) in SPACES:
        ((space, args),) = raw.items()
        return _space(space, args, file, f"{key}.{space}")
    expected = "a non-empty list of values, {linspace: [start, stop, num]} or {logspace: ...}"
    raise config_error(file, key, f"expected {expected}, got {show(raw)}")


def _space(space: str, args: Any, file: object, key: str) -> tuple[float, ...]:
    ok = isinstance(args, list) and len(args) == 3 and all(_finite(a) for a in args[:2])
    ok = ok and isinstance(args[2], int) and not isinstance(args[2], bool) and args[2] >= 1
    if ok and space == "logspace":
        ok = args[0] > 0 and args[1] > 0
    if not ok:
        sign = "> 0 " if space == "logspace" else ""
        expected = f"[start, stop, num] with finite start and stop {sign}and an integer num >= 1"
        raise config_error(file, key, f"expected {expected}, got {show(args)}")
    make = np.linspace if space == "linspace" else np.geomspace
    return tuple(float(f"{x:.12g}") for x in make(args[0], args[1], args[2]))


def _distribution(raw: Any, file: object, key: str) -> Distribution:
    if not (isinstance(raw, dict) and len(raw) == 1 and next(iter(raw)) in DISTRIBUTIONS):
        expected = "one of {uniform: [low, high]}, {loguniform: [low, high]}, "
        expected += "{normal: [mean, std]}, {choice: [values]}"
        raise config_error(file, key, f"expected {expected}, got {show(raw)}")
    ((kind, args),) = raw.items()
    key = f"{key}.{kind}"
    if kind == "choice":
        if not isinstance(args, list) or not args:
            raise config_error(file, key, f"expected a non-empty list of values, got {show(args)}")
        return Distribution(kind, tuple(args))
    pair = isinstance(args, list) and len(args) == 2 and all(_finite(a) for a in args)
    rules = {
        "uniform": ("[low, high] with low < high", lambda a, b: a < b),
        "loguniform": ("[low, high] with 0 < low < high", lambda a, b: 0 < a < b),
        "normal": ("[mean, std] with std > 0", lambda a, b: b > 0),
    }
    expected, rule = rules[kind]
    if not pair or not rule(*args):
        raise config_error(file, key, f"expected {expected}, got {show(args)}")
    return Distribution(kind, (float(args[0]), float(args[1])))


def _finite(value: Any) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)
