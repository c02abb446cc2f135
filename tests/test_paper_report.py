"""The paper report's metrics and verdicts, on synthetic results (no simulation)."""

from __future__ import annotations

import numpy as np
import pytest

from fmrac_cosim.paper.report import verdicts, window_rows

T = np.linspace(0.0, 100.0, 100_001)
COMPLETED = {
    f"{e}_{c}": "completed" for e in ("tracking", "payload", "step") for c in ("fmrac", "rac")
}


def synthetic(e1, e2, tau=(10.0, 5.0)):
    """A result whose position errors are e1(t), e2(t) and whose torques are constant."""
    zero = np.zeros_like(T)
    return {
        "time": T,
        "reference.qm1": e1(T),
        "robot.q1": zero,
        "reference.qm2": e2(T),
        "robot.q2": zero,
        "reference.dqm1": zero,
        "robot.dq1": zero,
        "reference.dqm2": zero,
        "robot.dq2": zero,
        "ctrl.tau1": np.full_like(T, tau[0]),
        "ctrl.tau2": np.full_like(T, tau[1]),
    }


def const(value):
    return lambda t: np.full_like(t, value)


def test_window_rows_compute_rms_and_max_by_hand():
    res = synthetic(lambda t: np.where(t < 5, 3.0, 0.0), const(-2.0))
    rows = window_rows("s", "tracking", "fmrac", res)
    by = {(r.window, r.signal): r for r in rows}
    assert by[("transient 0-5 s", "e_q1")].max_abs == 3.0
    assert by[("steady 5-20 s", "e_q1")].rms == 0.0
    assert by[("steady 5-20 s", "e_q2")].rms == pytest.approx(2.0)
    assert by[("whole run", "tau1")].max_abs == 10.0


def rows_for(fmrac_err, rac_err, payload_jump):
    rows = []
    for ctrl, err in (("fmrac", fmrac_err), ("rac", rac_err)):
        for exp in ("tracking", "step"):
            rows += window_rows("s", exp, ctrl, synthetic(const(err[0]), const(err[1])))
        jump = payload_jump[ctrl]
        rows += window_rows(
            "s",
            "payload",
            ctrl,
            synthetic(
                lambda t, j=jump[0]: np.where(t > 50, j, 0.01),
                lambda t, j=jump[1]: np.where(t > 50, j, 0.01),
            ),
        )
    return rows


def test_claims_hold_when_the_fmrac_is_better():
    rows = rows_for((0.001, 0.001), (0.002, 0.002), {"fmrac": (0.02, 0.02), "rac": (0.1, 0.3)})
    judged = verdicts(rows, "s", COMPLETED)
    assert [v.holds for v in judged] == [True, True, True, True]


def test_claims_fail_when_the_fmrac_is_worse():
    rows = rows_for((0.01, 0.001), (0.002, 0.002), {"fmrac": (0.2, 0.3), "rac": (0.1, 0.1)})
    tracking, efforts, payload, step = verdicts(rows, "s", COMPLETED)
    assert tracking.holds is False and "FMRAC 0.01, 0.001" in tracking.evidence
    assert payload.holds is False and step.holds is False
    assert efforts.holds is True  # equal torques


def test_a_failed_run_is_not_judged():
    rows = rows_for((0.001, 0.001), (0.002, 0.002), {"fmrac": (0.02, 0.02), "rac": (0.1, 0.3)})
    status = dict(COMPLETED, step_rac="diverged")
    step = verdicts(rows, "s", status)[3]
    assert step.holds is None and "step_rac: diverged" in step.evidence
