"""A vectorised NumPy peer of screwprop's failure check and maximum payload (docs/model.md §2-4).

Written from docs/model.md and the paper (Beknalkar et al., eq 12-66), not from the C++ code: it is the
implementation a researcher would write to screen many designs at once, and the peer the C++ kernel is timed
against (benchmarks/peers/compare.py). Every function takes whole arrays (one design per element).

The paper's model only (no terramechanics tier); the four `model:` options of docs/model.md §6 are supported.
"""
from __future__ import annotations

import math
import os
import re

import numpy as np
import yaml

G = 9.81  # m/s^2 (docs/model.md: g = 9.81)

# Units that appear in the problem and substrate files, to SI.
_UNITS = {
    "": 1.0, "m": 1.0, "mm": 1e-3, "cm": 1e-2, "km": 1e3,
    "deg": math.pi / 180, "rad": 1.0,
    "kg": 1.0, "g": 1e-3, "t": 1e3,
    "pa": 1.0, "kpa": 1e3, "mpa": 1e6,
    "kg/m^3": 1.0, "g/cm^3": 1e3,
    "kg m^2": 1.0, "kg*m^2": 1.0,
    "n": 1.0, "n m": 1.0, "w": 1.0, "m/s": 1.0, "n m s": 1.0,
}


def quantity(value) -> float:
    """'48 mm' -> 0.048, '10 deg' -> 0.1745..., 0.35 -> 0.35."""
    if isinstance(value, (int, float)):
        return float(value)
    m = re.fullmatch(r"\s*([-+0-9.eE]+)\s*(.*?)\s*", str(value))
    if not m or m.group(2).lower() not in _UNITS:
        raise ValueError(f"peer: cannot read the quantity {value!r}")
    return float(m.group(1)) * _UNITS[m.group(2).lower()]


class Problem:
    """The rover, drive, contact and model options of a problem file, and its substrates (SI)."""

    def __init__(self, path: str):
        with open(path) as f:
            doc = yaml.safe_load(f)
        self.name = doc.get("name", os.path.splitext(os.path.basename(path))[0])
        drive, rover, contact = doc["drive"], doc["rover"], doc["contact"]
        self.design = {
            "rover.payload": quantity(rover.get("payload", 0)),
            "drive.ballast_diameter": quantity(drive["ballast_diameter"]),
            "drive.blade_height": quantity(drive["blade_height"]),
            "drive.pitch_angle": quantity(drive["pitch_angle"]) if "pitch_angle" in drive else math.nan,
            "drive.pitch_length": quantity(drive["pitch_length"]) if "pitch_length" in drive else math.nan,
            "drive.length": quantity(drive["length"]),
            "drive.mass": quantity(drive["mass"]),
            "drive.sinkage": quantity(drive["sinkage"]),
            "contact.mu_drive": quantity(contact["mu_drive"]),
            "contact.mu_substrate": quantity(contact["mu_substrate"]),
        }
        model = doc.get("model", {}) or {}
        self.options = {
            "pitch_mode": model.get("pitch_mode", "fixed_angle"),
            "sinkage_reference": model.get("sinkage_reference", "ballast"),
            "load_sharing": model.get("load_sharing", "distributed"),
            "failure_criterion": model.get("failure_criterion", "paper"),
        }
        d = self.design
        r0 = d["drive.ballast_diameter"] / 2 + d["drive.blade_height"]
        # The file may give one pitch key or both; the missing one follows from tan phi = P / (2 pi r).
        if math.isnan(d["drive.pitch_angle"]):
            d["drive.pitch_angle"] = math.atan(d["drive.pitch_length"] / (2 * math.pi * r0))
        if math.isnan(d["drive.pitch_length"]):
            d["drive.pitch_length"] = 2 * math.pi * r0 * math.tan(d["drive.pitch_angle"])
        here = os.path.dirname(os.path.abspath(path))
        self.substrates = {}
        for name in doc["substrates"]:
            with open(os.path.join(here, "substrates", f"{name}.yaml")) as f:
                s = yaml.safe_load(f)
            self.substrates[name] = {
                "substrate.cohesion": quantity(s["cohesion"]),
                "substrate.friction_angle": quantity(s["friction_angle"]),
                "substrate.density": quantity(s["density"]),
            }

    def set_option(self, key: str, value: str):
        self.options[key.removeprefix("model.")] = value


def _seg(R, d):
    """Half-angle alpha(R) and area seg(R) of the part of a circle of radius R below a line at depth d."""
    alpha = np.arccos(np.clip(d / R, -1.0, 1.0))
    return alpha, R * R * alpha - d * np.sqrt(np.maximum(R * R - d * d, 0.0))


def tensor_line(p: Problem, substrate: str, values: dict):
    """The element's stress tensor as a line in the payload m_cc: S(m) = S0 + m S1 (docs/model.md §4).

    `values` maps keys (drive.*, contact.*, substrate.*) to arrays or scalars that replace the file's values.
    Returns (S0, S1, strength) where S0, S1 are dicts of the four nonzero entries xx, xz, yz, zz of the
    symmetric tensor and strength = (k, c0) of the margin a lam3 - b lam1 - c0; and `valid` (a bool array).
    """
    v = dict(p.design)
    v.update(p.substrates[substrate])
    v.update(values)
    shape = np.broadcast(*[np.asarray(x) for x in v.values()]).shape
    V = {k: np.broadcast_to(np.asarray(x, dtype=float), shape) for k, x in v.items()}
    Rb = V["drive.ballast_diameter"] / 2
    r = Rb + V["drive.blade_height"]  # the blade tip: where the contact forces act
    if p.options["pitch_mode"] == "fixed_angle":
        phi = V["drive.pitch_angle"]
        P = 2 * np.pi * r * np.tan(phi)
    else:
        P = V["drive.pitch_length"]
        phi = np.arctan(P / (2 * np.pi * r))
    s = V["drive.sinkage"]
    d = Rb - s if p.options["sinkage_reference"] == "ballast" else r - s
    a_b, seg_b = _seg(Rb, d)
    a_r, seg_r = _seg(r, d)
    A_blade = seg_r - seg_b
    A_top = 2 * a_b * Rb * P
    A_wall = 2 * a_r * r * P
    m_sub = V["substrate.density"] * A_blade * P  # eq 53
    n_e = V["drive.length"] / P if p.options["load_sharing"] == "distributed" else np.ones(shape)
    mu1, mu2 = V["contact.mu_drive"], V["contact.mu_substrate"]
    sin, cos = np.sin(phi), np.cos(phi)
    denom = cos - mu1 * sin  # eq 51: self-locking when it is not positive
    valid = (denom > 0) & (A_blade > 0) & (A_top > 0) & (A_wall > 0)
    if p.options["sinkage_reference"] == "blade_tip":
        valid &= V["drive.blade_height"] < s
    with np.errstate(divide="ignore", invalid="ignore"):
        N_per_W = mu1 * sin / denom  # eq 51
        # Per unit drive load W (W = m g / 2, eq 12, 17-18), each force divided by n_e:
        sR = N_per_W / n_e / A_blade          # sigma_R
        tR2 = mu1 * N_per_W / n_e / A_blade   # tau_R2 (F2 = mu1 N, eq 20)
        sg = 1 / n_e / A_top                  # sigma_g
        tR1 = mu1 / n_e / A_top               # tau_R1 (F1 = mu1 W, eq 18)
        sw = 1 / n_e / A_wall                 # sigma_w: the W part of N_w = W/n_e + m_sub g
        tw = mu2 / n_e / A_wall
        sw0 = m_sub * G / A_wall              # the fixed part of N_w
        tw0 = mu2 * sw0

        def entries(W, fixed):
            return {"xx": -sR * W, "xz": (tR1 * W + tw * W + fixed * tw0) / 2, "yz": tR2 * W,
                    "zz": -(sg * W + sw * W + fixed * sw0) / 2}

        W0 = V["drive.mass"] * G  # W at m_cc = 0: 2 m_HD g / 2
        S0 = entries(W0, 1.0)
        S1 = entries(G / 2, 0.0)  # dW/dm_cc = g/2
    phiF, c = V["substrate.friction_angle"], V["substrate.cohesion"]
    if p.options["failure_criterion"] == "paper":
        k, c0 = np.tan(phiF), c
    else:
        k, c0 = np.sin(phiF), c * np.cos(phiF)
    return S0, S1, (k, c0), valid


@np.errstate(invalid="ignore", divide="ignore")  # NaN lanes (invalid designs) stay NaN
def extreme_eigenvalues(xx, xz, yz, zz):
    """lam1 <= lam3 of [[xx, 0, xz], [0, 0, yz], [xz, yz, zz]], closed form (trigonometric, Smith 1961)."""
    q = (xx + zz) / 3  # the trace over 3 (the yy entry is zero)
    p1 = xz * xz + yz * yz
    a, b, cc = xx - q, -q, zz - q
    p2 = a * a + b * b + cc * cc + 2 * p1
    pp = np.sqrt(p2 / 6)
    inv = np.where(pp > 0, 1 / pp, 0.0)
    det = (a * (b * cc - yz * yz) - xz * (xz * b)) * inv ** 3  # det(B), B = (S - q I) / p; S_xy = 0
    phi = np.arccos(np.clip(det / 2, -1.0, 1.0)) / 3
    lam3 = q + 2 * pp * np.cos(phi)
    lam1 = q + 2 * pp * np.cos(phi + 2 * np.pi / 3)
    return lam1, lam3


def margin_on_line(S0, S1, strength, m):
    """The failure margin tau_max - tau_sub at payload m (arrays), >= 0 where the element fails."""
    k, c0 = strength
    with np.errstate(invalid="ignore"):  # NaN lanes of invalid designs stay NaN
        l1, l3 = extreme_eigenvalues(*(S0[e] + m * S1[e] for e in ("xx", "xz", "yz", "zz")))
        return (1 + k) / 2 * l3 - (1 - k) / 2 * l1 - c0, l1, l3


OK, INFEASIBLE, UNBOUNDED, INVALID = 0, 1, 2, 3
STATUS_NAMES = np.array(["ok", "infeasible", "unbounded", "invalid"])


def max_payload(p: Problem, substrate: str, values: dict, rel_tol=4 * np.finfo(float).eps, abs_tol=1e-12,
                max_iter=200):
    """Maximum payload m_cc* [kg] per design, its status code and the utilisation at m* (docs/model.md §4).

    The margin is convex along the line S0 + m S1 (for phi_F <= 45 deg with `paper`): infeasible if it is >= 0
    at m = 0, unbounded if its asymptotic slope is <= 0, else one crossing, bracketed by x4 steps and found by
    a vectorised safeguarded regula falsi (Illinois), every lane to its own tolerance, finished lanes masked.
    """
    S0, S1, strength, valid = tensor_line(p, substrate, values)
    k, c0 = strength
    n = valid.shape
    status = np.full(n, OK, dtype=np.int8)
    status[~valid] = INVALID
    if p.options["failure_criterion"] == "paper" and np.any(k[valid] > 1):
        raise NotImplementedError("peer: phi_F > 45 deg with the paper criterion (non-convex margin)")
    g0, _, _ = margin_on_line(S0, S1, strength, 0.0)
    a1, a3 = extreme_eigenvalues(S1["xx"], S1["xz"], S1["yz"], S1["zz"])
    slope = (1 + k) / 2 * a3 - (1 - k) / 2 * a1
    status[valid & (g0 >= 0)] = INFEASIBLE
    status[valid & (g0 < 0) & ~(slope > 0)] = UNBOUNDED
    idx = np.flatnonzero(status.ravel() == OK)
    take = lambda d: {e: d[e].ravel()[idx] for e in d}
    s0, s1, st = take(S0), take(S1), (k.ravel()[idx], c0.ravel()[idx])

    def f(m, sel):
        return margin_on_line({e: s0[e][sel] for e in s0}, {e: s1[e][sel] for e in s1}, (st[0][sel], st[1][sel]), m)[0]

    # Bracketing: lo feasible (margin < 0), hi failing; the first guess is where the line would cross if the
    # margin grew at its asymptotic slope from m = 0.
    lo = np.zeros(idx.size)
    flo = g0.ravel()[idx]
    hi = np.maximum(-flo / slope.ravel()[idx], 1e-3)
    fhi = f(hi, slice(None))
    open_ = np.flatnonzero(fhi < 0)
    for _ in range(max_iter):
        if open_.size == 0:
            break
        lo[open_], flo[open_] = hi[open_], fhi[open_]
        hi[open_] *= 4
        fhi[open_] = f(hi[open_], open_)
        open_ = open_[fhi[open_] < 0]
    # Illinois regula falsi; a bisection step instead when the secant point falls outside the bracket or the
    # last step did not shrink the bracket to 0.7 of its width (the safeguard: at worst bisection's rate).
    side = np.zeros(idx.size, dtype=np.int8)  # which end moved last: +1 lo, -1 hi
    prev = hi - lo
    act = np.arange(idx.size)
    for _ in range(max_iter):
        width = hi[act] - lo[act]
        done = width <= np.maximum(rel_tol * hi[act], abs_tol)
        act, width = act[~done], width[~done]
        if act.size == 0:
            break
        l, h, fl, fh = lo[act], hi[act], flo[act], fhi[act]
        m = h - fh * (h - l) / (fh - fl)
        bisect = ~((m > l) & (m < h)) | (width > 0.7 * prev[act])
        m = np.where(bisect, 0.5 * (l + h), m)
        prev[act] = width
        fm = f(m, act)
        left = fm < 0  # still feasible: the low end moves up
        sd = side[act]
        lo[act] = np.where(left, m, l)
        flo[act] = np.where(left, fm, np.where(sd == -1, 0.5 * fl, fl))
        hi[act] = np.where(left, h, m)
        fhi[act] = np.where(left, np.where(sd == 1, 0.5 * fh, fh), fm)
        side[act] = np.where(left, 1, -1)
    m_star = np.full(n, np.nan).ravel()
    u_star = np.full(n, np.nan).ravel()
    m_star[idx] = lo  # the feasible side
    _, l1, l3 = margin_on_line(s0, s1, st, lo)
    tau_sub = st[1] - (l3 + l1) / 2 * st[0]
    u_star[idx] = (l3 - l1) / 2 / tau_sub
    return m_star.reshape(n), status, u_star.reshape(n)


def check(p: Problem, substrate: str, values: dict):
    """The failure check at the file's payload (or values['rover.payload']): principal stresses lam1, lam3,
    tau_max, sigma_ms and the utilisation U per design (eq 61-66)."""
    S0, S1, strength, valid = tensor_line(p, substrate, values)
    m = np.asarray(values.get("rover.payload", p.design["rover.payload"]), dtype=float)
    g, l1, l3 = margin_on_line(S0, S1, strength, m)
    k, c0 = strength
    tau_max, s_ms = (l3 - l1) / 2, (l3 + l1) / 2
    tau_sub = c0 - s_ms * k
    return {"lambda1": l1, "lambda3": l3, "tau_max": tau_max, "sigma_ms": s_ms, "tau_sub": tau_sub,
            "utilization": np.where(valid, tau_max / tau_sub, np.nan), "fails": g >= 0, "valid": valid}
