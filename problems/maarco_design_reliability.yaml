# maarco_design (the amphibious MAARCO drive problem) designed for a stated reliability instead of a safety
# factor: the soil must hold (U <= 1) with probability 0.95 over the scatter of the batch's reliability study
# (problems/maarco.batch.yaml), on each substrate. docs/optimize.md "Reliability-based design" explains the
# method: a fixed seeded Latin hypercube of 200 draws, the smoothed 95 % quantile of U over them <= 1, and a
# fresh independent Monte Carlo of 10^4 draws at the optimum that reports the reliability reached.
# safety_factor stays 1: the probability replaces the factor (a factor above 1 would ask U <= 1/SF with 95 %).
name: maarco_design_reliability
description: "maarco_design with P(U <= 1) >= 0.95 over the soil and contact scatter in place of SF 1.2"
substrates: [dry_sand, sandy_loam, clayey_soil, snow]

rover:
  payload: 5 kg
  half_track: 0.22 m
  yaw_inertia: 0.8 kg m^2

drive:
  ballast_diameter: 110 mm
  blade_height: 12 mm
  pitch_angle: 10 deg
  length: 0.6 m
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
  motor_torque_max: 5 N m
  flotation_reserve: 1.25
  water_density: 1000 kg/m^3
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
