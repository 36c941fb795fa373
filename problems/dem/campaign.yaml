# The DEM test rig's campaign (docs/dem.md): two grain materials, their virtual bevameter, and screw runs of
# two drive geometries through beds of each, run by `/usr/bin/python3 scripts/dem/run_campaign.py`.
# The held-out runs are fixed here, before any prediction: no later choice of model options may look at them.
name: screw_dem_campaign
engine:
  executable: liggghts
  parallel_runs: 2              # independent runs side by side (two MPI ranks on 2 cores were slower than one)

timestep:
  rayleigh_fraction: 0.2        # dt = fraction x Rayleigh time of the smallest grain
  check_fraction_max: 0.3       # fix check/timestep/gran errors out above this fraction (Rayleigh and Hertz)

wall:                           # the drive's, plates' and interface plate's material (LIGGGHTS atom type 2)
  youngs_modulus: 5 MPa
  poisson_ratio: 0.3
  restitution: 0.3
  grain_friction: 0.3           # grain-wall sliding friction; the interface test measures what it gives
  grain_rolling_friction: 0.05

materials:
  glass_beads:                  # cohesionless
    diameters: [2.7 mm, 3.0 mm, 3.3 mm]
    mass_fractions: [0.3, 0.4, 0.3]
    density: 2600 kg/m^3
    youngs_modulus: 5 MPa
    poisson_ratio: 0.3
    friction: 0.5
    rolling_friction: 0.1
    restitution: 0.3
    cohesion_energy_density: 0 J/m^3
  cohesive_loam:                # LIGGGHTS' cohesion sjkr between grains; the shear tests must give c >= 1 kPa
    diameters: [2.7 mm, 3.0 mm, 3.3 mm]
    mass_fractions: [0.3, 0.4, 0.3]
    density: 2600 kg/m^3
    youngs_modulus: 5 MPa
    poisson_ratio: 0.3
    friction: 0.5
    rolling_friction: 0.1
    restitution: 0.3
    cohesion_energy_density: 300 kJ/m^3

beds:                           # poured and settled once per material, bed and seed; reused through restarts
  screw: {length: 230 mm, width: 96 mm, depth: 40 mm}
  plate: {length: 240 mm, width: 30 mm, depth: 120 mm}   # periodic along y: the plates are strips (L/b -> inf)
  shear: {length: 60 mm, width: 30 mm, depth: 45 mm}     # periodic along x and y: a shear box without end walls
pour:
  packing_at_insertion: 0.35
  settle_time: 0.25 s
  settle_velocity: 10 mm/s      # then on until the grains' rms speed is below this (cohesive beds take longer)
  seed: 1                       # the bed seed of every run but the seed-scatter runs

bevameter:
  plate_widths: [30 mm, 60 mm]  # >= 10 grain diameters, differing >= 2x
  press_to: 0.6                 # z/b at the end of the press
  press_speed: 0.05 m/s
  shear_pressures: [2 kPa, 5 kPa, 10 kPa]
  shear_displacement: 24 mm
  shear_speed: 0.02 m/s
  interface_pressures: [2 kPa, 5 kPa, 10 kPa]

drives:                         # the drive's geometry; the STL is generated from it
  g1: {ballast_diameter: 12 mm, blade_height: 12 mm, pitch_length: 36 mm, length: 36 mm, blade_thickness: 3 mm}
  g2: {ballast_diameter: 24 mm, blade_height: 12 mm, pitch_length: 36 mm, length: 36 mm, blade_thickness: 3 mm}

screw_runs:
  rotation_rate: 4 rev/s
  loads: [2 N, 4 N]             # vertical force per drive W, servoed (at 8 N both beds let the drive auger to the floor: results/dem/trials/)
  slips: [0.05, 0.1, 0.2, 0.4]  # slip-controlled: v = (1 - i) P w / 2 pi
  drawbar_pulls: [0 N, 1 N]     # pull-controlled: the axial force servoed to this drawbar pull
  pull_load: 4 N
  pull_geometry: g1
  travel_revolutions: 3         # the steady window: whole revolutions after one drive length of travel
  servo_gain: 2 m/s             # vertical speed per unit relative force error (F_z - W)/W
  servo_speed_max: 0.1 m/s
  pull_gain: 0.05 m/s/N         # axial speed change per newton of (F_x - DP)
  print_interval: 2 ms          # time-series decimation

seeds:                          # the DEM's own scatter: one case on further bed seeds
  case: {material: glass_beads, geometry: g1, load: 4 N, slip: 0.2}
  extra: [2, 3, 4]

convergence:                    # each a relative change of the same case beside the seed scatter
  case: {material: glass_beads, geometry: g1, load: 4 N, slip: 0.2}
  rotation_factor: 0.5
  diameter_factor: 0.75
  bed_factor: 1.5
  modulus_factor: 4

held_out:                       # fixed before any prediction: the contact issue reports its errors on these
  geometries: [g2]
  pull_controlled: true

geometry_rules:                 # refused before any run starts (exit 2 naming the key)
  blade_height_min_diameters: 4
  wall_clearance_tip_radii: 1
  floor_clearance_tip_radii: 1
  plate_width_min_diameters: 10
