"""LIGGGHTS input decks of the DEM rig: pour a bed, press a plate, shear a box, drag the interface plate, drive
a screw. Each function returns the deck's text; the run folder holds it beside what the run wrote.

Units are SI throughout (LIGGGHTS `units si`). Atom type 1 is the grain, type 2 the wall material (drive,
plates). The contact law is Hertz-Mindlin with history, elastic-plastic spring-dashpot rolling resistance
(`rolling_friction epsd2`) and, for cohesive materials, simplified JKR cohesion (`cohesion sjkr`) between grains
only (the grain-wall cohesion energy density is 0: nothing sticks to the drive).
"""
from __future__ import annotations

import math
from dataclasses import dataclass


@dataclass(frozen=True)
class Material:
    name: str
    diameters: tuple            # m
    mass_fractions: tuple
    density: float              # kg/m^3
    youngs_modulus: float       # Pa
    poisson_ratio: float
    friction: float
    rolling_friction: float
    restitution: float
    cohesion_energy_density: float   # J/m^3

    @property
    def d_mean(self) -> float:
        return sum(d * w for d, w in zip(self.diameters, self.mass_fractions))

    @property
    def d_min(self) -> float:
        return min(self.diameters)


@dataclass(frozen=True)
class Wall:
    youngs_modulus: float
    poisson_ratio: float
    restitution: float
    grain_friction: float
    grain_rolling_friction: float


def rayleigh_time(m: Material) -> float:
    """The Rayleigh time of the smallest grain, as fix check/timestep/gran computes it."""
    shear_modulus = m.youngs_modulus / (2.0 * (1.0 + m.poisson_ratio))
    r = 0.5 * m.d_min
    return math.pi * r * math.sqrt(m.density / shear_modulus) / (0.1631 * m.poisson_ratio + 0.8766)


def _contact_model(m: Material) -> str:
    """Hertz-Mindlin with history and elastic-plastic spring-dashpot rolling resistance (epsd2); with
    cohesion, SJKR whose attraction the Coulomb limit of the tangential force does not see
    (tangential_reduce on). Both choices were measured (docs/dem.md): with constant-torque rolling resistance
    (cdt), or with the tangential limit raised by the attraction, a cohesive bed never comes to rest (its grains
    keep an rms speed of 0.1-0.3 m/s: the contact law feeds energy in)."""
    if m.cohesion_energy_density > 0:
        return "model hertz tangential history cohesion sjkr rolling_friction epsd2"
    return "model hertz tangential history rolling_friction epsd2"


def _model_keywords(m: Material) -> str:
    """The contact models' own keywords: LIGGGHTS wants them after every other argument of the command."""
    return " tangential_reduce on" if m.cohesion_energy_density > 0 else ""


def header(m: Material, w: Wall, box: tuple, periodic: str, dt: float, check_fraction: float,
           restart: str | None, steps: int) -> str:
    """Box, materials, contact law and the timestep check common to every deck. The check runs every 1000
    steps, or ten times in a shorter run, so that its fractions are printed at the run's last thermo line."""
    (x0, x1), (y0, y1), (z0, z1) = box
    bounds = " ".join("p" if axis in periodic else "f" for axis in "xy") + " fm"
    skin = 0.25 * m.d_mean
    lines = ["atom_style granular", "atom_modify map array", f"boundary {bounds}", "newton off",
             "communicate single vel yes", "units si"]
    if restart:
        lines.append(f"read_restart {restart}")
    else:
        lines += [f"region domain block {x0:.9g} {x1:.9g} {y0:.9g} {y1:.9g} {z0:.9g} {z1:.9g} units box",
                  "create_box 2 domain"]
    mu_gw, rf_gw = w.grain_friction, w.grain_rolling_friction
    lines += [f"neighbor {skin:.6g} bin", "neigh_modify delay 0",
              f"fix m1 all property/global youngsModulus peratomtype {m.youngs_modulus:.9g} {w.youngs_modulus:.9g}",
              f"fix m2 all property/global poissonsRatio peratomtype {m.poisson_ratio:.9g} {w.poisson_ratio:.9g}",
              "fix m3 all property/global coefficientRestitution peratomtypepair 2 "
              f"{m.restitution:.9g} {w.restitution:.9g} {w.restitution:.9g} {w.restitution:.9g}",
              f"fix m4 all property/global coefficientFriction peratomtypepair 2 {m.friction:.9g} {mu_gw:.9g} "
              f"{mu_gw:.9g} {mu_gw:.9g}",
              "fix m5 all property/global coefficientRollingFriction peratomtypepair 2 "
              f"{m.rolling_friction:.9g} {rf_gw:.9g} {rf_gw:.9g} {rf_gw:.9g}"]
    if m.cohesion_energy_density > 0:
        lines.append("fix m6 all property/global cohesionEnergyDensity peratomtypepair 2 "
                     f"{m.cohesion_energy_density:.9g} 0 0 0")
    lines += [f"pair_style gran {_contact_model(m)}{_model_keywords(m)}", "pair_coeff * *", f"timestep {dt:.9g}",
              f"fix ts all check/timestep/gran {_check_interval(steps)} {check_fraction:.6g} "
              f"{check_fraction:.6g} error yes"]
    return "\n".join(lines) + "\n"


def _check_interval(steps: int) -> int:
    """Every 1000 steps, or a divisor of the thermo interval (1000) that gives ten checks in a short run."""
    return next(n for n in (1000, 500, 250, 100, 50, 10, 1) if n <= max(1, steps // 10))


def primitive_walls(m: Material, box: tuple, periodic: str, floor: float | None = None) -> str:
    """Fixed frictional walls of the wall material on every non-periodic side and the floor."""
    (x0, x1), (y0, y1), (z0, _) = box
    model = _contact_model(m)
    kw = _model_keywords(m)
    out = [f"fix wfloor all wall/gran {model} primitive type 2 zplane {z0 if floor is None else floor:.9g}{kw}"]
    for axis, (lo, hi) in (("x", (x0, x1)), ("y", (y0, y1))):
        if axis not in periodic:
            out.append(f"fix w{axis}lo all wall/gran {model} primitive type 2 {axis}plane {lo:.9g}{kw}")
            out.append(f"fix w{axis}hi all wall/gran {model} primitive type 2 {axis}plane {hi:.9g}{kw}")
    return "\n".join(out) + "\n"


def _grain_templates(m: Material, seed: int) -> str:
    lines, parts = [], []
    for k, (d, frac) in enumerate(zip(m.diameters, m.mass_fractions), start=1):
        lines.append(f"fix pts{k} all particletemplate/sphere {_prime(seed, k)} atom_type 1 density constant "
                     f"{m.density:.9g} radius constant {0.5 * d:.9g}")
        parts.append(f"pts{k} {frac:.9g}")
    lines.append(f"fix pdd all particledistribution/discrete {_prime(seed, 11)} {len(parts)} {' '.join(parts)}")
    return "\n".join(lines) + "\n"


def _grain_mass(m: Material) -> float:
    """The mean grain's mass: every platen grain gets it, so that equal forces give equal accelerations and
    the platen moves as one body."""
    return m.density * math.pi / 6.0 * m.d_mean ** 3


def _prime(seed: int, k: int) -> int:
    """LIGGGHTS wants large prime seeds: the smallest prime above 10007 * (seed * 13 + k)."""
    n = 10007 * (seed * 13 + k) + 1
    while any(n % p == 0 for p in range(2, int(n ** 0.5) + 1)):
        n += 1
    return n


def _settle_until_still(velocity: float, chunk: int = 1000, chunks: int = 40, label: str = "settle") -> str:
    """Go on settling, `chunk` steps at a time (at most `chunks` times), until the grains' rms speed is
    below `velocity`: the fill must have landed before it is struck off, and a cohesive bed takes longer to
    come to rest than a cohesionless one. The speed reached is printed for the run's meta.json."""
    return (f"variable vrms equal sqrt(2*ke/mass(all))\nvariable {label} loop {chunks}\nlabel {label}\n"
            f'if "${{vrms}} < {velocity:.9g}" then "jump SELF {label}_done"\n'
            f"run {chunk}\nnext {label}\njump SELF {label}\nlabel {label}_done\n"
            f'print "screwprop: {label}: rms speed ${{vrms}}"\n')


def fill_height(depth: float, packing: float, m: Material) -> float:
    """Height of the loose fill that settles to more than `depth`: the beds settle to a solid fraction of
    0.54-0.60 (measured), and insert/pack reaches less than `packing` in a narrow box, so the fill is depth x
    0.9 / packing high, plus two grains; the strike-off removes what is above `depth`."""
    return depth * 0.9 / packing + 2 * m.d_mean


def pour_deck(m: Material, w: Wall, box: tuple, periodic: str, depth: float, dt: float, check_fraction: float,
              packing: float, settle_time: float, seed: int, restart_out: str, dump_out: str,
              settle_velocity: float) -> str:
    """Rain grains into the box at a loose packing, settle, strike off everything above `depth`, settle
    again until the grains are still, and write the restart file and the grains' positions (for the surface,
    density and porosity)."""
    (x0, x1), (y0, y1), (z0, _) = box
    fill_top = z0 + fill_height(depth, packing, m)
    pad = 0.5 * max(m.diameters) * 1.01
    lo = lambda a, axis: a if axis in periodic else a + pad
    hi = lambda a, axis: a if axis in periodic else a - pad
    settle = max(1, int(round(settle_time / dt)))
    return (header(m, w, box, periodic, dt, check_fraction, None, settle + max(1, settle // 2)) + primitive_walls(m, box, periodic)
            + "fix gravi all gravity 9.81 vector 0 0 -1\n" + _grain_templates(m, seed)
            + f"region fill block {lo(x0, 'x'):.9g} {hi(x1, 'x'):.9g} {lo(y0, 'y'):.9g} {hi(y1, 'y'):.9g} "
              f"{z0 + pad:.9g} {fill_top:.9g} units box\n"
            + f"fix ins all insert/pack seed {_prime(seed, 17)} distributiontemplate pdd insert_every once "
              f"overlapcheck yes all_in yes vel constant 0 0 -0.05 region fill volumefraction_region {packing:.6g} "
              "ntry_mc 10000\n"
            + "fix integr all nve/sphere\n"
            + "compute rke all erotate/sphere\n"
            + "thermo_style custom step atoms ke c_rke f_ts[1] f_ts[2]\nthermo 1000\n"
              "thermo_modify lost ignore norm no\n"
            + f"run {settle}\n"
            + _settle_until_still(settle_velocity, label="fall")
            + f"region above block INF INF INF INF {z0 + depth:.9g} INF units box\n"
              "delete_atoms region above\n"
            + f"run {max(1, settle // 2)}\n"
            + _settle_until_still(settle_velocity)
            + f"write_restart {restart_out}\n"
            + f"write_dump all custom {dump_out} id type radius mass x y z\n")


def _series(name: str, every: int, fields: list[tuple[str, str]]) -> str:
    """A fix print of named variables, every `every` steps, into series.txt (header line first)."""
    title = " ".join(k for k, _ in fields)
    body = " ".join("${" + k + "}" for k, _ in fields)
    defs = "".join(f"variable {k} equal {expr}\n" for k, expr in fields)
    return defs + f'fix {name} all print {every} "{body}" file series.txt screen no title "{title}"\n'


def _clamp(expr: str, limit: float) -> str:
    """An equal-style expression clamped to [-limit, limit] with the logical operators LIGGGHTS has."""
    u = f"({expr})"
    return f"{u}*(abs{u}<={limit:.9g})+{limit:.9g}*({u}>{limit:.9g})-{limit:.9g}*({u}<-{limit:.9g})"


def plate_deck(m: Material, w: Wall, box: tuple, dt: float, check_fraction: float, restart: str,
               surface: float, width: float, press_depth: float, speed: float, every: int) -> str:
    """A strip plate across the periodic y extent, centred in x, pressed down at constant speed from the bed's
    mean surface: force per area against sinkage (a virtual plate-sinkage test)."""
    (x0, x1), (y0, y1), _ = box
    steps = int(math.ceil(press_depth / speed / dt))
    xc = 0.5 * (x0 + x1)
    return (header(m, w, box, "y", dt, check_fraction, restart, steps) + primitive_walls(m, box, "y")
            + "fix gravi all gravity 9.81 vector 0 0 -1\n"
            + f"fix plate all mesh/surface/stress file plate.stl type 2 move {xc:.9g} 0 {surface:.9g} "
              f"reference_point {xc:.9g} {0.5 * (y0 + y1):.9g} {surface:.9g}\n"
            + f"fix wplate all wall/gran {_contact_model(m)} mesh n_meshes 1 meshes plate{_model_keywords(m)}\n"
            + f"fix press all move/mesh mesh plate linear 0 0 {-speed:.9g}\n"
            + "fix integr all nve/sphere\n"
            + "thermo_style custom step atoms ke f_ts[1] f_ts[2]\nthermo 2000\nthermo_modify lost ignore norm no\n"
            + _series("out", every, [("t", "time"), ("zplate", "f_plate[9]"), ("fz", "f_plate[3]"),
                                     ("fx", "f_plate[1]")])
            + f"run {steps}\n")


def shear_deck(m: Material, w: Wall, box: tuple, dt: float, check_fraction: float, restart: str,
               surface: float, pressure: float, displacement: float, speed: float, every: int,
               interface: bool) -> str:
    """A periodic shear box: the grains of the bottom 1.5 diameters are held still, those of the top 1.5
    diameters form a rough platen that carries the normal load (fix aveforce) and, for the soil shear test,
    moves along x at constant speed (its x and y forces zeroed after they are summed: the shear force).
    For the interface test the platen is held in x instead and the floor is a plane of the wall material
    sliding along x (wall/gran shear): the layer then slides over the wall material.
    The platen's grains are integrated without rotation (fix nve), so they stay rough, and share one mass."""
    (x0, x1), (y0, y1), (z0, _) = box
    area = (x1 - x0) * (y1 - y0)
    steps = int(math.ceil(displacement / speed / dt))
    band = 1.5 * m.d_mean
    out = header(m, w, box, "xy", dt, check_fraction, restart, steps)
    model = _contact_model(m)
    if interface:
        out += f"fix wfloor all wall/gran {model} primitive type 2 zplane {z0:.9g} shear x {speed:.9g}{_model_keywords(m)}\n"
    else:
        out += f"fix wfloor all wall/gran {model} primitive type 2 zplane {z0:.9g}{_model_keywords(m)}\n"
    out += (f"region rtop block INF INF INF INF {surface - band:.9g} INF units box\n"
            f"region rbot block INF INF INF INF INF {z0 + band:.9g} units box\n"
            "group top region rtop\ngroup bottom region rbot\n")
    if interface:
        out += "group soil subtract all top\n"
    else:
        out += "group soil subtract all top bottom\n"
    out += ("variable ntop equal count(top)\n"
            f"variable fzper equal {-pressure * area:.9g}/v_ntop\n"
            "fix gravi soil gravity 9.81 vector 0 0 -1\n"
            "fix integr soil nve/sphere\n"
            "fix integrtop top nve\n"
            "fix load top aveforce NULL NULL v_fzper\n"
            "fix hold top setforce 0.0 0.0 NULL\n"
            f"set group top mass {_grain_mass(m):.9g}\n"
            f"velocity top set {0.0 if interface else speed:.9g} 0 0 units box\n")
    out += ("compute ztop top reduce ave z\n"
            "thermo_style custom step atoms ke f_ts[1] f_ts[2]\nthermo 2000\nthermo_modify lost ignore norm no\n"
            + _series("out", every, [("t", "time"), ("xtop", "xcm(top,x)"), ("ztop", "c_ztop"),
                                     ("fx", "f_hold[1]"), ("fz", "f_load[3]"),
                                     ("msoil", "mass(soil)")])
            + f"run {steps}\n")
    return out


def screw_deck(m: Material, w: Wall, box: tuple, dt: float, check_fraction: float, restart: str,
               x_start: float, y_axis: float, z_axis: float, omega: float, load: float, axial: dict,
               servo_gain: float, servo_vmax: float, steps: int, every: int, x_stop: float,
               z_floor_stop: float) -> str:
    """The drive (drive.stl, axis along x from x_start) rotating at omega about +x; its vertical speed
    servoes the soil's vertical force to the load W, and its axial speed is prescribed (slip-controlled) or
    servoes the axial force to a drawbar pull (pull-controlled). The run ends after `steps`, when the
    drive's rear reaches x_stop (its front then one tip radius from the end wall), or when the axis falls
    below z_floor_stop (the tips about to reach the floor: the drive has augered through the bed)."""
    vz = _clamp(f"{servo_gain / load:.9g}*(f_drive[3]-{load:.9g})", servo_vmax)
    chunk = max(every, 1000)
    integral = ""
    if axial["mode"] == "slip":
        vx = f"{axial['speed']:.9g}"
    else:
        # Proportional about a base speed v_vb that integral action moves after every chunk by the chunk's mean
        # axial-force error: a proportional law alone settles at F_x = DP - i v_free / gain, not at DP.
        vx = _clamp(f"v_vb+{axial['gain']:.9g}*(f_drive[1]-{axial['pull']:.9g})", axial["vmax"])
        integral = (f"variable vb equal {axial['free_speed']:.9g}\n"
                    f"fix fxave all ave/time 1 {chunk} {chunk} f_drive[1]\n")
        update = (f"variable vbnext equal v_vb+{axial['integral_gain']:.9g}*(f_fxave-{axial['pull']:.9g})\n"
                  "variable vbnow equal ${vbnext}\n"
                  "variable vb delete\nvariable vb equal ${vbnow}\nvariable vbnow delete\n")
    return (header(m, w, box, "", dt, check_fraction, restart, steps) + primitive_walls(m, box, "")
            + "fix gravi all gravity 9.81 vector 0 0 -1\n"
            + f"fix drive all mesh/surface/stress file drive.stl type 2 move {x_start:.9g} {y_axis:.9g} "
              f"{z_axis:.9g} reference_point {x_start:.9g} {y_axis:.9g} {z_axis:.9g}\n"
            + f"fix wdrive all wall/gran {_contact_model(m)} mesh n_meshes 1 meshes drive{_model_keywords(m)}\n"
            + integral
            + f"variable vx equal {vx}\nvariable vy equal 0\nvariable vz equal {vz}\n"
            + f"variable om equal {omega:.9g}\n"
            + "fix advance all move/mesh mesh drive linear/variable v_vx v_vy v_vz\n"
            + f"fix spin all move/mesh mesh drive rotate/variable origin {x_start:.9g} {y_axis:.9g} {z_axis:.9g} "
              "axis 1 0 0 omega v_om\n"
            + "fix integr all nve/sphere\n"
            + "thermo_style custom step atoms ke f_ts[1] f_ts[2] f_drive[7] f_drive[9] f_drive[3]\nthermo 2000\n"
              "thermo_modify lost ignore norm no\n"
            + _series("out", every, [("t", "time"), ("x", "f_drive[7]"), ("y", "f_drive[8]"), ("z", "f_drive[9]"),
                                     ("fx", "f_drive[1]"), ("fy", "f_drive[2]"), ("fz", "f_drive[3]"),
                                     ("tx", "f_drive[4]"), ("ty", "f_drive[5]"), ("tz", "f_drive[6]")])
            + "variable front equal f_drive[7]\nvariable axis equal f_drive[9]\n"
            + f"region slice block INF INF {y_axis - 1.5 * m.d_mean:.9g} {y_axis + 1.5 * m.d_mean:.9g} INF INF "
              "units box\n"
            + f"variable k loop {int(math.ceil(steps / chunk))}\n"
            + "label chunk\n"
            + f"run {chunk}\n"
            + (update if axial["mode"] != "slip" else "")
            + f'if "${{k}} == {max(1, int(math.ceil(steps / chunk)) // 4)}" then '
              '"write_dump all custom snapshot.dump id radius x y z vx vy vz modify region slice"\n'
            + f'if "${{front}} > {x_stop:.9g}" then "print \'screwprop: stop: end of bed\'" "jump SELF done"\n'
            + f'if "${{axis}} < {z_floor_stop:.9g}" then "print \'screwprop: stop: floor\'" "jump SELF done"\n'
            + "next k\n"
            + "jump SELF chunk\n"
            + "label done\n"
            + "write_dump all custom snapshot_end.dump id radius x y z vx vy vz modify region slice\n"
            + 'print "screwprop: run finished"\n')
