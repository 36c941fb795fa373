#!/usr/bin/env python3
"""Plots a `screwprop fit-substrate --json` answer: the data and the fitted curves per plate size and per
normal pressure, the Mohr-Coulomb line, and the residuals.

usage: /usr/bin/python3 scripts/plot_substrate_fit.py FIT.json OUTDIR

Writes OUTDIR/substrate_fit.png (one row of panels for the plate-sinkage tests, one for the shear tests, as
far as the answer has them). Points the outlier rule dropped are drawn as crosses.
"""
import json
import math
import os
import textwrap
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def group(points, key):
    out = {}
    for p in points:
        out.setdefault(p[key], []).append(p)
    return out


def bekker_band(s, b, z, fit):
    """The 95 % prediction band of a plate's fitted curve: the fit's own uncertainty by the delta method on
    the reported covariance of (n, k_c, k_phi), plus a new reading's spread (the estimated noise model, else
    the rms residual). 1.96 standard deviations: the fits have tens of degrees of freedom."""
    n, kc, kphi = (s[k]["value"] for k in ("bekker_n", "bekker_k_c", "bekker_k_phi"))
    cov = np.array(s["covariance"])
    zn = z**n
    g = np.stack([(kc / b + kphi) * zn * np.log(z), zn / b, zn], axis=1)
    var_fit = np.einsum("ij,jk,ik->i", g, cov, g)
    noise = s.get("noise_model") or {}
    if noise:
        var_read = noise["floor_sd_pa"] ** 2 + (noise["relative_sd"] * fit) ** 2
    else:
        var_read = np.full_like(fit, s["rms_residual_pa"] ** 2)
    half = 1.96 * np.sqrt(var_fit + var_read)
    return fit - half, fit + half


def sinkage_row(axes, s):
    n, kc, kphi = (s[k]["value"] for k in ("bekker_n", "bekker_k_c", "bekker_k_phi"))
    ax_d, ax_r = axes[0], axes[1]
    colors = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for i, (test, pts) in enumerate(group(s["points"], "test").items()):
        c = colors[i % len(colors)]
        b = pts[0]["plate_size_m"]
        z = np.array([p["sinkage_m"] for p in pts])
        p = np.array([p["pressure_pa"] for p in pts])
        used = np.array([q["used"] for q in pts])
        res = np.array([q["residual_pa"] for q in pts])
        label = f"{test} (b = {b * 1e3:.0f} mm)"
        ax_d.plot(z[used] * 1e3, p[used] / 1e3, "o", color=c, ms=4, label=label)
        if (~used).any():
            ax_d.plot(z[~used] * 1e3, p[~used] / 1e3, "x", color=c, ms=7)
        zz = np.linspace(z.max() * 1e-3, z.max() * 1.05, 200)
        fit = (kc / b + kphi) * zz**n
        ax_d.plot(zz * 1e3, fit / 1e3, "-", color=c, lw=1)
        lo, hi = bekker_band(s, b, zz, fit)
        ax_d.fill_between(zz * 1e3, lo / 1e3, hi / 1e3, color=c, alpha=0.12, lw=0,
                          label="95 % prediction band" if i == 0 else None)
        ax_r.plot(z[used] * 1e3, res[used] / 1e3, "o", color=c, ms=4)
    ax_d.set_xlabel("sinkage z [mm]")
    ax_d.set_ylabel("pressure p [kPa]")
    ax_d.set_title(f"Bekker: n = {n:.3g} ± {s['bekker_n']['se']:.2g}, k_c = {kc / 1e3:.4g} ± {s['bekker_k_c']['se'] / 1e3:.2g} kN/m^(n+1),\n"
                   f"k_phi = {kphi / 1e3:.4g} ± {s['bekker_k_phi']['se'] / 1e3:.2g} kN/m^(n+2), R² = {s['r_squared']:.4f}", fontsize=8)
    ax_d.legend(fontsize=7)
    ax_r.axhline(0, color="k", lw=0.5)
    ax_r.set_xlabel("sinkage z [mm]")
    ax_r.set_ylabel("residual p − fit [kPa]")
    ax_r.set_title(f"residuals (rms {s['rms_residual_pa'] / 1e3:.3g} kPa; dropped {len(s['dropped'])})", fontsize=8)


def shear_row(axes, s):
    ax_d, ax_m, ax_r = axes
    k = s["shear_deformation_modulus_m"]["value"]
    colors = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    curves = {c["test"]: c for c in s["curves"]}
    for i, (test, pts) in enumerate(group(s["points"], "test").items()):
        c = colors[i % len(colors)]
        j = np.array([p["displacement_m"] for p in pts])
        tau = np.array([p["shear_stress_pa"] for p in pts])
        used = np.array([q["used"] for q in pts])
        res = np.array([q["residual_pa"] for q in pts])
        sigma = pts[0]["normal_pressure_pa"]
        tmax = curves[test]["tau_max_pa"]["value"]
        ax_d.plot(j[used] * 1e3, tau[used] / 1e3, "o", color=c, ms=3, label=f"σ = {sigma / 1e3:.3g} kPa")
        if (~used).any():
            ax_d.plot(j[~used] * 1e3, tau[~used] / 1e3, "x", color=c, ms=7)
        jj = np.linspace(0, j.max() * 1.05, 200)
        fit = tmax * (1 - np.exp(-jj / k))
        ax_d.plot(jj * 1e3, fit / 1e3, "-", color=c, lw=1)
        # 95 % prediction band: the asymptote's and K's standard errors (their correlation is not in the JSON,
        # so it is left out) and a new reading's spread (the fit's rms residual).
        se_t, se_k = curves[test]["tau_max_pa"]["se"], s["shear_deformation_modulus_m"]["se"]
        var = ((1 - np.exp(-jj / k)) * se_t) ** 2 + (tmax * np.exp(-jj / k) * jj / k**2 * se_k) ** 2 \
            + s["janosi_rms_residual_pa"] ** 2
        ax_d.fill_between(jj * 1e3, (fit - 1.96 * np.sqrt(var)) / 1e3, (fit + 1.96 * np.sqrt(var)) / 1e3, color=c,
                          alpha=0.12, lw=0, label="95 % prediction band" if i == 0 else None)
        ax_r.plot(j[used] * 1e3, res[used] / 1e3, "o", color=c, ms=3)
    ax_d.set_xlabel("shear displacement j [mm]")
    ax_d.set_ylabel("shear stress τ [kPa]")
    ax_d.set_title(f"Janosi-Hanamoto: K = {k * 1e3:.3g} ± {s['shear_deformation_modulus_m']['se'] * 1e3:.2g} mm, "
                   f"R² = {s['janosi_r_squared']:.4f}", fontsize=8)
    ax_d.legend(fontsize=7)
    sig = np.array([c["normal_pressure_pa"] for c in s["curves"]])
    st = np.array([c["strength_pa"] for c in s["curves"]])
    c0, phi = s["cohesion_pa"]["value"], s["friction_angle_rad"]["value"]
    ax_m.plot(sig / 1e3, st / 1e3, "ko", ms=5, label=f"{s['strength']} shear stress per test")
    ss = np.linspace(0, sig.max() * 1.1, 50)
    ax_m.plot(ss / 1e3, (c0 + ss * math.tan(phi)) / 1e3, "k-", lw=1, label="Mohr-Coulomb fit")
    se_c = s["cohesion_pa"]["se"]
    se_phi = s["friction_angle_rad"]["se"]
    ax_m.set_title(f"c = {c0 / 1e3:.3g} ± {(se_c or float('nan')) / 1e3:.2g} kPa, "
                   f"φ = {math.degrees(phi):.3g} ± {math.degrees(se_phi or float('nan')):.2g}°, R² = {s['mohr_coulomb_r_squared']:.4f}",
                   fontsize=8)
    ax_m.set_xlabel("normal pressure σ [kPa]")
    ax_m.set_ylabel("shear strength [kPa]")
    ax_m.set_xlim(left=0)
    ax_m.set_ylim(bottom=0)
    ax_m.legend(fontsize=7)
    ax_r.axhline(0, color="k", lw=0.5)
    ax_r.set_xlabel("shear displacement j [mm]")
    ax_r.set_ylabel("residual τ − fit [kPa]")
    ax_r.set_title(f"residuals (rms {s['janosi_rms_residual_pa'] / 1e3:.3g} kPa; dropped {len(s['dropped'])})", fontsize=8)


def plot(fit_json, outdir):
    """Draws a `fit-substrate --json` answer into OUTDIR/substrate_fit.png; returns the path."""
    with open(fit_json) as f:
        fit = json.load(f)
    os.makedirs(outdir, exist_ok=True)
    rows = [k for k in ("sinkage", "shear") if k in fit]
    fig, axes = plt.subplots(len(rows), 3, figsize=(15, 4.6 * len(rows)), squeeze=False)
    for r, key in enumerate(rows):
        if key == "sinkage":
            sinkage_row(axes[r], fit[key])
            axes[r][2].axis("off")
            warnings = [w["message"] for k in rows for w in fit[k].get("warnings", [])]
            text = (f"plate-sinkage data: {os.path.basename(fit[key]['file'])}\n"
                    f"{fit[key]['points_used']} points used, {fit[key]['weighting']} weights, "
                    f"{fit[key].get('covariance_estimator', 'classical')} errors\n"
                    f"outlier rule: {fit[key]['outlier_rule']}\n\n")
            text += "\n".join(textwrap.fill("warning: " + w, 60) for w in warnings) if warnings else "no warning from the fits"
            axes[r][2].text(0, 0.5, text, fontsize=8, va="center", color="black")
        else:
            shear_row(axes[r], fit[key])
    fig.suptitle(f"screwprop fit-substrate: {fit['name']}")
    fig.tight_layout()
    out = os.path.join(outdir, "substrate_fit.png")
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return out


def main(argv=None):
    argv = sys.argv[1:] if argv is None else argv
    if len(argv) != 2:
        sys.exit(__doc__)
    print(plot(*argv))


if __name__ == "__main__":
    main()
