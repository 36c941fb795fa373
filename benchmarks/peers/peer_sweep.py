#!/usr/bin/python3
"""The NumPy peer of `screwprop sweep`: the maximum payload on a grid of two keys, one CSV per substrate.

    /usr/bin/python3 benchmarks/peers/peer_sweep.py problems/paper_maarco.yaml \
        --x drive.ballast_diameter=0.5x:3x:6 --y drive.blade_height=0.5x:3x:6 --out results/peer_sweep

The CSV has the columns of the sweep's (docs/model.md §4 for the model, peer_model.py for the method). Only
numeric keys of the drive, contact and substrate, and the four model options (--set model.KEY=VALUE).
"""
import argparse
import os
import sys

import numpy as np
import pandas as pd

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import peer_model as pm  # noqa: E402


def axis(text: str, p: pm.Problem):
    """KEY=LO:HI:N with LO/HI as factors of the file's value (0.5x) or quantities with units."""
    key, rng = text.split("=", 1)
    lo_s, hi_s, n_s = rng.split(":")
    base = p.design[key] if key in p.design else next(iter(p.substrates.values()))[key]
    bound = lambda s: float(s[:-1]) * base if s.lower().endswith("x") else pm.quantity(s)
    lo, hi, n = bound(lo_s), bound(hi_s), int(n_s)
    i = np.arange(n)
    values = np.full(1, lo) if n == 1 else lo + (hi - lo) * i / (n - 1)
    return key, values, values / base


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("problem")
    ap.add_argument("--x", required=True)
    ap.add_argument("--y", required=True)
    ap.add_argument("--substrate", action="append", default=[])
    ap.add_argument("--set", action="append", default=[], help="model.KEY=VALUE")
    ap.add_argument("--out", required=True)
    ap.add_argument("--quiet", action="store_true")
    a = ap.parse_args(argv)
    p = pm.Problem(a.problem)
    for kv in a.set:
        k, v = kv.split("=", 1)
        p.set_option(k, v)
    kx, xs, fx = axis(a.x, p)
    ky, ys, fy = axis(a.y, p)
    X, Y = np.meshgrid(xs, ys)  # x varies fastest, as in the sweep's CSV
    FX, FY = np.meshgrid(fx, fy)
    os.makedirs(a.out, exist_ok=True)
    for sub in a.substrate or list(p.substrates):
        m, status, u = pm.max_payload(p, sub, {kx: X.ravel(), ky: Y.ravel()})
        ok = status == pm.OK
        frame = pd.DataFrame({
            kx + "_m": X.ravel(), ky + "_m": Y.ravel(),
            "x_factor": np.char.mod("%.6g", FX.ravel()), "y_factor": np.char.mod("%.6g", FY.ravel()),
            "max_payload_kg": np.where(ok, m, np.nan), "status": pm.STATUS_NAMES[status],
            "utilization_at_max": np.where(ok, u, np.nan), "message": "",
        })
        frame.to_csv(os.path.join(a.out, f"{sub}.csv"), index=False, float_format="%.17g", na_rep="")
        if not a.quiet:
            best = f"{m[ok].max():.6g} kg" if ok.any() else "-"
            print(f"{sub}: {m.size} points, {int(ok.sum())} ok, max payload {best}")


if __name__ == "__main__":
    main()
