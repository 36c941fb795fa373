"""The DEM campaign file (problems/dem/campaign.yaml): read strictly, checked against the rig's geometry
rules before any run starts, and expanded into the list of runs with their dependencies (docs/dem.md).

Every fault is a CampaignError naming the file and the key; the command turns it into exit status 2."""
from __future__ import annotations

import dataclasses
import difflib
import hashlib
import math
import shutil
from dataclasses import dataclass, field

import yaml

import units
from decks import Material, Wall, rayleigh_time
from drive_mesh import DriveGeometry


class CampaignError(ValueError):
    pass


# The schema: section -> {key: dimension}; a dict value is a nested map, "list:DIM" a list of quantities.
_MATERIAL = {"diameters": "list:length", "mass_fractions": "list:number", "density": "density",
             "youngs_modulus": "pressure", "poisson_ratio": "number", "friction": "number",
             "rolling_friction": "number", "restitution": "number", "cohesion_energy_density": "energy density"}
_BED = {"length": "length", "width": "length", "depth": "length"}
_DRIVE = {"ballast_diameter": "length", "blade_height": "length", "pitch_length": "length", "length": "length",
          "blade_thickness": "length"}
_CASE = {"material": "name", "geometry": "name", "load": "force", "slip": "number"}
_SCHEMA = {
    "name": "name",
    "engine": {"executable": "name", "parallel_runs": "number"},
    "timestep": {"rayleigh_fraction": "number", "check_fraction_max": "number"},
    "wall": {"youngs_modulus": "pressure", "poisson_ratio": "number", "restitution": "number",
             "grain_friction": "number", "grain_rolling_friction": "number"},
    "materials": ("map", _MATERIAL),
    "beds": {"screw": _BED, "plate": _BED, "shear": _BED},
    "pour": {"packing_at_insertion": "number", "settle_time": "time", "settle_velocity": "speed", "seed": "number"},
    "bevameter": {"plate_widths": "list:length", "press_to": "number", "press_speed": "speed",
                  "shear_pressures": "list:pressure", "shear_displacement": "length", "shear_speed": "speed",
                  "interface_pressures": "list:pressure"},
    "drives": ("map", _DRIVE),
    "screw_runs": {"rotation_rate": "rate", "loads": "list:force", "slips": "list:number",
                   "drawbar_pulls": "list:force", "pull_load": "force", "pull_geometry": "name",
                   "travel_revolutions": "number", "servo_gain": "speed", "servo_speed_max": "speed",
                   "pull_gain": "speed per force", "print_interval": "time"},
    "seeds": {"case": _CASE, "extra": "list?:number"},
    "convergence": {"case": _CASE, "rotation_factor": "number", "diameter_factor": "number",
                    "bed_factor": "number", "modulus_factor": "number"},
    "held_out": {"geometries": "list:name", "pull_controlled": "bool"},
    "geometry_rules": {"blade_height_min_diameters": "number", "wall_clearance_tip_radii": "number",
                       "floor_clearance_tip_radii": "number", "plate_width_min_diameters": "number"},
}


def _read(node, schema, where: str, path: str):
    """`node` checked against `schema`: unknown keys (with a did-you-mean), missing keys and bad values are
    CampaignErrors naming the dotted key."""
    if isinstance(schema, tuple):                      # ("map", entry schema): user-named entries
        if not isinstance(node, dict) or not node:
            raise CampaignError(f"{where}: key '{path}': expected a map of named entries")
        return {str(k): _read(v, schema[1], where, f"{path}.{k}") for k, v in node.items()}
    if isinstance(schema, dict):
        if not isinstance(node, dict):
            raise CampaignError(f"{where}: key '{path}': expected a map")
        for key in node:
            if key not in schema:
                near = difflib.get_close_matches(str(key), list(schema), n=1)
                hint = f" (did you mean '{near[0]}'?)" if near else ""
                raise CampaignError(f"{where}: key '{_join(path, key)}': unknown key{hint}")
        out = {}
        for key, sub in schema.items():
            if key not in node:
                raise CampaignError(f"{where}: key '{_join(path, key)}': missing")
            out[key] = _read(node[key], sub, where, _join(path, key))
        return out
    try:
        if schema == "name":
            if not isinstance(node, str) or not node.replace("_", "").isalnum():
                raise units.QuantityError(f"expected a name of letters, digits and '_', got {node!r}")
            return node
        if schema == "bool":
            if not isinstance(node, bool):
                raise units.QuantityError(f"expected true or false, got {node!r}")
            return node
        if schema.startswith("list"):            # "list:DIM" non-empty, "list?:DIM" may be empty
            may_be_empty = schema.startswith("list?")
            if not isinstance(node, list) or (not node and not may_be_empty):
                raise units.QuantityError(f"expected a {'' if may_be_empty else 'non-empty '}list, got {node!r}")
            return [_read(v, schema.split(":", 1)[1], where, f"{path}[{i}]") for i, v in enumerate(node)]
        return units.parse(node, schema)
    except units.QuantityError as e:
        raise CampaignError(f"{where}: key '{path}': {e}") from None


def _join(path: str, key) -> str:
    return f"{path}.{key}" if path else str(key)


@dataclass(frozen=True)
class Run:
    """One engine run: its id, kind, the runs it needs first, and everything its deck is made from."""
    id: str
    kind: str                 # bed | plate | shear | interface | screw | pull
    needs: tuple
    spec: dict = field(hash=False, compare=False)
    group: str = "main"       # main | seed | convergence
    held_out: bool = False


@dataclass
class Campaign:
    path: str
    sha256: str
    raw: dict
    materials: dict
    wall: Wall
    drives: dict
    runs: list

    def run(self, run_id: str) -> Run:
        return next(r for r in self.runs if r.id == run_id)


def load(path: str, check_engine: bool = True) -> Campaign:
    try:
        with open(path, "rb") as f:
            text = f.read()
    except OSError as e:
        raise CampaignError(f"{path}: cannot read: {e.strerror}") from None
    try:
        node = yaml.safe_load(text)
    except yaml.YAMLError as e:
        raise CampaignError(f"{path}: not valid YAML: {e}") from None
    c = _read(node, _SCHEMA, path, "")
    _check_values(c, path, check_engine)
    materials = {name: _material(name, m) for name, m in c["materials"].items()}
    wall = Wall(**c["wall"])
    drives = {name: DriveGeometry(d["ballast_diameter"], d["blade_height"], d["pitch_length"], d["length"],
                                  d["blade_thickness"]) for name, d in c["drives"].items()}
    camp = Campaign(path, hashlib.sha256(text).hexdigest(), c, materials, wall, drives, [])
    _check_geometry(camp, path)
    camp.runs = _plan(camp)
    return camp


def _material(name: str, m: dict) -> Material:
    return Material(name, tuple(m["diameters"]), tuple(m["mass_fractions"]), m["density"], m["youngs_modulus"],
                    m["poisson_ratio"], m["friction"], m["rolling_friction"], m["restitution"],
                    m["cohesion_energy_density"])


def _check_values(c: dict, where: str, check_engine: bool) -> None:
    def bad(key, msg):
        raise CampaignError(f"{where}: key '{key}': {msg}")

    exe = c["engine"]["executable"]
    if check_engine and shutil.which(exe) is None:
        bad("engine.executable", f"'{exe}' is not on PATH (Debian's package liggghts; bash scripts/setup-deps)")
    if c["engine"]["parallel_runs"] < 1 or c["engine"]["parallel_runs"] != int(c["engine"]["parallel_runs"]):
        bad("engine.parallel_runs", "must be a whole number >= 1")
    ts = c["timestep"]
    if not 0 < ts["rayleigh_fraction"] <= ts["check_fraction_max"]:
        bad("timestep.rayleigh_fraction", f"{ts['rayleigh_fraction']} must be in (0, check_fraction_max = "
                                          f"{ts['check_fraction_max']}]: above it the timestep exceeds the "
                                          "stability limit the engine checks")
    if not 0 < ts["check_fraction_max"] <= 0.5:
        bad("timestep.check_fraction_max", "must be in (0, 0.5]")
    for name, m in c["materials"].items():
        k = f"materials.{name}"
        if len(m["diameters"]) != len(m["mass_fractions"]):
            bad(f"{k}.mass_fractions", "needs one fraction per diameter")
        if abs(sum(m["mass_fractions"]) - 1.0) > 1e-9 or min(m["mass_fractions"]) <= 0:
            bad(f"{k}.mass_fractions", "must be positive and add up to 1")
        for key in ("density", "youngs_modulus"):
            if m[key] <= 0:
                bad(f"{k}.{key}", "must be positive")
        if min(m["diameters"]) <= 0:
            bad(f"{k}.diameters", "must be positive")
        if not 0 <= m["poisson_ratio"] < 0.5:
            bad(f"{k}.poisson_ratio", "must be in [0, 0.5)")
        if not 0 < m["restitution"] <= 1:
            bad(f"{k}.restitution", "must be in (0, 1]")
        for key in ("friction", "rolling_friction", "cohesion_energy_density"):
            if m[key] < 0:
                bad(f"{k}.{key}", "must not be negative")
    for key in ("slips",):
        for i, s in enumerate(c["screw_runs"][key]):
            if not 0 <= s < 1:
                bad(f"screw_runs.{key}[{i}]", "a slip must be in [0, 1)")
    for key in ("loads",):
        for i, v in enumerate(c["screw_runs"][key]):
            if v <= 0:
                bad(f"screw_runs.{key}[{i}]", "must be positive")
    if c["screw_runs"]["pull_geometry"] not in c["drives"]:
        bad("screw_runs.pull_geometry", f"no drive '{c['screw_runs']['pull_geometry']}' in drives")
    for sec in ("seeds", "convergence"):
        case = c[sec]["case"]
        if case["material"] not in c["materials"]:
            bad(f"{sec}.case.material", f"no material '{case['material']}'")
        if case["geometry"] not in c["drives"]:
            bad(f"{sec}.case.geometry", f"no drive '{case['geometry']}'")
        if case["load"] not in c["screw_runs"]["loads"] or case["slip"] not in c["screw_runs"]["slips"]:
            bad(f"{sec}.case", "must be one of the campaign's screw runs (a load of screw_runs.loads and a slip "
                               "of screw_runs.slips)")
    for i, g in enumerate(c["held_out"]["geometries"]):
        if g not in c["drives"]:
            bad(f"held_out.geometries[{i}]", f"no drive '{g}'")
    widths = sorted(c["bevameter"]["plate_widths"])
    if len(widths) < 2 or widths[-1] < 2 * widths[0]:
        bad("bevameter.plate_widths", "needs two widths at least, the largest >= 2x the smallest")
    for key in ("shear_pressures", "interface_pressures"):
        if len(c["bevameter"][key]) < 3:
            bad(f"bevameter.{key}", "needs three pressures at least")
    if c["bevameter"]["press_to"] < 0.5:
        bad("bevameter.press_to", "must be >= 0.5 (z/b): bearing failure must show")


def _check_geometry(camp: Campaign, where: str) -> None:
    """The rig's geometry rules: blades of >= 4 grain diameters, walls >= one tip radius from the tips, the
    floor >= one tip radius below the tips once the ballast reaches the surface, plates >= 10 grains wide,
    and a bed long enough for one drive length plus the steady window at the lowest slip."""
    c, rules = camp.raw, camp.raw["geometry_rules"]
    bed = c["beds"]["screw"]
    sr = c["screw_runs"]
    for mname, m in camp.materials.items():
        for dname, g in camp.drives.items():
            key = f"drives.{dname}"
            if g.blade_height < rules["blade_height_min_diameters"] * m.d_mean:
                raise CampaignError(f"{where}: key '{key}.blade_height': {g.blade_height * 1e3:g} mm is under "
                                    f"{rules['blade_height_min_diameters']:g} grain diameters of material "
                                    f"'{mname}' ({m.d_mean * 1e3:g} mm each)")
            if g.blade_thickness >= g.pitch:
                raise CampaignError(f"{where}: key '{key}.blade_thickness': must be below the pitch")
        for i, b in enumerate(c["bevameter"]["plate_widths"]):
            if b < rules["plate_width_min_diameters"] * m.d_mean:
                raise CampaignError(f"{where}: key 'bevameter.plate_widths[{i}]': {b * 1e3:g} mm is under "
                                    f"{rules['plate_width_min_diameters']:g} grain diameters of material '{mname}'")
    for dname, g in camp.drives.items():
        r = g.tip_radius
        if bed["width"] < 2 * r + 2 * rules["wall_clearance_tip_radii"] * r:
            raise CampaignError(f"{where}: key 'beds.screw.width': {bed['width'] * 1e3:g} mm leaves the side walls "
                                f"closer than {rules['wall_clearance_tip_radii']:g} tip radius to the tips of drive "
                                f"'{dname}' (needs {(2 + 2 * rules['wall_clearance_tip_radii']) * r * 1e3:g} mm)")
        if bed["depth"] < g.blade_height + rules["floor_clearance_tip_radii"] * r:
            raise CampaignError(f"{where}: key 'beds.screw.depth': {bed['depth'] * 1e3:g} mm puts the floor closer "
                                f"than {rules['floor_clearance_tip_radii']:g} tip radius below the tips of drive "
                                f"'{dname}' once its ballast reaches the surface (needs "
                                f"{(g.blade_height + rules['floor_clearance_tip_radii'] * r) * 1e3:g} mm)")
        m_big = max(m.d_mean for m in camp.materials.values())
        need = (2 * rules["wall_clearance_tip_radii"] * r + 2 * g.length
                + sr["travel_revolutions"] * (1 - min(sr["slips"])) * g.pitch
                + 2 * m_big)   # the start one grain off the clearance, and a chunk's overshoot before the stop check
        if bed["length"] < need:
            raise CampaignError(f"{where}: key 'beds.screw.length': {bed['length'] * 1e3:g} mm is too short for "
                                f"drive '{dname}' to travel one drive length and {sr['travel_revolutions']:g} "
                                f"revolutions at slip {min(sr['slips']):g} with the end walls one tip radius "
                                f"away (needs {need * 1e3:.1f} mm)")
    dt = c["timestep"]["rayleigh_fraction"] * min(rayleigh_time(m) for m in camp.materials.values())
    vmax = c["screw_runs"]["servo_speed_max"]
    skin = 0.25 * min(m.d_mean for m in camp.materials.values())
    if vmax * dt > 0.5 * skin:
        raise CampaignError(f"{where}: key 'screw_runs.servo_speed_max': moves the drive more than half the "
                            "neighbour skin in one timestep")


def timestep(camp: Campaign, m: Material) -> float:
    return camp.raw["timestep"]["rayleigh_fraction"] * rayleigh_time(m)


def _scaled(m: Material, diameter=1.0, modulus=1.0, suffix="") -> Material:
    return dataclasses.replace(m, name=m.name + suffix, diameters=tuple(d * diameter for d in m.diameters),
                               youngs_modulus=m.youngs_modulus * modulus)


def _mm(x: float) -> str:
    return f"{x * 1e3:g}"


def _plan(camp: Campaign) -> list:
    """Every run of the campaign, beds first, each with the bed run it restarts from."""
    c = camp.raw
    sr, bev = c["screw_runs"], c["bevameter"]
    base_seed = int(c["pour"]["seed"])
    held = set(c["held_out"]["geometries"])
    runs: list[Run] = []
    beds: dict[tuple, str] = {}

    def bed(material: Material, bed_name: str, seed: int, scale: float = 1.0, group: str = "main") -> str:
        key = (material.name, bed_name, seed, scale)
        if key not in beds:
            size = {k: v * (scale if k in ("width", "depth") else 1.0) for k, v in c["beds"][bed_name].items()}
            rid = f"bed-{material.name}-{bed_name}-s{seed}" + (f"-x{scale:g}" if scale != 1.0 else "")
            runs.append(Run(rid, "bed", (), {"material": material, "bed": bed_name, "size": size, "seed": seed},
                            group))
            beds[key] = rid
        return beds[key]

    for mname, m in camp.materials.items():
        pb, sb = bed(m, "plate", base_seed), bed(m, "shear", base_seed)
        for b in bev["plate_widths"]:
            runs.append(Run(f"plate-{mname}-b{_mm(b)}mm", "plate", (pb,), {"material": m, "width": b}))
        for p in bev["shear_pressures"]:
            runs.append(Run(f"shear-{mname}-p{p / 1e3:g}kPa", "shear", (sb,), {"material": m, "pressure": p}))
        for p in bev["interface_pressures"]:
            runs.append(Run(f"interface-{mname}-p{p / 1e3:g}kPa", "interface", (sb,),
                            {"material": m, "pressure": p}))
    for mname, m in camp.materials.items():
        scr = bed(m, "screw", base_seed)
        for gname in camp.drives:
            for load in sr["loads"]:
                for slip in sr["slips"]:
                    runs.append(Run(f"screw-{mname}-{gname}-W{load:g}N-i{slip:g}", "screw", (scr,),
                                    {"material": m, "geometry": gname, "load": load, "slip": slip,
                                     "rate": sr["rotation_rate"]}, "main", gname in held))
        for dp in sr["drawbar_pulls"]:
            g = sr["pull_geometry"]
            runs.append(Run(f"pull-{mname}-{g}-W{sr['pull_load']:g}N-DP{dp:g}N", "pull", (scr,),
                            {"material": m, "geometry": g, "load": sr["pull_load"], "pull": dp,
                             "rate": sr["rotation_rate"]}, "main", bool(c["held_out"]["pull_controlled"])))
    sc = c["seeds"]["case"]
    for seed in c["seeds"]["extra"]:
        m = camp.materials[sc["material"]]
        runs.append(Run(f"screw-{m.name}-{sc['geometry']}-W{sc['load']:g}N-i{sc['slip']:g}-s{int(seed)}", "screw",
                        (bed(m, "screw", int(seed), group="seed"),),
                        {"material": m, "geometry": sc["geometry"], "load": sc["load"], "slip": sc["slip"],
                         "rate": sr["rotation_rate"], "seed": int(seed)}, "seed"))
    cc, conv = c["convergence"]["case"], c["convergence"]
    m = camp.materials[cc["material"]]
    base = {"geometry": cc["geometry"], "load": cc["load"], "slip": cc["slip"], "rate": sr["rotation_rate"]}
    variants = [("rate", m, 1.0, {"rate": sr["rotation_rate"] * conv["rotation_factor"]}),
                ("diameter", _scaled(m, diameter=conv["diameter_factor"], suffix="_d" + f"{conv['diameter_factor']:g}"),
                 1.0, {}),
                ("bed", m, conv["bed_factor"], {}),
                ("modulus", _scaled(m, modulus=conv["modulus_factor"], suffix="_E" + f"{conv['modulus_factor']:g}"),
                 1.0, {})]
    for label, mat, scale, extra in variants:
        b = bed(mat, "screw", base_seed, scale, group="convergence")
        spec = dict(base, material=mat, bed_scale=scale, **extra)
        runs.append(Run(f"conv-{label}-{m.name}-{cc['geometry']}-W{cc['load']:g}N-i{cc['slip']:g}", "screw", (b,),
                        spec, "convergence"))
    return runs
