# A new rover designer's problem (docs/design-study.md): a rover for snow only, on the drives of
# maarco_design.yaml (HDPE shell mass model, 1.6 kg of fittings) cut to 0.3 m long, with a 3 N m motor per
# drive. It does not swim, so no flotation limit; the envelope D + 2h <= 185 mm and SF = 1.2 stay.
name: snow_designer
description: "A snow rover: 0.3 m drives, a 3 N m motor per drive, SF 1.2 (docs/design-study.md)"
substrates: [snow]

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
  safety_factor: 1.2
  motor_torque_max: 3 N m
  envelope_max: 185 mm
