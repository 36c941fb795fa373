# Fitted by screwprop fit-substrate from bevameter tests (docs/config.md, "Fitting a substrate").
# Hashes are FNV-1a 64 of the files' bytes. Standard errors (se): HC3 sandwich for Bekker and Janosi-Hanamoto, s^2 (A^T A)^-1 for the Mohr-Coulomb line (docs/model.md 9.8).
name: synthetic_loam
source: "fit-substrate: plate sinkage results/substrates/synthetic/sinkage.csv (fnv1a dfc7614e4842308a); shear results/substrates/synthetic/shear.csv (fnv1a a38ec5cd253e5149)"
# Mohr-Coulomb through the peak shear stress of 4 tests: c = 2.144 ± 0.097 kPa, phi = 25.39 ± 0.12 deg, R^2 = 0.9999
cohesion: 2.14444 kPa
friction_angle: 25.3931 deg
# density is not fitted: given with --density
density: 1500 kg/m^3
# Bekker p = (k_c/b + k_phi) z^n over 3 plate sizes (width b, 30 points, estimated weights): R^2 = 0.99640, rms residual 1.59 kPa; dropped: none
bekker_n: 0.899861         # se 0.0146
bekker_k_c: 31549.7       # se 1.96e+03 N/m^(n+1)
bekker_k_phi: 976752     # se 4.55e+04 N/m^(n+2); corr(k_c, k_phi) = 0.570
# Janosi-Hanamoto tau = tau_max (1 - exp(-j/K)), one tau_max per test: K = 9.98 ± 0.088 mm, R^2 = 0.99910; dropped: none
shear_deformation_modulus: 9.9801 mm
# The measured scatter, for the uncertainty study (it draws cohesion, friction_angle, density); the
# standard errors of the Bekker values and K are in the comments above.
distributions:
  cohesion: {dist: normal, sd: 0.0974755 kPa}
  friction_angle: {dist: normal, sd: 0.120742 deg}
