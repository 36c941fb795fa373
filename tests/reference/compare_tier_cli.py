"""Compares the terramechanics tier of `screwprop check --json` and `screwprop payload --json` with
tier_reference.py (an independent implementation of the tier spec) on random designs, payloads, drawbar
pulls, slip limits, substrates and option combinations. Exit 0 when all agree to 1e-8 relative.

usage: compare_tier_cli.py SCREWPROP_BINARY PROBLEM_FILE [CASES]
"""
import itertools
import json
import math
import os
import random
import subprocess
import sys
import warnings

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import tier_reference as tier  # noqa: E402

REL = 1e-8
SUBSTRATES = {  # problems/substrates/*.yaml (paper Table 1, Wong's Bekker values, the files' assumed K)
    "dry_sand": dict(c=1040.0, phiF=math.radians(28), rho=1638.3, n=1.1, kc=990.0, kphi=1528430.0, K=0.020),
    "sandy_loam": dict(c=5170.0, phiF=math.radians(11), rho=1550.0, n=0.5, kc=770.0, kphi=51910.0, K=0.015),
    "clayey_soil": dict(c=2070.0, phiF=math.radians(10), rho=1400.0, n=0.7, kc=16030.0, kphi=1262530.0, K=0.010),
    "snow": dict(c=1030.0, phiF=math.radians(19.7), rho=125.0, n=1.6, kc=4370.0, kphi=196720.0, K=0.025),
}
CORE = dict(pitch_mode=["fixed_angle", "fixed_length"], sinkage_reference=["ballast", "blade_tip"],
            load_sharing=["distributed", "single"], failure_criterion=["paper", "mohr_coulomb"])
TIER = dict(sinkage=["fixed", "bekker"], bearing_check=["off", "on"], motion_resistance=["none", "compaction"],
            traction=["no_slip", "janosi"])
# Each tier option alone and all together first, then every combination.
TIER_COMBOS = ([("bekker", "off", "none", "no_slip"), ("fixed", "on", "none", "no_slip"),
                ("fixed", "off", "compaction", "no_slip"), ("fixed", "off", "none", "janosi"),
                ("bekker", "on", "compaction", "janosi")]
               + [c for c in itertools.product(*TIER.values())])

# Absolute floors, per quantity, below which a difference is not a disagreement (values that are 0 by
# construction on one side and rounding on the other).
FLOORS = dict(slip=1e-12, compaction_resistance_n=1e-9, required_thrust_n=1e-9, bearing_utilization=1e-12,
              utilization=1e-12, normal_force_n=1e-9, motor_torque_nm=1e-12, friction_blade_n=1e-9)


class Stats:
    def __init__(self):
        self.worst = {}       # quantity -> max relative difference seen
        self.failures = 0
        self.compared = 0
        self.statuses = {}
        self.notes = set()
        self.windows = {"found": 0, "none": 0}

    def compare(self, label, key, got, want, scale=None):
        self.compared += 1
        if isinstance(want, list):
            fw = list(itertools.chain.from_iterable(want)) if isinstance(want[0], list) else want
            fg = list(itertools.chain.from_iterable(got)) if isinstance(got[0], list) else got
            sc = max(abs(x) for x in fw)
            diffs = [abs(a - b) / max(abs(a), abs(b), sc, 1e-300) for a, b in zip(fg, fw)]
            d = max(diffs) if len(fg) == len(fw) else math.inf
        elif want is None or got is None:
            d = 0.0 if got == want else math.inf
        elif isinstance(want, (str, bool)):
            d = 0.0 if got == want else math.inf
        elif not math.isfinite(want):
            d = 0.0 if (got is None or got == want) else math.inf
        else:
            sc = scale if scale is not None else FLOORS.get(key, 1e-300)
            d = abs(got - want) / max(abs(got), abs(want), sc)
        self.worst[key] = max(self.worst.get(key, 0.0), d)
        if not d <= REL:
            self.failures += 1
            print(f"{label}: {key}: screwprop {got!r} reference {want!r} (rel {d:.3g})")


def run(binary, args):
    p = subprocess.run([binary] + args, capture_output=True, text=True)
    return p.returncode, p.stdout, p.stderr


def make_case(i, rng):
    core = dict(zip(CORE.keys(), list(itertools.product(*CORE.values()))[(i + i // 8) % 16]))
    tier_opts = dict(zip(TIER.keys(), TIER_COMBOS[i % len(TIER_COMBOS)]))
    opts = dict(core, **tier_opts)
    D = rng.uniform(0.03, 0.16)
    s = rng.uniform(0.005, 0.05)
    h = rng.uniform(0.003, 0.03)
    if opts["sinkage_reference"] == "blade_tip":
        h = rng.uniform(0.1, 0.9) * s
        D = max(D, 1.2 * (s - h))
    s = min(s, 0.95 * D) if opts["sinkage_reference"] == "ballast" else s
    design = dict(D=D, h=h, L=rng.uniform(0.15, 0.8), s=s, m_hd=rng.uniform(0.3, 4), m_cc=rng.uniform(0, 60),
                  mu1=rng.uniform(0.05, 0.5), mu2=rng.uniform(0.05, 0.4))
    phi = math.radians(rng.uniform(4, 25))
    design["pitch"] = phi
    override = dict(K=rng.uniform(0.005, 0.06))
    if i % 5 == 3:  # every substrate at other strength and Bekker values
        override.update(phiF=math.radians(rng.uniform(5, 60)), c=rng.uniform(100, 8000), n=rng.uniform(0.2, 1.9),
                        kc=rng.uniform(0, 3e4), kphi=rng.uniform(2e4, 3e6))
    family = i % 8
    if family == 5:  # a high friction angle and a smooth drive, where the element holds and the bearing binds
        opts.update(bearing_check="on", sinkage="fixed", failure_criterion="paper")
        override.update(phiF=math.radians(rng.uniform(46, 58)), c=rng.uniform(1000, 8000))
        design["mu1"] = rng.uniform(0.05, 0.2)
    elif family == 6:  # strong soil, a tight slip limit and compaction growing with the Bekker sinkage
        opts.update(traction="janosi", sinkage="bekker", motion_resistance="compaction", load_sharing="distributed")
        override.update(phiF=math.radians(rng.uniform(10, 40)), c=rng.uniform(5000, 8000))
    if opts["sinkage"] == "bekker":  # drive.sinkage is unused then, but the CLI still checks it against the geometry
        design["s"] = 0.5 * D if opts["sinkage_reference"] == "ballast" else 0.5 * D + design["h"]
    if opts["sinkage_reference"] == "blade_tip" and opts["sinkage"] == "bekker":
        # a blade shorter than the Bekker depth of the blade tip at no payload on every substrate, so that
        # the ballast stays in the soil (the spec leaves the other case open)
        W0 = 2 * design["m_hd"] * tier.G / 2
        for _ in range(20):
            zs = [tier.bekker_sinkage(W0, D / 2 + h, design["L"], dict(sub, **override)) for sub in SUBSTRATES.values()]
            zmin = min(z for z in zs if z is not None) if any(z is not None for z in zs) else 0.0
            if h < 0.9 * zmin:
                break
            h = 0.5 * zmin if zmin > 0 else 0.5 * h
        design["h"] = h
        design["s"] = 0.5 * D + h
    r = D / 2 + h
    if opts["pitch_mode"] == "fixed_length":
        design["pitch"] = 2 * math.pi * r * math.tan(phi)
    # drawbar pull: zero in half the cases; a few cases pull hard enough to immobilise
    design["DP"] = 0.0 if i % 2 == 0 else (rng.uniform(0.5, 40) if i % 7 else rng.uniform(200, 2000))
    opts["max_slip"] = 0.2 if i % 3 == 0 else rng.choice([rng.uniform(0.02, 0.95), 1.0])
    if family == 6:
        opts["max_slip"] = rng.uniform(0.005, 0.05)
        design["DP"] = rng.uniform(1, 15)
    return design, opts, override, build_args(design, opts, override, i)


def build_args(design, opts, override, i):
    phi = design["pitch"] if opts["pitch_mode"] == "fixed_angle" else None
    D = design["D"]
    pitch_key = "drive.pitch_angle" if opts["pitch_mode"] == "fixed_angle" else "drive.pitch_length"
    pitch_val = f"{math.degrees(phi)!r} deg" if opts["pitch_mode"] == "fixed_angle" else repr(design["pitch"])
    sets = [f"drive.ballast_diameter={D!r}", f"drive.blade_height={design['h']!r}", f"{pitch_key}={pitch_val}",
            f"drive.length={design['L']!r}", f"drive.sinkage={design['s']!r}", f"drive.mass={design['m_hd']!r}",
            f"rover.payload={design['m_cc']!r}", f"contact.mu_drive={design['mu1']!r}",
            f"contact.mu_substrate={design['mu2']!r}"]
    if "K" in override:
        sets.append(f"substrate.shear_deformation_modulus={override['K']!r}")
    sets += [f"model.{k}={opts[k]}" for k in list(CORE) + list(TIER)]
    if opts["max_slip"] != 0.2 or i % 6 == 0:
        sets.append(f"model.max_slip={opts['max_slip']!r}")
    if design["DP"] != 0.0 or i % 4 == 0:
        sets.append(f"rover.drawbar_pull={design['DP']!r}")
    names = dict(phiF="friction_angle", c="cohesion", rho="density", n="bekker_n", kc="bekker_k_c", kphi="bekker_k_phi")
    for k, key in names.items():
        if k in override:
            v = f"{math.degrees(override[k])!r} deg" if k == "phiF" else repr(override[k])
            sets.append(f"substrate.{key}={v}")
    return sum((["--set", x] for x in sets), [])


CHECK_KEYS = ["bearing_capacity_pa", "contact_pressure_pa", "bearing_radius_m", "sinkage_m", "contact_width_m", "bearing_utilization", "compaction_resistance_n", "required_thrust_n",
              "gross_thrust_max_n", "slip", "speed_per_rev_m", "normal_force_n", "motor_torque_nm",
              "cost_of_transport", "utilization", "pitch_length_m", "pitch_angle_deg", "effective_radius_m",
              "elements_per_drive", "area_blade_m2", "area_ballast_m2", "area_wall_m2", "element_mass_kg",
              "friction_ballast_n", "friction_blade_n", "tau_max_pa", "sigma_at_max_shear_pa", "strength_pa",
              "principal_stresses_pa", "stress_tensor_pa", "surface_depth_m", "drive_load_n", "wall_force_n"]


def compare_check(st, label, got, want, opts):
    st.compare(label, "check.status", got.get("status", "ok"), want["status"])
    if want["status"] != "ok" or got.get("status", "ok") != "ok":
        return
    for key in CHECK_KEYS:
        if key not in got:
            st.notes.add(f"check JSON has no '{key}'" + (" (all tier options off)" if all(
                opts[k] == TIER[k][0] for k in TIER) else ""))
            continue
        w, g = want[key], got[key]
        # quantities of a disabled option: the CLI may print null (or 0); the reference value otherwise
        if g is None and ((key == "bearing_utilization" and opts["bearing_check"] == "off")
                          or (key == "slip" and opts["traction"] == "no_slip")
                          or (key == "gross_thrust_max_n" and opts["traction"] == "no_slip")):
            st.notes.add(f"check prints {key} = null when its option is off")
            continue
        st.compare(label, key, g, w)
    for key in ("fails", "limits_hold"):  # booleans; a tie at U = 1 is not a disagreement
        if key in got and got[key] != want[key] and abs(want["utilization"] - 1) > 1e-9:
            st.compare(label, key, got[key], want[key])


def compare_payload(st, label, got, want, opts, design, sub):
    st.statuses[want["status"]] = st.statuses.get(want["status"], 0) + 1
    st.compare(label, "payload.status", got.get("status"), want["status"])
    if got.get("status") != want["status"]:
        print(f"{label}: payload got {json.dumps(got)[:400]}; reference limit {want.get('limit')} m {want.get('m')}")
        return
    if want["status"] == "infeasible" and "limit" in got:
        if got["limit"] not in want["limits_at_0"]:
            st.compare(label, "payload.limit", got["limit"], want["limit"])
    if want["status"] in ("infeasible", "immobile"):
        compare_window(st, label, got, design, sub, opts)
    if want["status"] != "ok":
        return
    st.compare(label, "max_payload_kg", got["max_payload_kg"], want["m"], 1e-12)
    if "limit" in got:
        if got["limit"] != want["limit"] and len(want["limits_at_hi"]) > 1 and got["limit"] in want["limits_at_hi"]:
            pass
        else:
            st.compare(label, "payload.limit", got["limit"], want["limit"])
    else:
        st.notes.add("payload JSON has no 'limit'")
    res = want["res"]
    if want["limit"] == "buried" and got.get("sinkage_m") is not None:
        # At a buried answer z -> 2R the element areas go like sqrt(2R - z): a 1e-12 difference in z (within
        # both root finders' tolerance) moves U by ~1e-6. Compare the sinkage itself, then the rest at the
        # CLI's own z.
        st.compare(label, "payload.sinkage_m(buried)", got["sinkage_m"], res["sinkage_m"])
        res = tier.check(dict(design, m_cc=got["max_payload_kg"]), sub, opts, z_at=got["sinkage_m"])
    for key in CHECK_KEYS:
        if key in got and key in res and not isinstance(res[key], list):
            if got[key] is None and key in ("bearing_utilization", "slip", "gross_thrust_max_n"):
                continue
            st.compare(label, "payload." + key, got[key], res[key])
    lim = got.get("limits")
    if isinstance(lim, dict):
        st.compare(label, "limits.element", lim.get("element"), res["utilization"], 1e-12)
        wb = res["bearing_utilization"] if opts["bearing_check"] == "on" else None
        gb = lim.get("bearing")
        if wb is None and gb is not None:
            st.notes.add("payload limits.bearing is a number with bearing_check off")
        else:
            st.compare(label, "limits.bearing", gb, wb, 1e-12)
        ws = res["slip"] if opts["traction"] == "janosi" else None
        gs = lim.get("slip")
        if ws is None and gs is not None:
            st.notes.add("payload limits.slip is a number with traction no_slip")
        else:
            st.compare(label, "limits.slip", gs, ws, 1e-12)
    else:
        st.notes.add("payload JSON has no 'limits' object")
    # utilization_at_max: the spec does not say which utilisation; record which one it matches
    u = got.get("utilization_at_max")
    if u is not None:
        cands = {"element U": res["utilization"]}
        if opts["bearing_check"] == "on":
            cands["bearing U_b"] = res["bearing_utilization"]
        if opts["traction"] == "janosi":
            cands["slip/max_slip"] = res["slip"] / opts["max_slip"]
        cands["max of enabled"] = max(cands.values())
        hit = [k for k, v in cands.items() if abs(u - v) <= REL * max(abs(u), abs(v), 1e-12)]
        st.notes.add("utilization_at_max matches " + (" / ".join(hit) if hit else f"none of {sorted(cands)}"))


WINDOW_SCAN_TOP = 500.0  # paper_maarco.yaml's optimize.payload bound: the top of the window scan (docs/model.md §9.5)


def compare_window(st, label, got, design, sub, opts):
    """The first payload window of a rover that fails empty against the reference's own scan and bisection."""
    st.compare(label, "window_scan_top_kg", got.get("window_scan_top_kg"), WINDOW_SCAN_TOP)
    want = tier.payload_window(design, sub, opts, WINDOW_SCAN_TOP)
    st.windows[("found" if want and want["found"] else "none")] += 1
    if want is None or not want["found"]:
        st.compare(label, "window_min_payload_kg", got.get("window_min_payload_kg"), None)
        return
    st.compare(label, "window_min_payload_kg", got.get("window_min_payload_kg"), want["lower"], 1e-12)
    st.compare(label, "window_max_payload_kg", got.get("window_max_payload_kg"), want["upper"], 1e-12)
    st.compare(label, "window_open_above", got.get("window_open_above"), want["open_above"])
    st.compare(label, "limit_below", got.get("limit_below"), want["limit_below"])
    st.compare(label, "more_windows", got.get("more_windows"), want["more_windows"])


BASE_OPTS = dict(pitch_mode="fixed_angle", sinkage_reference="ballast", load_sharing="distributed",
                 failure_criterion="paper", sinkage="bekker", bearing_check="off", motion_resistance="compaction",
                 traction="janosi", max_slip=0.2)
# Hand-picked cases: the slip limit binding the payload (found by a random search of the reference), a
# drawbar pull no drive can give (immobile), and a rover too heavy for the Bekker balance (buried).
EXTRA = [
    (dict(D=0.106, h=0.022, L=0.312, s=0.017, m_hd=3.055, m_cc=20.0, mu1=0.342, mu2=0.099, pitch=0.149, DP=17.017),
     dict(BASE_OPTS, max_slip=0.014), dict(c=5934.784, phiF=1.034, rho=678.804, n=1.29, kc=16990.042,
                                          kphi=389451.024, K=0.054)),
    (dict(D=0.054, h=0.005, L=0.151, s=0.027, m_hd=0.543, m_cc=50.0, mu1=0.135, mu2=0.269, pitch=0.371, DP=6.513),
     dict(BASE_OPTS, max_slip=0.105), dict(c=7169.875, phiF=0.85, rho=517.412, n=0.632, kc=6327.651,
                                          kphi=973996.434, K=0.059)),
    (dict(D=0.058, h=0.03, L=0.169, s=0.021, m_hd=0.511, m_cc=10.0, mu1=0.205, mu2=0.098, pitch=0.261, DP=0.0),
     dict(BASE_OPTS, failure_criterion="mohr_coulomb", max_slip=0.074, bearing_check="on"),
     dict(c=7404.036, phiF=0.242, rho=711.749, n=0.743, kc=20976.198, kphi=114469.505, K=0.059)),
    (dict(D=0.048, h=0.009, L=0.319, s=0.0165, m_hd=2.25, m_cc=10.0, mu1=0.35, mu2=0.2, pitch=math.radians(10),
          DP=500.0), dict(BASE_OPTS), dict(K=0.025)),
    (dict(D=0.048, h=0.009, L=0.319, s=0.0165, m_hd=2.25, m_cc=3000.0, mu1=0.35, mu2=0.2, pitch=math.radians(10),
          DP=0.0), dict(BASE_OPTS, bearing_check="on", traction="no_slip"), dict(K=0.025)),
    (dict(D=0.048, h=0.009, L=0.319, s=0.0165, m_hd=2.25, m_cc=10.0, mu1=0.35, mu2=0.2, pitch=math.radians(10),
          DP=5.0), dict(BASE_OPTS, bearing_check="on", sinkage="fixed"), dict(K=0.025)),
    # a 40 N pull on light drives of the paper's grid: infeasible empty, with a window of payloads above
    # (docs/model.md §9.5, "Payload windows"): sandy loam and snow have one, the others none
    (dict(D=0.024, h=0.0045, L=0.319, s=0.0165, m_hd=2.25, m_cc=10.0, mu1=0.35, mu2=0.2, pitch=math.radians(10),
          DP=40.0), dict(BASE_OPTS, bearing_check="on"), dict()),
    (dict(D=0.0676, h=0.0126818, L=0.319, s=0.0165, m_hd=2.25, m_cc=10.0, mu1=0.35, mu2=0.2, pitch=math.radians(10),
          DP=40.0), dict(BASE_OPTS, bearing_check="on"), dict()),
    (dict(D=0.0785, h=0.0085909, L=0.319, s=0.0165, m_hd=2.25, m_cc=10.0, mu1=0.35, mu2=0.2, pitch=math.radians(10),
          DP=40.0), dict(BASE_OPTS, bearing_check="on"), dict()),
    # every option on, with each substrate file's own K (no override)
    (dict(D=0.048, h=0.009, L=0.319, s=0.0165, m_hd=2.25, m_cc=4.0, mu1=0.35, mu2=0.2, pitch=math.radians(10),
          DP=8.0), dict(BASE_OPTS, bearing_check="on"), dict()),
]


def run_case(binary, problem, st, check_status, i, design, opts, override, args):
    rc_c, out_c, err_c = run(binary, ["check", problem, "--json"] + args)
    rc_p, out_p, err_p = run(binary, ["payload", problem, "--json"] + args)
    label0 = f"case {i} {opts} design {design} substrate override {override}"
    if rc_c != 0 or rc_p != 0:
        # The reference has no rejection rules beyond the core's; report every refusal.
        st.failures += 1
        st.compared += 1
        print(f"{label0}: screwprop refused: check rc {rc_c} {err_c.strip()[:300]} | payload rc {rc_p} "
              f"{err_p.strip()[:300]}")
        return
    check, payload = json.loads(out_c), json.loads(out_p)
    for got_c, got_p in zip(check["results"], payload["results"]):
        name = got_c["substrate"]
        sub = dict(SUBSTRATES[name], **override)
        label = f"{label0} {name}"
        want = tier.check(design, sub, opts)
        check_status[want["status"]] = check_status.get(want["status"], 0) + 1
        compare_check(st, label, got_c, want, opts)
        compare_payload(st, label, got_p, tier.max_payload(design, sub, opts), opts, design, sub)


def main():
    warnings.simplefilter("ignore")  # scipy's IntegrationWarning at 1e-13 requested where 1e-16 is reached
    binary, problem = sys.argv[1], sys.argv[2]
    cases = int(sys.argv[3]) if len(sys.argv) > 3 else 64
    worst_self = tier.self_test()
    if not worst_self < 1e-12:
        print(f"tier_reference self test: worst relative error {worst_self} against closed forms / mpmath")
        return 1
    rng = random.Random(20261214)
    st = Stats()
    check_status = {}
    for i in range(cases):
        run_case(binary, problem, st, check_status, i, *make_case(i, rng))
    for j, (design, opts, override) in enumerate(EXTRA):
        opts = dict(opts)
        run_case(binary, problem, st, check_status, f"extra{j}", design, opts, override,
                 build_args(design, opts, override, 1))
    print(f"compare_tier_cli: {st.compared} values over {cases} designs x {len(SUBSTRATES)} substrates, "
          f"{st.failures} disagree beyond {REL} relative")
    print(f"check statuses {check_status}; payload statuses {st.statuses}; payload windows {st.windows}")
    for note in sorted(st.notes):
        print("note:", note)
    print("max relative difference per quantity:")
    for k in sorted(st.worst):
        print(f"  {k:28s} {st.worst[k]:.3g}")
    print(f"{st.compared - st.failures} passed, {st.failures} failed")
    return 1 if st.failures or st.compared == 0 else 0


if __name__ == "__main__":
    sys.exit(main())
