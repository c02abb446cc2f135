"""TypedAccess over every FMI 3 type and array elements, against a fake library (no FMU)."""

from __future__ import annotations

import numpy as np
import pytest

from fmrac_cosim.fmi.typed import TypedAccess, exchangeable


class FakeFmi3:
    """Stands in for an FmuInstance: raw get/set functions over a dict of value lists."""

    fmi_version = 3
    component = None

    def __init__(self, store: dict[int, list]) -> None:
        self.store, self.calls = store, []

    def raw(self, name: str):  # noqa: ANN201
        def get(c, vrs, nvr, buf, n_values):  # noqa: ANN001
            values = [v for vr in list(vrs)[:nvr] for v in self.store[vr]]
            assert len(values) == n_values == len(buf)
            buf[:] = values
            self.calls.append(name)
            return 0

        def set_(c, vrs, nvr, buf, n_values):  # noqa: ANN001
            j = 0
            for vr in list(vrs)[:nvr]:
                n = len(self.store[vr])
                self.store[vr] = list(buf[j : j + n])
                j += n
            assert j == n_values
            self.calls.append(name)
            return 0

        return get if "Get" in name else set_

    def check(self, status: int, function: str) -> None:
        assert status == 0, function


def test_mixed_types_round_trip() -> None:
    store = {1: [1.5], 2: [-7], 3: [40000], 4: [True], 5: [2**40], 6: [0.25]}
    types = ["Float32", "Int8", "UInt16", "Boolean", "Int64", "Float32"]
    fake = FakeFmi3(store)
    access = TypedAccess(fake, types, [1, 2, 3, 4, 5, 6])  # type: ignore[arg-type]
    np.testing.assert_array_equal(access.get(), [1.5, -7, 40000, 1.0, 2.0**40, 0.25])
    access.set(np.array([3.25, 12.0, 7.0, 0.0, 5.0, -1.0]))
    assert store == {1: [3.25], 2: [12], 3: [7], 4: [False], 5: [5], 6: [-1.0]}
    # one call per FMI type, Float32 variables together
    assert fake.calls.count("fmi3GetFloat32") == 1 and fake.calls.count("fmi3SetInt8") == 1


def test_array_elements_are_read_modify_written() -> None:
    store = {7: [1.0, 2.0, 3.0], 8: [10, 20]}
    fake = FakeFmi3(store)
    access = TypedAccess(  # u[3], v[1], u[1] of arrays u (vr 7, 3 values) and v (vr 8, Int32)
        fake, ["Float64", "Int32", "Float64"], [7, 8, 7], [2, 0, 0], [3, 2, 3]
    )  # type: ignore[arg-type]
    np.testing.assert_array_equal(access.get(), [3.0, 10.0, 1.0])
    access.set(np.array([30.0, -1.0, 11.0]))
    assert store == {7: [11.0, 2.0, 30.0], 8: [-1, 20]}  # untouched elements kept


@pytest.mark.parametrize(
    "version, name, ok",
    [(2, "Real", True), (2, "Enumeration", True), (2, "String", False), (3, "UInt64", True),
     (3, "Binary", False), (3, "Clock", False), (3, "String", False)],
)  # fmt: skip
def test_exchangeable_types(version: int, name: str, ok: bool) -> None:
    assert exchangeable(version, name) is ok


def test_a_failed_call_is_named_by_its_fmi_function() -> None:
    class Failing(FakeFmi3):
        def raw(self, name: str):  # noqa: ANN201
            return lambda *args: 3 if "SetInt8" in name else 0

        def check(self, status: int, function: str) -> None:
            self.calls.append((status, function))

    fake = Failing({1: [0.5], 2: [1]})
    access = TypedAccess(fake, ["Float64", "Int8"], [1, 2])  # type: ignore[arg-type]
    access.set(np.array([1.0, 2.0]))
    assert fake.calls == [(0, "fmi3SetFloat64"), (3, "fmi3SetInt8")]
    access.get()
    assert fake.calls[2:] == [(0, "fmi3GetFloat64"), (0, "fmi3GetInt8")]
