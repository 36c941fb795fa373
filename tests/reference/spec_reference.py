"""An independent implementation of docs/model.md §2–4 in NumPy, written from the spec, not from the C++.

It shares no code with screwprop: eigenvalues come from LAPACK (numpy.linalg.eigvalsh) and the maximum
payload from plain bisection on U(m) - 1. tests/reference/compare_cli.py checks the CLI against it.
"""
import math

import numpy as np

G = 9.81


def geometry(D, h, pitch, L, s, pitch_mode, sinkage_reference, load_sharing):
    Rb = D / 2.0
    r = Rb + h
    if pitch_mode == "fixed_angle":
        phi = pitch
        P = 2 * math.pi * r * math.tan(phi)
    else:
        P = pitch
        phi = math.atan(P / (2 * math.pi * r))
    d = (Rb if sinkage_reference == "ballast" else r) - s

    def alpha(R):
        return math.acos(min(1.0, max(-1.0, d / R)))

    def seg(R):
        return R * R * alpha(R) - d * math.sqrt(max(R * R - d * d, 0.0))

    A_blade = seg(r) - seg(Rb)
    A_top = 2 * alpha(Rb) * Rb * P
    A_wall = 2 * alpha(r) * r * P
    n_e = L / P if load_sharing == "distributed" else 1.0
    return dict(Rb=Rb, r=r, P=P, phi=phi, d=d, A_blade=A_blade, A_top=A_top, A_wall=A_wall,
                V=A_blade * P, n_e=n_e)


def stress(geo, W, N, mu1, mu2, rho):
    F1, F2 = mu1 * W, mu1 * N
    n = geo["n_e"]
    sR = N / n / geo["A_blade"]
    tR2 = F2 / n / geo["A_blade"]
    sg = W / n / geo["A_top"]
    tR1 = F1 / n / geo["A_top"]
    m_sub = rho * geo["V"]
    Nw = W / n + m_sub * G
    sw = Nw / geo["A_wall"]
    tw = mu2 * Nw / geo["A_wall"]
    sgw = (sg + sw) / 2
    t1w = (tR1 + tw) / 2
    S = np.array([[-sR, 0.0, t1w], [0.0, 0.0, tR2], [t1w, tR2, -sgw]])
    return S, m_sub, Nw


def failure(S, c, phiF, criterion):
    lam = np.linalg.eigvalsh(S)
    tau = (lam[-1] - lam[0]) / 2
    sms = (lam[-1] + lam[0]) / 2
    if criterion == "paper":
        strength = c - sms * math.tan(phiF)
    else:
        strength = c * math.cos(phiF) - sms * math.sin(phiF)
    U = tau / strength if strength > 0 else math.inf
    return lam, tau, sms, strength, U


def check(design, sub, opts):
    geo = geometry(design["D"], design["h"], design["pitch"], design["L"], design["s"],
                   opts["pitch_mode"], opts["sinkage_reference"], opts["load_sharing"])
    m = design["m_cc"] + 2 * design["m_hd"]
    W = m * G / 2
    mu1, mu2 = design["mu1"], design["mu2"]
    phi = geo["phi"]
    N = mu1 * W * math.sin(phi) / (math.cos(phi) - mu1 * math.sin(phi))
    tau_motor = geo["r"] * (N * math.sin(phi) + (mu1 * W + mu1 * N) * math.cos(phi))
    S, m_sub, Nw = stress(geo, W, N, mu1, mu2, sub["rho"])
    lam, tau, sms, strength, U = failure(S, sub["c"], sub["phiF"], opts["failure_criterion"])
    cot = 2 * tau_motor * 2 * math.pi / (m * G * geo["P"])
    return dict(pitch_length_m=geo["P"], pitch_angle_deg=math.degrees(phi), effective_radius_m=geo["r"],
                elements_per_drive=geo["n_e"], area_blade_m2=geo["A_blade"], area_ballast_m2=geo["A_top"],
                area_wall_m2=geo["A_wall"], element_mass_kg=m_sub, normal_force_n=N,
                friction_ballast_n=mu1 * W, friction_blade_n=mu1 * N, motor_torque_nm=tau_motor,
                cost_of_transport=cot, tau_max_pa=tau, sigma_at_max_shear_pa=sms, strength_pa=strength,
                utilization=U, principal_stresses_pa=list(lam), stress_tensor_pa=S.tolist(), fails=bool(U >= 1))


def utilization_at(design, sub, opts, m_cc):
    d = dict(design)
    d["m_cc"] = m_cc
    return check(d, sub, opts)["utilization"]


def max_payload(design, sub, opts, cap=1e7):
    """Largest m_cc with U < 1 on [0, m_cc], by scanning for the first crossing and bisecting."""
    if utilization_at(design, sub, opts, 0.0) >= 1:
        return "infeasible", None
    lo, hi = 0.0, None
    m = 1e-3
    while m <= cap:
        if utilization_at(design, sub, opts, m) >= 1:
            hi = m
            break
        lo = m
        m *= 1.05
    if hi is None:
        return "unbounded", None
    for _ in range(200):
        mid = (lo + hi) / 2
        if mid in (lo, hi):
            break
        if utilization_at(design, sub, opts, mid) >= 1:
            hi = mid
        else:
            lo = mid
    return "ok", lo
