"""Master algorithm and execution, with mock slaves (no FMU, milliseconds)."""

from __future__ import annotations

import math
import os
import signal

import numpy as np
import pytest
from fmpy.util import read_csv

from fmrac_cosim.config.model import VariableRef
from fmrac_cosim.master.algorithm import make_algorithm
from fmrac_cosim.master.execution import Action, Execution, TimeGrid
from fmrac_cosim.master.system import System
from fmrac_cosim.observers import CsvWriter, MetadataWriter, Recorder

from mocks import MockSlave


def ref(text: str) -> VariableRef:
    return VariableRef.parse(text)


def run(
    slaves,
    connections,
    recorded,
    *,
    h=0.1,
    n=5,
    every=1,
    algorithm="gauss_seidel",
    order=None,
    actions=(),
    observers=(),
    bound=math.inf,
):
    system = System({s.name: s for s in slaves})
    system.resolve([(ref(a), ref(b)) for a, b in connections], [ref(r) for r in recorded])
    algo = make_algorithm(algorithm, system, order or [s.name for s in slaves])
    recorder = Recorder()
    grid = TimeGrid(0.0, n * h, h, n, every)
    outcome = Execution(system, algo, grid, [recorder, *observers], actions, bound).run()
    return outcome, recorder.result()


def clock_and_hold():
    """plant: clock y(t_k+1) = t_k+1; ctrl: u = sample of plant.y; act: z = the u it received."""
    plant = MockSlave("plant", outputs=["y"], step=lambda t, dt, u: [t + dt])
    ctrl = MockSlave("ctrl", inputs=["x"], outputs=["u"], step=lambda t, dt, u: [u[0]])
    act = MockSlave("act", inputs=["u"], outputs=["z"], step=lambda t, dt, u: [u[0]])
    conns = [("plant.y", "ctrl.x"), ("ctrl.u", "act.u")]
    return [ctrl, act, plant], conns, ["plant.y", "ctrl.u", "act.z"]


def test_gauss_seidel_samples_at_tk_and_holds_over_the_step():
    slaves, conns, rec = clock_and_hold()
    outcome, res = run(slaves, conns, rec, h=0.1, n=5)
    assert outcome.ok
    t = res.time
    # ctrl samples the clock at t_k; act receives it in the same step (zero-order hold)
    np.testing.assert_allclose(res["ctrl.u"][1:], t[:-1], atol=1e-15)
    np.testing.assert_allclose(res["act.z"][1:], t[:-1], atol=1e-15)


def test_jacobi_delays_the_controller_output_by_one_period():
    slaves, conns, rec = clock_and_hold()
    outcome, res = run(slaves, conns, rec, h=0.1, n=5, algorithm="jacobi")
    assert outcome.ok
    t = res.time
    np.testing.assert_allclose(res["ctrl.u"][1:], t[:-1], atol=1e-15)
    # act sees ctrl's output of the previous communication point: one period later
    np.testing.assert_allclose(res["act.z"][2:], t[:-2], atol=1e-15)
    assert res["act.z"][1] == 0.0


def test_gauss_seidel_order_decides_who_sees_what():
    slaves, conns, rec = clock_and_hold()
    # plant first: ctrl now sees the clock already advanced to t_k+1
    outcome, res = run(slaves, conns, rec, order=["plant", "ctrl", "act"])
    np.testing.assert_allclose(res["ctrl.u"][1:], res.time[1:], atol=1e-15)


def test_integer_time_a_100_s_run_ends_at_exactly_100():
    clock = MockSlave("c", outputs=["y"], step=lambda t, dt, u: [t])
    outcome, res = run([clock], [], ["c.y"], h=0.001, n=100_000)
    assert outcome.ok and outcome.end_time == 100.0
    assert len(res.time) == 100_001
    assert res.time[-1] == 100.0
    k = np.arange(100_001)
    np.testing.assert_array_equal(res.time[:-1], 0.0 + k[:-1] * 0.001)


def test_output_decimation_records_every_nth_point():
    clock = MockSlave("c", outputs=["y"], step=lambda t, dt, u: [t + dt])
    outcome, res = run([clock], [], ["c.y"], h=0.001, n=100, every=10)
    assert len(res.time) == 11
    np.testing.assert_allclose(res.time, np.linspace(0, 0.1, 11), atol=1e-15)
    np.testing.assert_allclose(res["c.y"], res.time, atol=1e-15)


def test_events_apply_before_the_step_at_their_time():
    src = MockSlave("s", inputs=["level"], outputs=["y"], step=lambda t, dt, u: [u[0]])
    actions = [Action(3, "s", "level", 5.0)]
    outcome, res = run([src], [], ["s.y"], h=0.1, n=6, actions=actions)
    # the step starting at t_3 = 0.3 sees the new level; its output appears at t = 0.4
    np.testing.assert_array_equal(res["s.y"], [0, 0, 0, 0, 5, 5, 5])


def test_unconnected_inputs_keep_their_start_values():
    s = MockSlave("s", inputs=["a", "b"], outputs=["y"], step=lambda t, dt, u: [u[0] + 10 * u[1]])
    s.set_parameter("b", 2.0)
    src = MockSlave("src", outputs=["v"], step=lambda t, dt, u: [1.0], initial=[1.0])
    outcome, res = run([src, s], [("src.v", "s.a")], ["s.y"], n=3)
    np.testing.assert_array_equal(res["s.y"][1:], [21.0, 21.0, 21.0])


def test_nan_stops_the_run_as_diverged_and_keeps_the_rows():
    bad = MockSlave("bad", outputs=["y"], step=lambda t, dt, u: [math.nan if t >= 0.25 else t])
    outcome, res = run([bad], [], ["bad.y"], h=0.1, n=10)
    assert outcome.status == "diverged"
    assert "diverged at t = 0.4 s" in outcome.message and "bad.y" in outcome.message
    # every finite row is kept, and the row that shows the NaN closes the record
    np.testing.assert_allclose(res.time, [0, 0.1, 0.2, 0.3, 0.4], atol=1e-15)
    assert np.isnan(res["bad.y"][-1]) and np.all(np.isfinite(res["bad.y"][:-1]))


def test_a_signal_beyond_the_bound_stops_the_run():
    grow = MockSlave("g", outputs=["y"], step=lambda t, dt, u: [10 ** (10 * t)])
    outcome, res = run([grow], [], ["g.y"], h=0.1, n=10, bound=1e6)
    assert outcome.status == "diverged" and "exceeds the bound" in outcome.message


def test_a_failing_slave_is_named_and_every_slave_is_ended():
    def boom(t, dt, u):
        if t > 0.15:
            raise ZeroDivisionError("oops")
        return [0.0]

    a = MockSlave("a", step=boom)
    b = MockSlave("b")
    outcome, res = run([a, b], [], ["a.y"], h=0.1, n=5)
    assert outcome.status == "failed"
    assert "component 'a' raised ZeroDivisionError: oops" in outcome.message
    assert a.calls[-1][0] == "end" and b.calls[-1][0] == "end"
    assert len(res.time) == 3


def test_csv_round_trips_through_fmpy_read_csv(tmp_path):
    clock = MockSlave("c", outputs=["y"], step=lambda t, dt, u: [math.pi * (t + dt)])
    path = tmp_path / "run.csv"
    outcome, res = run([clock], [], ["c.y"], h=0.1, n=7, observers=[CsvWriter(path)])
    data = read_csv(str(path))
    assert data.dtype.names == ("time", "c.y")
    np.testing.assert_array_equal(data["time"], res.time)
    np.testing.assert_array_equal(data["c.y"], res["c.y"])  # full precision: bit-identical


def test_sigint_ends_the_run_cleanly_and_the_files_say_so(tmp_path):
    def interrupt(t, dt, u):
        if abs(t - 0.3) < 1e-9:
            os.kill(os.getpid(), signal.SIGINT)
        return [t]

    s = MockSlave("s", step=interrupt)
    csv, meta = tmp_path / "r.csv", tmp_path / "r.meta.yaml"
    outcome, res = run(
        [s], [], ["s.y"], h=0.1, n=100, observers=[CsvWriter(csv), MetadataWriter(meta)]
    )
    assert outcome.status == "interrupted" and "SIGINT" in outcome.message
    assert outcome.end_time == pytest.approx(0.4)
    assert len(read_csv(str(csv))) == 5
    assert "status: interrupted" in meta.read_text()
