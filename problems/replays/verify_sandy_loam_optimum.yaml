# The sandy_loam optimum of maarco_design at its optimum payload (SF = 1.2): the substrate must hold, and the
# steady state must equal the closed forms of docs/model.md §3.
description: "sandy_loam optimum at the optimum payload, speed control to 0.2 m/s"
problem: ../maarco_design.yaml
substrate: sandy_loam
design: {from_optimize: ../../results/optimize/maarco_design/optimize.json}
payload: optimum
motors:
  both: {mode: speed, speed: 0.2 m/s, kp: 0.5 N m s, ki: 2 N m, torque_limit: 5 N m, ramp_time: 5 s, feedforward: steady}
heading: {kp: 0.5 m/s, kd: 0.1 m}       # hold beta = 0: a straight run is unstable in yaw without it (docs/replay.md)
duration: 30 s
output_interval: 0.05 s
tolerances: {relative: 1e-10, absolute: 1e-12}
expect: stick
