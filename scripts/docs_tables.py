#!/usr/bin/env python3
"""Keeps the tables the docs copy from the program equal to the program's own output.

usage: /usr/bin/python3 scripts/docs_tables.py --write [--bin PATH]   # rewrite the blocks
       /usr/bin/python3 scripts/docs_tables.py --check [--bin PATH]   # exit 1 when a block differs (a test)

Blocks (each between `<!-- NAME: begin -->` and `<!-- NAME: end -->`):
  docs/config.md  `screwprop keys --markdown`   every key of every section
  README.md       `screwprop exit codes`        the exit-code table of `screwprop --help`, as Markdown
  docs/model.md   `screwprop vocabulary`        one word per quantity: symbol, file key, the field of
                                                `check --json` / `payload --json` / the sweep CSV, the C++ member
                                                (read from src/report/json.cpp) and the unit; it fails when the
                                                program has a field the table lacks, or the table one it lacks
"""
import json
import os
import re
import subprocess
import sys
import tempfile

from generated_blocks import arguments, update

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def keys_tables(binary):
    return subprocess.run([binary, "keys", "--markdown"], check=True, capture_output=True, text=True).stdout


def exit_code_table(binary):
    """The `Exit codes:` footer of `screwprop --help` ("  CODE  meaning" lines) as a Markdown table."""
    text = subprocess.run([binary, "--help"], check=True, capture_output=True, text=True).stdout
    if "Exit codes:" not in text:
        sys.exit("docs_tables: `screwprop --help` has no `Exit codes:` footer")
    rows = []
    for line in text.split("Exit codes:", 1)[1].splitlines():
        m = re.match(r"^\s+(\d+)\s{2}(.+)$", line)
        if m:
            rows.append(f"| {m.group(1)} | {m.group(2).replace('|', chr(92) + '|')} |")
    return "| exit code | meaning |\n|---|---|\n" + "\n".join(rows) + "\n"


# symbol and meaning per field of `check --json` and `payload --json` (docs/model.md's words), and the input
# keys of the problem and substrate files. The JSON fields and keys are checked against the program's output.
VOCABULARY = [
    ("D", "ballast diameter", "drive.ballast_diameter", None),
    ("h", "blade height", "drive.blade_height", None),
    ("L", "drive length", "drive.length", None),
    ("s", "sinkage (the file's, `model.sinkage: fixed`)", "drive.sinkage", None),
    ("m_cc", "payload (console)", "rover.payload", None),
    ("μ1", "friction coefficient drive–soil", "contact.mu_drive", None),
    ("μ2", "friction coefficient soil–soil", "contact.mu_substrate", None),
    ("c", "cohesion", "substrate.cohesion", None),
    ("φ_F", "internal friction angle", "substrate.friction_angle", None),
    ("ρ", "soil density", "substrate.density", None),
    ("P", "pitch length", "drive.pitch_length", "pitch_length_m"),
    ("φ", "helix angle at r", "drive.pitch_angle", "pitch_angle_deg"),
    ("r", "effective radius (blade tip)", None, "effective_radius_m"),
    ("d", "depth of the surface below the axis", None, "surface_depth_m"),
    ("n_e", "elements sharing a drive's load", None, "elements_per_drive"),
    ("A_blade", "blade-face area of an element", None, "area_blade_m2"),
    ("A_ballast", "ballast-contact (top) area of an element", None, "area_ballast_m2"),
    ("A_wall", "wall (bottom) area of an element", None, "area_wall_m2"),
    ("V", "element volume", None, "element_volume_m3"),
    ("m_sub", "element mass", None, "element_mass_kg"),
    ("m_HD", "drive mass", "drive.mass", "drive_mass_kg"),
    ("m", "rover mass m_cc + 2 m_HD", None, "rover_mass_kg"),
    ("W", "drive load m g / 2", None, "drive_load_n"),
    ("N", "blade normal force", None, "normal_force_n"),
    ("F1", "ballast friction", None, "friction_ballast_n"),
    ("F2", "blade friction", None, "friction_blade_n"),
    ("N_w", "wall force", None, "wall_force_n"),
    ("τ", "motor torque per drive", None, "motor_torque_nm"),
    ("CoT", "cost of transport 4π τ / (m g P)", None, "cost_of_transport"),
    ("S", "element stress tensor (tension positive)", None, "stress_tensor_pa"),
    ("λ1, λ2, λ3", "principal stresses", None, "principal_stresses_pa"),
    ("τ_max", "maximum shear", None, "tau_max_pa"),
    ("σ_ms", "normal stress on the plane of maximum shear", None, "sigma_at_max_shear_pa"),
    ("τ_sub", "shear strength", None, "strength_pa"),
    ("U", "utilisation τ_max / τ_sub", None, "utilization"),
    ("U ≥ 1", "the element fails", None, "fails"),
    ("m_cc*", "maximum payload", None, "max_payload_kg"),
    ("U(m_cc*)", "utilisation at the maximum payload", None, "utilization_at_max"),
    ("τ(m_cc*)", "motor torque per drive at the maximum payload", None, "motor_torque_at_max_nm"),
    ("", "payload status: ok, infeasible, unbounded (tier: buried, immobile; sweep: invalid)", None, "status"),
    ("", "a sweep point's axis value as a factor of the file's value (CSV)", None, "x_factor"),
    ("", "the same for the y axis (CSV)", None, "y_factor"),
    ("", "why a sweep point is not `ok` (CSV)", None, "message"),
    ("", "margin evaluations of the payload search", None, "evaluations"),
]
UNITS = {"m": "m", "m2": "m²", "m3": "m³", "kg": "kg", "n": "N", "nm": "N m", "pa": "Pa", "deg": "deg"}


def code_members():
    """JSON field -> the C++ member it writes, read from the writers of src/report/json.cpp."""
    text = open(os.path.join(ROOT, "src", "report", "json.cpp")).read()
    check = text[text.index("to_json(const CheckResult& r)"):]
    check = check[:check.index("\n}\n")]
    prefix = {"g.": "CheckResult::geometry.", "s.": "CheckResult::steady.", "r.": "CheckResult::"}
    out = {}
    for field, expr in re.findall(r'\{"(\w+)", (?:\{)?([a-z]\.[\w.]+)', check):
        out[field] = prefix.get(expr[:2], "") + expr[2:]
    out["stress_tensor_pa"] = "CheckResult::element.tensor"
    payload = text[text.index("to_json(const PayloadResult& r)"):]
    for field, expr in re.findall(r'\{"(\w+)", r\.status == PayloadStatus::ok \? nlohmann::json\(r\.(\w+)\)', payload):
        out[field] = "PayloadResult::" + expr
    out["status"], out["evaluations"] = "PayloadResult::status", "PayloadResult::evaluations"
    out["motor_torque_at_max_nm"] = "motor_torque_at_max()"
    out["utilization"] = "CheckResult::utilization"
    return out


def vocabulary_table(binary):
    problem = os.path.join(ROOT, "problems", "paper_maarco.yaml")
    run = lambda *a: json.loads(subprocess.run([binary, *a, problem, "--substrate", "snow", "--json"], check=True,
                                               capture_output=True, text=True).stdout)
    check, payload = run("check")["results"][0], run("payload")["results"][0]
    fields = set(check) | set(payload)
    with tempfile.TemporaryDirectory() as tmp:
        subprocess.run([binary, "sweep", problem, "--x", "drive.ballast_diameter=1x:2x:2", "--y",
                        "drive.blade_height=1x:2x:2", "--substrate", "snow", "--out", tmp], check=True,
                       capture_output=True)
        with open(os.path.join(tmp, "snow.csv")) as f:
            columns = f.readline().strip().split(",")
    fields |= {c for c in columns if not c.startswith(("drive.ballast_diameter", "drive.blade_height"))}
    # `screwprop keys`: "KEY  UNIT  RANGE  FILE  SYMBOL: meaning" per key; the symbol is the table's, in ASCII.
    keys = {}
    for line in subprocess.run([binary, "keys"], check=True, capture_output=True, text=True).stdout.splitlines():
        m = re.match(r"^([a-z_.]+)\s{2,}(.+?)\s{2,}.+?\s{2,}(?:required|optional)\s{2,}(?:(\S+): )?", line)
        if m:
            keys[m.group(1)] = (m.group(2), m.group(3))
    ascii_symbol = lambda sym: sym.replace("φ", "phi").replace("μ", "mu").replace("ρ", "rho")
    members = code_members()
    listed = {f for _, _, _, f in VOCABULARY if f}
    ignored = {"substrate", "name", "problem", "command", "git_revision", "options", "overrides"}
    missing = sorted(fields - listed - ignored)
    if missing:
        sys.exit("docs_tables: `check --json` / `payload --json` / the sweep CSV have fields the vocabulary lacks (add them to "
                 "VOCABULARY in scripts/docs_tables.py): " + ", ".join(missing))
    rows = []
    for symbol, meaning, key, field in VOCABULARY:
        if field and field not in fields:
            sys.exit(f"docs_tables: the vocabulary names a field `{field}` that `check --json` and `payload --json` lack")
        unit = UNITS.get(field.rsplit("_", 1)[1], "–") if field and "_" in field else "–"
        if key:
            name = key.removeprefix("substrate.")
            if name not in keys:
                sys.exit(f"docs_tables: the vocabulary names a key `{key}` that `screwprop keys` lacks")
            if keys[name][1] != ascii_symbol(symbol):
                sys.exit(f"docs_tables: `screwprop keys` calls `{key}` {keys[name][1]}, the vocabulary {symbol}: "
                         "one of them is to change")
            if not field:
                unit = keys[name][0].replace("^2", "²").replace("^3", "³").replace("-", "–")
        rows.append(f"| {symbol} | {meaning} | {f'`{key}`' if key else ''} | {f'`{field}`' if field else ''} | "
                    f"{f'`{members[field]}`' if field in members else ''} | {unit} |")
    return ("| symbol | meaning | file key | JSON field / CSV column | in the code | unit |\n"
            "|---|---|---|---|---|---|\n" + "\n".join(rows) + "\n")


BLOCKS = [
    ("docs/config.md", "screwprop keys --markdown", keys_tables),
    ("README.md", "screwprop exit codes", exit_code_table),
    ("docs/model.md", "screwprop vocabulary", vocabulary_table),
]


def main():
    ap = arguments(__doc__)
    ap.add_argument("--bin", default=os.path.join(ROOT, "build", "release", "bin", "screwprop"))
    args = ap.parse_args()
    update([(doc, name, make(args.bin)) for doc, name, make in BLOCKS], args.write, "docs_tables")


if __name__ == "__main__":
    main()
