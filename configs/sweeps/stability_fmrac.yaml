# Stability map of the paper's gains (reading A) over the control period and the boundary
# layer delta: the tracking experiment, 10 s. Run: fmrac-cosim sweep configs/sweeps/stability_fmrac.yaml
name: stability_fmrac
start_time: 0.0
stop_time: 10.0
step_size: 5.0e-5
output_interval: 1.0e-3
algorithm: {type: gauss_seidel, order: [ctrl, robot, reference]}
components:
  robot:
    fmu: ../../fmus/TwoLinkRobot.fmu
    start_values: {coulomb: 0}
    solver: {method: rk4, substeps: 1}
  reference:
    type: reference_model
    parameters: {signal: tracking, substeps: 1}
  ctrl:
    type: fmrac
    parameters: {gains: A, delta: 0.1}
connections:
  - {from: robot.q1, to: ctrl.q1}
  - {from: robot.dq1, to: ctrl.dq1}
  - {from: robot.q2, to: ctrl.q2}
  - {from: robot.dq2, to: ctrl.dq2}
  - {from: reference.qm1, to: ctrl.qm1}
  - {from: reference.dqm1, to: ctrl.dqm1}
  - {from: reference.qm2, to: ctrl.qm2}
  - {from: reference.dqm2, to: ctrl.dqm2}
  - {from: reference.r1, to: ctrl.r1}
  - {from: reference.r2, to: ctrl.r2}
  - {from: ctrl.tau1, to: robot.tau1}
  - {from: ctrl.tau2, to: robot.tau2}
output:
  variables:
    - robot.q1
    - robot.dq1
    - robot.q2
    - robot.dq2
    - robot.m2_effective
    - reference.qm1
    - reference.dqm1
    - reference.qm2
    - reference.dqm2
    - reference.r1
    - reference.r2
    - ctrl.tau1
    - ctrl.tau2
    - ctrl.us1
    - ctrl.us2
    - ctrl.theta1_norm
    - ctrl.theta2_norm
sweep:
  parameters:
    step_size: [2.0e-5, 4.0e-5, 5.0e-5, 1.0e-4, 2.0e-4, 5.0e-4, 1.0e-3]
    ctrl.delta: [0.1, 0.3, 1.0, 3.0]
  windows: {steady: [5, 10]}
  metrics:
    - {name: rms_e1, kind: rms, signal: "reference.qm1 - robot.q1", window: steady}
    - {name: rms_e2, kind: rms, signal: "reference.qm2 - robot.q2", window: steady}
    - {name: max_tau2, kind: max_abs, signal: ctrl.tau2}
    - {name: t_div, kind: divergence_time}
