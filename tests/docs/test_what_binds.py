#!/usr/bin/python3
"""docs/model.md's "what binds" counts (scripts/docs_numbers.py, from the slope of the margin in N at m*)
against the blade-force window found directly: at each `ok` point of the paper's map (default options) the
margin at the drive load W of m* is minimised over the blade force N (SciPy's bounded Brent), its two roots
N_lo < N_hi are found on either side (brentq), and the steady N must sit on one edge to 1e-6 relative: the
upper edge where docs_numbers says the blade faces bind, the lower edge where it says the weight does.

usage: /usr/bin/python3 tests/docs/test_what_binds.py
"""
import csv
import math
import os
import sys
import unittest

from scipy.optimize import brentq, minimize_scalar

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.join(ROOT, "scripts"))
import docs_numbers  # noqa: E402  (imports tests/reference/spec_reference.py and the peer's problem reader)
from docs_numbers import peer_model, ref  # noqa: E402


class WhatBinds(unittest.TestCase):
    def test_the_steady_blade_force_sits_on_the_edge_docs_numbers_names(self):
        p = peer_model.Problem(os.path.join(ROOT, "problems", "paper_maarco.yaml"))
        d, o = p.design, p.options
        counts, sizes = {}, {}
        for name, s in p.substrates.items():
            with open(os.path.join(docs_numbers.PAPER_DEFAULT, f"{name}.csv")) as f:
                rows = list(csv.DictReader(f))
            grid = [g for g in rows if g["status"] == "ok"]
            sizes[name] = (len(rows), len(rows) - len(grid))
            for g in grid:
                D, h, m = (float(g[k]) for k in ("drive.ballast_diameter_m", "drive.blade_height_m", "max_payload_kg"))
                geo = ref.geometry(D, h, d["drive.pitch_angle"], d["drive.length"], d["drive.sinkage"],
                                   o["pitch_mode"], o["sinkage_reference"], o["load_sharing"])
                W = (m + 2 * d["drive.mass"]) * ref.G / 2
                mu1, phi = d["contact.mu_drive"], geo["phi"]
                N = mu1 * W * math.sin(phi) / (math.cos(phi) - mu1 * math.sin(phi))

                def margin(n):
                    S, _, _ = ref.stress(geo, W, n, mu1, d["contact.mu_substrate"], s["substrate.density"])
                    _, tau, _, strength, _ = ref.failure(S, s["substrate.cohesion"], s["substrate.friction_angle"],
                                                         o["failure_criterion"])
                    return tau - strength

                best = minimize_scalar(margin, bounds=(0.0, 10 * N), method="bounded",
                                       options={"xatol": 1e-12 * N})
                self.assertLess(best.fun, 0, f"{name} {g}: no blade force holds the element")
                lo = brentq(margin, 0.0, best.x, xtol=1e-14 * N) if margin(0.0) > 0 else 0.0
                hi = brentq(margin, best.x, 10 * N, xtol=1e-14 * N)
                on_hi, on_lo = abs(N - hi) <= 1e-6 * N, abs(N - lo) <= 1e-6 * N
                self.assertTrue(on_hi != on_lo, f"{name} D={D} h={h}: N={N} not on one edge ({lo}, {hi})")
                counts.setdefault(name, [0, 0])[0 if on_hi else 1] += 1
        table = docs_numbers.what_binds()
        for name, (blade, weight) in counts.items():
            self.assertIn(f"| {name} | {sizes[name][0]} | {blade} | {weight} | {sizes[name][1]} |", table)


if __name__ == "__main__":
    unittest.main()
