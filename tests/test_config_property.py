"""Property: whatever the YAML, ``load_config`` returns a RunConfig or raises ConfigError."""

from __future__ import annotations

import copy
import datetime
import math
from pathlib import Path
from typing import Any

import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from fmrac_cosim.config.loader import config_from_dict, load_config
from fmrac_cosim.config.model import RunConfig
from fmrac_cosim.errors import ConfigError

SETTINGS = settings(
    max_examples=200, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)

VALID: dict[str, Any] = {
    "name": "prop",
    "start_time": 0.0,
    "stop_time": 1.0,
    "step_size": 0.01,
    "output_interval": 0.02,
    "algorithm": {"type": "jacobi", "order": ["ctrl", "robot"]},
    "divergence_bound": 1e6,
    "components": {
        "robot": {
            "fmu": "robot.fmu",
            "start_values": {"m": 3.0, "flag": True},
            "solver": {"method": "rk4", "substeps": 2, "rtol": 1e-6},
            "interface": "model_exchange",
        },
        "ctrl": {"type": "fmrac", "parameters": {"gains": [1, 2], "nested": {"a": "b"}}},
    },
    "connections": [{"from": "ctrl.tau", "to": "robot.tau"}],
    "events": [{"time": 0.5, "set": {"robot.u": 1.0}}],
    "output": {"variables": ["robot.q", "ctrl.tau"]},
}

KEYS = st.sampled_from(["fmu", "type", "time", "set", "from", "to", "x", "stop_time", "a.b", ""])
SCALARS = (
    st.none()
    | st.booleans()
    | st.integers(min_value=-(10**400), max_value=10**400)
    | st.floats()
    | st.text(max_size=12)
    | st.sampled_from(["robot.q", "ctrl", "rk4", "jacobi", "robot.fmu", "1e-4", "ctrl.tau"])
    | st.dates()
)
VALUES = st.recursive(
    SCALARS,
    lambda inner: st.lists(inner, max_size=3) | st.dictionaries(KEYS | st.text(max_size=5), inner),
    max_leaves=8,
)
YAML_TEXT = st.text(alphabet=st.sampled_from(list(" \n\t:-[]{},#&*!|>'\"%@`?abcz019.e_")))


@pytest.fixture(scope="module")
def folder(tmp_path_factory: pytest.TempPathFactory) -> Path:
    folder = tmp_path_factory.mktemp("prop")
    (folder / "robot.fmu").write_bytes(b"PK")
    return folder


def _check(outcome: Any) -> None:
    """A RunConfig that is consistent, or a one-line ConfigError."""
    if isinstance(outcome, ConfigError):
        assert str(outcome) and "\n" not in str(outcome) and outcome.exit_code == 2
        return
    assert isinstance(outcome, RunConfig)
    assert outcome.stop_time > outcome.start_time and outcome.n_steps >= 1
    assert outcome.output_every >= 1 and math.isfinite(outcome.step_size)
    assert sorted(outcome.algorithm.order) == sorted(outcome.components)
    assert [e.time for e in outcome.events] == sorted(e.time for e in outcome.events)
    assert yaml.safe_load(yaml.safe_dump(outcome.raw)) is not None


def _load(folder: Path, text: str, overrides: list[str] | tuple[str, ...] = ()) -> Any:
    path = folder / "config.yaml"
    path.write_text(text, encoding="utf-8")
    try:
        return load_config(path, overrides)
    except ConfigError as error:
        return error


def test_the_valid_document_is_valid(folder: Path) -> None:
    config = _load(folder, yaml.safe_dump(VALID))
    assert isinstance(config, RunConfig) and config.algorithm.type == "jacobi"


@SETTINGS
@given(text=st.text() | YAML_TEXT)
def test_arbitrary_text(folder: Path, text: str) -> None:
    _check(_load(folder, text))


@SETTINGS
@given(document=VALUES)
def test_arbitrary_yaml_documents(folder: Path, document: Any) -> None:
    _check(_load(folder, yaml.safe_dump(document)))


def _paths(node: Any, prefix: tuple[Any, ...] = ()) -> list[tuple[Any, ...]]:
    """Every key path into ``node`` (mapping keys and list indices)."""
    items = (
        node.items()
        if isinstance(node, dict)
        else enumerate(node)
        if isinstance(node, list)
        else ()
    )
    paths = []
    for key, child in items:
        paths.append((*prefix, key))
        paths.extend(_paths(child, (*prefix, key)))
    return paths


ALL_PATHS = _paths(VALID)


@st.composite
def mutations(draw: st.DrawFn) -> dict[str, Any]:
    """VALID with a few keys deleted, values replaced or random keys inserted."""
    document = copy.deepcopy(VALID)
    for _ in range(draw(st.integers(1, 3))):
        path = draw(st.sampled_from(ALL_PATHS))
        parent: Any = document
        try:
            for key in path[:-1]:
                parent = parent[key]
            parent[path[-1]]
        except (KeyError, IndexError, TypeError):
            continue  # an earlier mutation removed or replaced this path
        if not isinstance(parent, (dict, list)):
            continue  # replaced by a string, which indexes but cannot be mutated
        action = draw(st.sampled_from(["delete", "replace", "insert"]))
        if action == "delete":
            del parent[path[-1]]
        elif action == "replace":
            parent[path[-1]] = draw(VALUES)
        elif isinstance(parent, dict):
            parent[draw(KEYS | st.text(max_size=6))] = draw(VALUES)
    return document


@SETTINGS
@given(document=mutations())
def test_mutated_valid_configs_through_yaml(folder: Path, document: dict[str, Any]) -> None:
    _check(_load(folder, yaml.safe_dump(document, sort_keys=False)))


@SETTINGS
@given(document=mutations())
def test_mutated_valid_configs_in_code(folder: Path, document: dict[str, Any]) -> None:
    before = copy.deepcopy(document)
    try:
        outcome: Any = config_from_dict(document, source=folder / "code.yaml")
    except ConfigError as error:
        outcome = error
    _check(outcome)
    assert document == before  # never mutated


ITEMS = st.text(max_size=20) | st.builds(
    "{}={}".format,
    st.sampled_from(
        [
            "stop_time",
            "step_size",
            "name",
            "robot.m",
            "ctrl.gains",
            "algorithm.type",
            "output.variables",
            "robot",
            "x.y",
            "components",
            "events",
        ]
    ),
    st.text(alphabet=st.sampled_from(list("[]{},:'\"1e-4 .abtrue")), max_size=10),
)


@SETTINGS
@given(overrides=st.lists(ITEMS, max_size=3))
def test_arbitrary_overrides(folder: Path, overrides: list[str]) -> None:
    _check(_load(folder, yaml.safe_dump(VALID), overrides))


def test_dates_and_huge_numbers_are_config_errors(folder: Path) -> None:
    for value in (datetime.date(2020, 1, 1), 10**400, -(10**400), float("nan")):
        document = copy.deepcopy(VALID) | {"stop_time": value}
        outcome = _load(folder, yaml.safe_dump(document))
        assert isinstance(outcome, ConfigError) and str(outcome).startswith(
            f"{folder / 'config.yaml'}: stop_time: expected a"
        )
