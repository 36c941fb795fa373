#!/usr/bin/python3
"""The NumPy peer agrees with `screwprop sweep` and `screwprop check` (run by ctest as peers.agree).

    /usr/bin/python3 benchmarks/peers/test_peer.py build/release/bin/screwprop

The paper grid (problems/paper/study.yaml: D and h at 0.5x..3x, 6 x 6, four substrates) under all 16
combinations of the model options: same status everywhere, maximum payload and utilisation at it to 1e-9
relative; and the check at the baseline design (principal stresses, U) to 1e-9 relative.
"""
import itertools
import json
import os
import subprocess
import sys
import tempfile

import numpy as np
import pandas as pd

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, HERE)
import peer_model as pm  # noqa: E402
import peer_sweep  # noqa: E402

PROBLEM = os.path.join(ROOT, "problems", "paper_maarco.yaml")
GRID = ["--x", "drive.ballast_diameter=0.5x:3x:6", "--y", "drive.blade_height=0.5x:3x:6"]
OPTIONS = {
    "pitch_mode": ["fixed_angle", "fixed_length"],
    "sinkage_reference": ["ballast", "blade_tip"],
    "load_sharing": ["distributed", "single"],
    "failure_criterion": ["paper", "mohr_coulomb"],
}
TOL = 1e-9


def rel(a, b):
    return np.abs(a - b) / np.maximum(np.abs(b), 1e-300)


def main(exe):
    failures = []
    worst = 0.0
    with tempfile.TemporaryDirectory() as tmp:
        for combo in itertools.product(*OPTIONS.values()):
            sets = [f"model.{k}={v}" for k, v in zip(OPTIONS, combo)]
            ours, peer = os.path.join(tmp, "cpp"), os.path.join(tmp, "peer")
            args = [PROBLEM, *GRID]
            for s in sets:
                args += ["--set", s]
            subprocess.run([exe, "sweep", *args, "--out", ours], check=True, capture_output=True)
            peer_sweep.main([*args, "--out", peer, "--quiet"])
            for sub in ["dry_sand", "sandy_loam", "clayey_soil", "snow"]:
                a = pd.read_csv(os.path.join(ours, f"{sub}.csv"))
                b = pd.read_csv(os.path.join(peer, f"{sub}.csv"))
                where = f"{sub} {' '.join(sets)}"
                if list(a.columns) != list(b.columns):
                    failures.append(f"{where}: columns {list(b.columns)} != {list(a.columns)}")
                    continue
                if not (a["status"].values == b["status"].values).all():
                    failures.append(f"{where}: status differs at {np.flatnonzero(a['status'].values != b['status'].values)}")
                    continue
                for col in a.columns[:2]:
                    if rel(b[col].values, a[col].values).max() > 1e-15:
                        failures.append(f"{where}: axis {col} differs")
                ok = (a["status"] == "ok").values
                for col in ["max_payload_kg", "utilization_at_max"]:
                    e = rel(b[col].values[ok], a[col].values[ok])
                    if e.size:
                        worst = max(worst, e.max())
                        if e.max() > TOL:
                            failures.append(f"{where}: {col} relative error {e.max():.3g} > {TOL}")
        # The check at the file's design and payload.
        p = pm.Problem(PROBLEM)
        for sub in p.substrates:
            out = subprocess.run([exe, "check", PROBLEM, "--substrate", sub, "--json"], check=True,
                                 capture_output=True, text=True).stdout
            ref = json.loads(out)["results"][0]
            c = pm.check(p, sub, {})
            lam = ref["principal_stresses_pa"]
            for name, mine, theirs in [("lambda1", c["lambda1"], lam[0]), ("lambda3", c["lambda3"], lam[2]),
                                       ("tau_max", c["tau_max"], ref["tau_max_pa"]),
                                       ("strength", c["tau_sub"], ref["strength_pa"]),
                                       ("utilization", c["utilization"], ref["utilization"])]:
                e = float(rel(np.asarray(mine), theirs))
                worst = max(worst, e)
                if e > TOL:
                    failures.append(f"check {sub}: {name} {float(mine)!r} vs {theirs!r} (relative {e:.3g})")
            if bool(c["fails"]) != ref["fails"]:
                failures.append(f"check {sub}: fails {bool(c['fails'])} vs {ref['fails']}")
    print(f"peer vs screwprop: 16 option sets x 4 substrates x 36 designs, check x 4; worst relative {worst:.3g}")
    for f in failures:
        print("FAIL", f)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1]))
