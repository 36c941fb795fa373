"""An independent implementation of the terramechanics tier (docs/model.md §7 of the tier spec: Bekker
sinkage, bearing capacity, compaction resistance, Janosi-Hanamoto slip, payload over every limit), written
from the spec, not from the C++. The core geometry, stress and failure check come from spec_reference.py.

Numerics deliberately differ from anything the C++ is likely to use:
  * the Bekker integral is taken in the angle variable x = R sin(theta) with scipy.integrate.quad and the
    algebraic end-point weight (theta0 - theta)^n (theta0 + theta)^n, so the end-point singularity of
    zeta^n is integrated exactly (mpmath.quad at 40 digits is the cross-check in self_test());
  * the sinkage and the operating slip are roots by scipy.optimize.brentq;
  * the maximum payload is a geometric scan for the first failing mass, then plain bisection.

Substrate dict keys: c, phiF, rho, n, kc, kphi, K.  Design dict keys: those of spec_reference.check.
Option dict keys: pitch_mode, sinkage_reference, load_sharing, failure_criterion, sinkage (fixed|bekker),
bearing_check (off|on), motion_resistance (none|compaction), traction (no_slip|janosi), max_slip, and the
design carries DP (total drawbar pull, N).
"""
import math
import os
import sys

from scipy import integrate, optimize

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import spec_reference as ref  # noqa: E402

G = ref.G


# ---------------------------------------------------------------------------------------------- 7.1 sinkage
def bearing_radius(design, opts):
    Rb = design["D"] / 2.0
    return Rb if opts["sinkage_reference"] == "ballast" else Rb + design["h"]


def half_width(z, R):
    return math.sqrt(max(z * (2 * R - z), 0.0)) if z <= R else R


def bekker_integral(z, R, n):
    """I(z) = integral_{-x0}^{x0} zeta(x)^n dx, zeta = z - R + sqrt(R^2 - x^2)."""
    if z <= 0:
        return 0.0
    if z < R:
        # x = R sin t, dx = R cos t dt, zeta = R (cos t - cos t0) = 2R sin((t0+t)/2) sin((t0-t)/2)
        t0 = 2 * math.asin(math.sqrt(z / (2 * R)))  # 1 - cos t0 = z / R, without the cancellation of acos

        def f(t):
            a, b = t0 + t, t0 - t
            sa = math.sin(a / 2) / a if a > 1e-300 else 0.5  # sin(a/2)/a -> 1/2
            sb = math.sin(b / 2) / b if b > 1e-300 else 0.5
            return R * math.cos(t) * (2 * R * sa * sb) ** n

        val, _ = integrate.quad(f, -t0, t0, weight="alg", wvar=(n, n), epsabs=0.0, epsrel=2e-14, limit=200)
        return val
    # z >= R: the whole lower half of the circle is under the surface, zeta > 0 inside
    def g(t):
        return R * math.cos(t) * (z - R + R * math.cos(t)) ** n

    val, _ = integrate.quad(g, -math.pi / 2, math.pi / 2, epsabs=0.0, epsrel=1e-13, limit=200)
    return val


def bekker_load(z, R, L, sub):
    """Load one drive carries at depth z: W = L (k_c/b + k_phi) I(z)."""
    x0 = half_width(z, R)
    b = 2 * x0
    if b <= 0:
        return 0.0
    return L * (sub["kc"] / b + sub["kphi"]) * bekker_integral(z, R, sub["n"])


def bekker_sinkage(W, R, L, sub):
    """Depth z in (0, 2R) with bekker_load(z) = W; None when buried (W >= W(2R))."""
    Wmax = bekker_load(2 * R, R, L, sub)
    if W >= Wmax:
        return None
    if W <= 0:
        return 0.0
    return optimize.brentq(lambda z: bekker_load(z, R, L, sub) - W, 0.0, 2 * R, xtol=1e-300, rtol=1e-15,
                           maxiter=500)


# ---------------------------------------------------------------------------------------------- 7.2 bearing
def bearing_capacity(W, b, L, z, sub):
    B, Lp = min(b, L), max(b, L)
    phi = sub["phiF"]
    q = sub["rho"] * G * z
    Nq = math.exp(math.pi * math.tan(phi)) * math.tan(math.pi / 4 + phi / 2) ** 2
    Nc = (Nq - 1) / math.tan(phi) if phi > 1e-12 else 5.14
    Ng = 2 * (Nq + 1) * math.tan(phi)
    sc = 1 + (B / Lp) * Nq / Nc
    sq = 1 + (B / Lp) * math.tan(phi)
    sg = 1 - 0.4 * B / Lp
    q_ult = sub["c"] * Nc * sc + q * Nq * sq + 0.5 * sub["rho"] * G * B * Ng * sg
    return (W / (B * Lp)) / q_ult, q_ult


# ---------------------------------------------------------------------------------------------- 7.4 slip
def _g(x):
    """1 - (1 - exp(-x))/x without cancellation."""
    if x < 0.5:
        s, term, k = 0.0, x / 2, 1  # sum_{k>=1} (-1)^(k+1) x^k / (k+1)!
        while term > 1e-19 * abs(s) or k == 1:
            s += term if k % 2 == 1 else -term
            term *= x / (k + 2)
            k += 1
        return s
    return 1.0 - (-math.expm1(-x)) / x


def janosi_force(i, Fmax, K, L):
    if i <= 0:
        return 0.0
    return Fmax * _g(i * L / K)


def operating_slip(T, Fmax, K, L):
    """i0 with F(i0) = T, 0 if T <= 0; None if immobile (F(1) < T)."""
    if T <= 0:
        return 0.0
    if janosi_force(1.0, Fmax, K, L) < T:
        return None
    return optimize.brentq(lambda i: janosi_force(i, Fmax, K, L) - T, 0.0, 1.0, xtol=1e-300, rtol=1e-15,
                           maxiter=500)


# ---------------------------------------------------------------------------------------------- check
def check(design, sub, opts, z_at=None):
    """Everything the tier check reports. Returns dict with status ok|buried|immobile.

    z_at: evaluate at this sinkage instead of solving for it (to compare quantities that are ill-conditioned
    in z, e.g. the element areas as z -> 2R, at the other implementation's own z)."""
    D, h, L = design["D"], design["h"], design["L"]
    m = design["m_cc"] + 2 * design["m_hd"]
    W = m * G / 2
    R = bearing_radius(design, opts)
    if z_at is not None:
        z = z_at
    elif opts["sinkage"] == "bekker":
        z = bekker_sinkage(W, R, L, sub)
        if z is None:
            return dict(status="buried")
    else:
        z = design["s"]
    if opts["sinkage_reference"] == "blade_tip" and z <= h:
        # the ballast is out of the soil (A_top = 0); the spec does not say what the tier does then
        return dict(status="ballast_out", sinkage_m=z)
    x0 = half_width(z, R)
    b = 2 * x0
    Ub, q_ult = bearing_capacity(W, b, L, z, sub)
    Rc = (sub["kc"] + sub["kphi"] * b) * z ** (sub["n"] + 1) / (sub["n"] + 1) \
        if opts["motion_resistance"] == "compaction" else 0.0
    T = Rc + design["DP"] / 2
    geo = ref.geometry(D, h, design["pitch"], L, z, opts["pitch_mode"], opts["sinkage_reference"],
                       opts["load_sharing"])
    phi, r, P = geo["phi"], geo["r"], geo["P"]
    mu1, mu2 = design["mu1"], design["mu2"]
    alpha_r = math.acos(min(1.0, max(-1.0, geo["d"] / r)))
    As = 2 * alpha_r * r * L
    Fmax = As * sub["c"] + W * math.tan(sub["phiF"])
    if opts["traction"] == "janosi":
        i0 = operating_slip(T, Fmax, sub["K"], L)
        if i0 is None:
            return dict(status="immobile")
    else:
        i0 = 0.0
    N = (T + mu1 * W * math.sin(phi)) / (math.cos(phi) - mu1 * math.sin(phi))
    tau_m = r * (N * math.sin(phi) + mu1 * (W + N) * math.cos(phi))
    S, m_sub, Nw = ref.stress(geo, W, N, mu1, mu2, sub["rho"])
    lam, tmax, sms, strength, U = ref.failure(S, sub["c"], sub["phiF"], opts["failure_criterion"])
    cot = 4 * math.pi * tau_m / (m * G * P * (1 - i0)) if i0 < 1 else math.inf
    holds = U < 1 and (opts["bearing_check"] != "on" or Ub < 1) and (opts["traction"] != "janosi" or i0 <= opts["max_slip"])
    return dict(status="ok", sinkage_m=z, contact_width_m=b, bearing_utilization=Ub, bearing_capacity_pa=q_ult,
                contact_pressure_pa=W / (min(b, L) * max(b, L)), bearing_radius_m=R, limits_hold=bool(holds),
                fails=bool(U >= 1), compaction_resistance_n=Rc,
                required_thrust_n=T, gross_thrust_max_n=Fmax, slip=i0, speed_per_rev_m=(1 - i0) * P,
                normal_force_n=N, motor_torque_nm=tau_m, cost_of_transport=cot, utilization=U,
                pitch_length_m=P, pitch_angle_deg=math.degrees(phi), effective_radius_m=r,
                elements_per_drive=geo["n_e"], area_blade_m2=geo["A_blade"], area_ballast_m2=geo["A_top"],
                area_wall_m2=geo["A_wall"], element_mass_kg=m_sub, friction_ballast_n=mu1 * W,
                friction_blade_n=mu1 * N, tau_max_pa=tmax, sigma_at_max_shear_pa=sms, strength_pa=strength,
                principal_stresses_pa=list(lam), stress_tensor_pa=S.tolist(), surface_depth_m=geo["d"],
                drive_load_n=W, rover_mass_kg=m, wall_force_n=Nw, element_volume_m3=geo["V"])


# ---------------------------------------------------------------------------------------------- 7.5 payload
def limits_failing(design, sub, opts, m_cc):
    """(list of failing limit names, check result) at payload m_cc."""
    res = check(dict(design, m_cc=m_cc), sub, opts)
    if res["status"] != "ok":
        return [res["status"]], res
    bad = []
    if not res["utilization"] < 1:
        bad.append("element")
    if opts["bearing_check"] == "on" and not res["bearing_utilization"] < 1:
        bad.append("bearing")
    if opts["traction"] == "janosi" and res["slip"] > opts["max_slip"]:
        bad.append("slip")
    return bad, res


def max_payload(design, sub, opts, cap=1e7):
    """Returns dict(status, m, limit, res) with res the check at the answer."""
    bad0, res0 = limits_failing(design, sub, opts, 0.0)
    if bad0:
        st = bad0[0] if bad0[0] in ("buried", "immobile") else "infeasible"
        return dict(status=st, m=None, limit=bad0[0], limits_at_0=bad0, res=res0)
    lo, hi, bad_hi = 0.0, None, None
    m = 1e-3
    while m <= cap:
        bad, _ = limits_failing(design, sub, opts, m)
        if bad:
            hi, bad_hi = m, bad
            break
        lo = m
        m *= 1.05
    if hi is None:
        return dict(status="unbounded", m=None, limit=None, res=None)
    for _ in range(300):
        mid = (lo + hi) / 2
        if mid in (lo, hi):
            break
        bad, _ = limits_failing(design, sub, opts, mid)
        if bad:
            hi, bad_hi = mid, bad
        else:
            lo = mid
    _, res = limits_failing(design, sub, opts, lo)
    return dict(status="ok", m=lo, limit=bad_hi[0], limits_at_hi=bad_hi, res=res)


def payload_window(design, sub, opts, top, steps=200, rtol=1e-10):
    """The first window of payloads in [0, top] on which every limit holds, for a rover that fails empty
    (docs/model.md §9.5): a scan of `steps` even steps, each edge refined by bisection on the predicate to
    rtol. Returns None when the empty rover holds (the window starts at 0), else dict(found, lower, upper,
    open_above, limit_below, limit_above, more_windows)."""
    def fails(m):
        return limits_failing(design, sub, opts, m)[0]

    if not fails(0.0):
        return None
    grid = [top * k / steps for k in range(steps + 1)]
    k = next((k for k in range(1, steps + 1) if not fails(grid[k])), None)
    if k is None:
        return dict(found=False, more_windows=False)

    def edge(bad, good):
        while abs(good - bad) > rtol * max(abs(good), abs(bad)):
            mid = 0.5 * (good + bad)
            if fails(mid):
                bad = mid
            else:
                good = mid
        return good, bad

    lower, below = edge(grid[k - 1], grid[k])
    out = dict(found=True, lower=lower, limit_below=fails(below)[0])
    j = next((j for j in range(k + 1, steps + 1) if fails(grid[j])), None)
    if j is None:
        return dict(out, upper=top, open_above=True, limit_above=None, more_windows=False)
    upper, above = edge(grid[j], grid[j - 1])
    more = any(not fails(grid[q]) for q in range(j + 1, steps + 1))
    return dict(out, upper=upper, open_above=False, limit_above=fails(above)[0], more_windows=more)


# ---------------------------------------------------------------------------------------------- self test
def self_test():
    import mpmath
    mpmath.mp.dps = 40
    worst = 0.0

    def rel(a, b):
        return abs(a - b) / max(abs(a), abs(b), 1e-300)

    R = 0.03
    for z in [1e-6, 1e-3, 0.01, 0.029, 0.02999999, 0.03, 0.0300001, 0.045, 0.06]:
        x0 = half_width(z, R)
        # n = 0: I = 2 x0;  n = 1: circular segment (z <= R) or rectangle + half disk (z > R)
        worst = max(worst, rel(bekker_integral(z, R, 0.0), 2 * x0))
        zm, Rm = mpmath.mpf(z), mpmath.mpf(R)
        seg = float(Rm * Rm * mpmath.acos((Rm - zm) / Rm) - (Rm - zm) * mpmath.sqrt(2 * Rm * zm - zm * zm)) \
            if z <= R else 2 * R * (z - R) + math.pi * R * R / 2
        worst = max(worst, rel(bekker_integral(z, R, 1.0), seg))
        # n = 2: integral of (z-R)^2 + 2(z-R) sqrt(R^2-x^2) + R^2 - x^2
        a = zm - Rm
        X = mpmath.sqrt(zm * (2 * Rm - zm)) if z <= R else Rm
        int_sqrt = Rm * Rm * mpmath.asin(X / Rm) + X * mpmath.sqrt(Rm * Rm - X * X)  # int_{-X}^{X} sqrt(R^2-x^2)
        I2 = float(2 * X * a * a + 2 * a * int_sqrt + 2 * Rm * Rm * X - 2 * X ** 3 / 3)
        worst = max(worst, rel(bekker_integral(z, R, 2.0), I2))
        for n in [0.5, 0.7, 1.1, 1.6]:
            zz, RR, nn = mpmath.mpf(z), mpmath.mpf(R), mpmath.mpf(n)
            X0 = mpmath.sqrt(zz * (2 * RR - zz)) if z <= R else RR
            mp = 2 * mpmath.re(mpmath.quad(lambda x: (zz - RR + mpmath.sqrt(RR * RR - x * x)) ** nn, [0, X0]))
            worst = max(worst, rel(bekker_integral(z, R, n), float(mp)))
    # sinkage round trip
    sub = dict(n=0.7, kc=16030.0, kphi=1262530.0)
    for W in [1.0, 50.0, 500.0]:
        z = bekker_sinkage(W, R, 0.3, sub)
        if z is not None:
            worst = max(worst, rel(bekker_load(z, R, 0.3, sub), W))
    # sinkage against a 30-digit mpmath solve (tanh-sinh quadrature + secant), across the two branches z < R, z > R
    mpmath.mp.dps = 30
    for (frac, R_, L_, n_, kc_, kphi_) in [(0.1, 0.024, 0.319, 1.1, 990.0, 1528430.0),
                                           (0.8, 0.04, 0.2, 0.5, 770.0, 51910.0),
                                           (0.3, 0.03, 0.3, 1.6, 4370.0, 196720.0)]:
        sb = dict(n=n_, kc=kc_, kphi=kphi_)
        W = frac * bekker_load(2 * R_, R_, L_, sb)
        z = bekker_sinkage(W, R_, L_, sb)
        Rm, nm = mpmath.mpf(R_), mpmath.mpf(n_)

        def load(zm):
            X = mpmath.sqrt(zm * (2 * Rm - zm)) if zm <= Rm else Rm
            I = 2 * mpmath.quad(lambda x: mpmath.re((zm - Rm + mpmath.sqrt(Rm * Rm - x * x)) ** nm), [0, X])
            return L_ * (kc_ / (2 * X) + kphi_) * I - W
        zm = mpmath.findroot(load, mpmath.mpf(z))
        worst = max(worst, rel(z, float(zm)))
    mpmath.mp.dps = 40  # 1 - (1 - exp(-x))/x at x = 1e-10 loses ten digits
    # Janosi: F(i) -> 0 linear (F ~ Fmax iL/(2K)), F(inf) -> Fmax, series vs direct at x = 0.5
    for x in [1e-10, 1e-5, 1e-3, 0.1, 0.4999]:
        exact = float(1 - (1 - mpmath.exp(-mpmath.mpf(x))) / mpmath.mpf(x))
        worst = max(worst, rel(_g(x), exact))
    for x in [0.5, 2.0, 50.0]:
        worst = max(worst, rel(_g(x), float(1 - (1 - mpmath.exp(-mpmath.mpf(x))) / mpmath.mpf(x))))
    i0 = operating_slip(3.0, 100.0, 0.025, 0.3)
    worst = max(worst, rel(janosi_force(i0, 100.0, 0.025, 0.3), 3.0))
    return worst


if __name__ == "__main__":
    print("self test worst relative error:", self_test())
