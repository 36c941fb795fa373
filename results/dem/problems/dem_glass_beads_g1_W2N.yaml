# DEM screw run, predicted by screwprop (scripts/dem/analyse.py; docs/dem.md): material glass_beads,
# drive g1, vertical load 2 N per drive.
# The rover is one drive's load: payload 0 and drive mass W/g, so that each drive carries W = m_HD g.
# Substrate fitted from the virtual bevameter only; mu_drive from the interface test; mu_substrate = tan(phi).
name: dem_glass_beads_g1_W2N
substrates: [../glass_beads/dem_glass_beads.yaml]
rover:
  payload: 0 kg
  drawbar_pull: 0 N
drive:
  ballast_diameter: 12 mm
  blade_height: 12 mm
  pitch_length: 36 mm
  length: 36 mm
  mass: 0.203874 kg
  sinkage: 5 mm           # not used: model.sinkage = bekker gives it
contact:
  mu_drive: 0.1972
  mu_substrate: 0.1535
model:
  pitch_mode: fixed_length
  sinkage: bekker
  bearing_check: "on"
  motion_resistance: compaction
  traction: janosi
  max_slip: 1
