# An amphibious MAARCO design study: the paper's rover with longer drives whose mass follows their size,
# a motor torque limit, and the flotation the hollow ballasts must give on open water.
# The figures (see docs/optimize.md for the reasoning):
#  - drives 0.6 m long (the paper's 0.319 m cannot float this rover: its two drives displace 2 rho_w pi R_b^2 L of water at D = 48 mm, less than their own mass);
#  - shell mass model: HDPE (950 kg/m^3), 2.5 mm shell and end caps, 2 mm blade, 1.6 kg of motor and bearings;
#  - a 5 N m motor (per drive), flotation reserve 1.25, an envelope D + 2h <= 185 mm, safety factor 1.2.
# Torque grows with the effective radius (tau = r N / sin phi), the substrate limit and flotation shrink with
# it: the optimum lies inside the bounds, where the torque and substrate limits meet.
name: maarco_design
description: "Amphibious MAARCO drive design: torque limit, flotation, shell mass model"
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
  safety_factor: 1.2
  motor_torque_max: 5 N m
  flotation_reserve: 1.25
  water_density: 1000 kg/m^3
  envelope_max: 185 mm
