# The DEM rig's smoke test (tests/dem/test_smoke.py): the whole pipeline on beds of a few hundred 4 mm grains
# and runs of a few thousand steps. Its geometry rules are loosened on purpose (the real campaign's are in
# problems/dem/campaign.yaml); its numbers mean nothing physical.
name: dem_smoke
engine: {executable: liggghts, parallel_runs: 2}
timestep: {rayleigh_fraction: 0.2, check_fraction_max: 0.3}
wall: {youngs_modulus: 5 MPa, poisson_ratio: 0.3, restitution: 0.3, grain_friction: 0.3, grain_rolling_friction: 0.05}
materials:
  smoke_loam:
    diameters: [3.6 mm, 4.0 mm, 4.4 mm]
    mass_fractions: [0.3, 0.4, 0.3]
    density: 2600 kg/m^3
    youngs_modulus: 5 MPa
    poisson_ratio: 0.3
    friction: 0.5
    rolling_friction: 0.1
    restitution: 0.3
    cohesion_energy_density: 300 kJ/m^3
beds:
  screw: {length: 50 mm, width: 30 mm, depth: 16 mm}
  plate: {length: 60 mm, width: 12 mm, depth: 24 mm}
  shear: {length: 24 mm, width: 12 mm, depth: 20 mm}
pour: {packing_at_insertion: 0.3, settle_time: 0.05 s, settle_velocity: 5 mm/s, seed: 1}
bevameter:
  plate_widths: [8 mm, 16 mm]
  press_to: 0.5
  press_speed: 0.1 m/s
  shear_pressures: [2 kPa, 5 kPa, 10 kPa]
  shear_displacement: 4 mm
  shear_speed: 0.05 m/s
  interface_pressures: [2 kPa, 5 kPa, 10 kPa]
drives:
  g1: {ballast_diameter: 8 mm, blade_height: 8 mm, pitch_length: 16 mm, length: 16 mm, blade_thickness: 2 mm}
screw_runs:
  rotation_rate: 4 rev/s
  loads: [1 N]
  slips: [0.2]
  drawbar_pulls: [0 N]
  pull_load: 1 N
  pull_geometry: g1
  travel_revolutions: 0.1
  servo_gain: 2 m/s
  servo_speed_max: 0.1 m/s
  pull_gain: 0.05 m/s/N
  print_interval: 2 ms
seeds:
  case: {material: smoke_loam, geometry: g1, load: 1 N, slip: 0.2}
  extra: []
convergence:
  case: {material: smoke_loam, geometry: g1, load: 1 N, slip: 0.2}
  rotation_factor: 0.5
  diameter_factor: 0.75
  bed_factor: 1.5
  modulus_factor: 4
held_out: {geometries: [g1], pull_controlled: true}
geometry_rules:
  blade_height_min_diameters: 2
  wall_clearance_tip_radii: 0.25
  floor_clearance_tip_radii: 0.25
  plate_width_min_diameters: 2
