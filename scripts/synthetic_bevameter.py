#!/usr/bin/env python3
"""Writes synthetic bevameter tests of known parameters with seeded Gaussian noise, as the CSV files that
`screwprop fit-substrate` reads (docs/config.md, "Fitting a substrate").

usage: /usr/bin/python3 scripts/synthetic_bevameter.py OUTDIR [--seed S]

Truth: n = 0.9, k_c = 30 kN/m^1.9, k_phi = 1000 kN/m^2.9 (plates 50, 100, 200 mm wide, z = 5..50 mm, sd 2 kPa);
c = 2 kPa, phi = 25 deg, K = 10 mm (normal pressures 10, 20, 40, 60 kPa, j = 0..100 mm, sd 0.3 kPa).
"""
import argparse
import math
import os

import numpy as np

TRUTH = dict(n=0.9, k_c=30e3, k_phi=1.0e6, c=2e3, phi=math.radians(25), K=0.010)
# The test design (scripts/substrate_study.py imports these for results/substrates/REPORT.md).
PLATE_WIDTHS_MM = (50, 100, 200)
SINKAGE_STEP_MM, SINKAGE_STEPS = 5.0, 10       # z = 5, 10, ... 50 mm
SD_PRESSURE_PA = 2e3
NORMAL_PRESSURES_KPA = (10, 20, 40, 60)
DISPLACEMENT_STEP_MM, DISPLACEMENT_STEPS = 4.0, 25   # j = 0, 4, ... 100 mm
SD_SHEAR_PA = 300


def main(argv=None):
    ap = argparse.ArgumentParser()
    ap.add_argument("outdir")
    ap.add_argument("--seed", type=int, default=1)
    a = ap.parse_args(argv)
    rng = np.random.default_rng(a.seed)
    os.makedirs(a.outdir, exist_ok=True)
    t = TRUTH
    with open(os.path.join(a.outdir, "sinkage.csv"), "w") as f:
        f.write("# synthetic plate-sinkage tests (scripts/synthetic_bevameter.py, seed %d)\n" % a.seed)
        f.write("test,plate_width [mm],sinkage [mm],pressure [kPa]\n")
        for i, b in enumerate(PLATE_WIDTHS_MM):
            for k in range(1, SINKAGE_STEPS + 1):
                z = SINKAGE_STEP_MM * k
                p = (t["k_c"] / (b / 1e3) + t["k_phi"]) * (z / 1e3) ** t["n"] + rng.normal(0, SD_PRESSURE_PA)
                f.write(f"plate{i + 1},{b},{z:g},{p / 1e3:.3f}\n")
    with open(os.path.join(a.outdir, "shear.csv"), "w") as f:
        f.write("# synthetic shear tests (scripts/synthetic_bevameter.py, seed %d)\n" % a.seed)
        f.write("test,normal_pressure [kPa],displacement [mm],shear_stress [kPa]\n")
        for i, s in enumerate(NORMAL_PRESSURES_KPA):
            tmax = t["c"] + s * 1e3 * math.tan(t["phi"])
            for k in range(DISPLACEMENT_STEPS + 1):
                j = DISPLACEMENT_STEP_MM * k
                tau = tmax * (1 - math.exp(-j / 1e3 / t["K"])) + rng.normal(0, SD_SHEAR_PA)
                f.write(f"shear{i + 1},{s},{j:g},{tau / 1e3:.3f}\n")


if __name__ == "__main__":
    main()
