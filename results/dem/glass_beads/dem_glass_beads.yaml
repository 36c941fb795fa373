# Fitted by screwprop fit-substrate from bevameter tests (docs/config.md, "Fitting a substrate").
# Hashes are FNV-1a 64 of the files' bytes. Standard errors (se): HC3 sandwich for Bekker and Janosi-Hanamoto, s^2 (A^T A)^-1 for the Mohr-Coulomb line (docs/model.md 9.8).
name: dem_glass_beads
source: "fit-substrate: plate sinkage /work/main/results/dem/glass_beads/sinkage.csv (fnv1a 168bec233778b4e5); shear /work/main/results/dem/glass_beads/shear.csv (fnv1a 8a1bc8191c63cb2c)"
# Mohr-Coulomb through the peak shear stress of 3 tests: c = 1.197 ± 0.73 kPa, phi = 8.725 ± 6.2 deg, R^2 = 0.6563
cohesion: 1.19735 kPa
friction_angle: 8.72525 deg
# density is not fitted: given with --density
density: 1492.6 kg/m^3
# Bekker p = (k_c/b + k_phi) z^n over 2 plate sizes (width b, 80 points, estimated weights): R^2 = 0.95330, rms residual 0.731 kPa; dropped: none
bekker_n: 0.500111         # se 0.029
# The fitted k_c -525.763 is below zero; written as 0 (the key's range k_c >= 0).
bekker_k_c: 0       # se 66.7 N/m^(n+1)
bekker_k_phi: 80988.5     # se 7.65e+03 N/m^(n+2); corr(k_c, k_phi) = 0.104
# Janosi-Hanamoto tau = tau_max (1 - exp(-j/K)), one tau_max per test: K = 1.647 ± 0.073 mm, R^2 = 0.98397; dropped: none
# Wong's hump (type B): K_w = 3.911 ± 0.33 mm, K_r = 1.084 ± 0.031, R^2 = 0.98434, AIC 1124.5 against Janosi-Hanamoto's 1125.4: the curves follow Janosi-Hanamoto. The tier has no hump: shear_deformation_modulus is Janosi-Hanamoto's K.
# warning: the plate-sinkage residuals run in long stretches of one sign (runs test z = -7.01): the model misses the curves' shape
# warning: k_c is fitted below zero (-525.8 N/m^(n+1)), outside its range: a substrate file writes 0, and the fit's intervals do not hold for the value written
# warning: the shear-displacement residuals run in long stretches of one sign (runs test z = -8.13): the model misses the curves' shape
shear_deformation_modulus: 1.64705 mm
# The measured scatter, for the uncertainty study (it draws cohesion, friction_angle, density); the
# standard errors of the Bekker values and K are in the comments above.
distributions:
  cohesion: {dist: normal, sd: 0.728318 kPa}
  friction_angle: {dist: normal, sd: 6.21725 deg}
