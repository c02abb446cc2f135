# Example run config (tests copy it next to a stand-in ../fmus/TwoLinkRobot.fmu).
name: payload_fmrac
start_time: 0.0
stop_time: 100.0
step_size: 0.001
output_interval: 0.01
algorithm: {type: gauss_seidel, order: [ctrl, robot, reference]}
divergence_bound: 1.0e6
components:
  robot:
    fmu: ../fmus/TwoLinkRobot.fmu
    start_values: {payload_mass: 3.0, payload_time: 50.0}
    solver: {method: rk4, substeps: 4}
    interface: model_exchange
  reference:
    type: reference_model
    parameters: {omega: [7, 7], zeta: 1.0}
  ctrl:
    type: fmrac
    parameters: {gains: A, delta: 0.1, fuzzy: {sets: 3, width: [0.5, 0.5]}}
connections:
  - {from: ctrl.tau1, to: robot.tau1}
  - {from: ctrl.tau2, to: robot.tau2}
  - {from: robot.q1, to: ctrl.q1}
  - {from: reference.qm1, to: ctrl.qm1}
events:
  - {time: 50.0, set: {robot.joint1.phi: 1.0}}
  - time: 10.0
    set:
      robot.torque[1]: 0.5
output:
  variables: [robot.q1, ctrl.tau1, reference.qm1]
