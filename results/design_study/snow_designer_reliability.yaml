# Written by scripts/design_study.py from problems/snow_designer.yaml (do not edit): the same rover designed for
# P(U <= 1) >= 0.95 on the scatter of the design study (docs/design-study.md, 4.), SF 1,
# the substrate file named by its path from here.
name: snow_designer_reliability
description: "snow_designer with P(U <= 1) >= 0.95 over the scatter of the design study in place of SF 1.2"
substrates: [../../problems/substrates/snow.yaml]

rover:
  payload: 5 kg
  half_track: 0.22 m
  yaw_inertia: 0.8 kg m^2

drive:
  ballast_diameter: 110 mm
  blade_height: 12 mm
  pitch_angle: 10 deg
  length: 0.3 m
  inertia: 0.004 kg m^2
  sinkage: 16.5 mm
  mass_model: shell
  shell_thickness: 2.5 mm
  blade_thickness: 2 mm
  material_density: 950 kg/m^3
  fittings_mass: 1.6 kg

contact:
  mu_drive: 0.35
  mu_substrate: 0.2

model:
  pitch_mode: fixed_angle
  sinkage_reference: ballast
  load_sharing: distributed
  failure_criterion: paper

optimize:
  variables:
    drive.ballast_diameter: [40 mm, 250 mm]
    drive.blade_height: [5 mm, 40 mm]
    drive.pitch_angle: [6 deg, 20 deg]
  payload: [0 kg, 200 kg]
  safety_factor: 1
  motor_torque_max: 3 N m
  envelope_max: 185 mm
  reliability:
    target: 0.95
    samples: 200
    seed: 2026
    sampling: lhs
    distributions:
      cohesion: {dist: lognormal, cv: 0.3}
      friction_angle: {dist: normal, sd: 2 deg}
      density: {dist: normal, cv: 0.1}
      mu_drive: {dist: uniform, cv: 0.15}
      mu_substrate: {dist: uniform, cv: 0.2}
