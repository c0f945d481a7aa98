"""The driveline of the tractor (structural option ``drive = "driveline"``): an
engine with a governor, a gearbox and permanent four-wheel drive through two
torsionally compliant cardan shafts and two axle differentials (docs/driveline.md).

A lumped, one-dimensional torsional model riding on the frames: its states are
the engine speed and the wind-up of the two shafts; it acts on the mechanics
only through a torque on each wheel about its spin axis, reacted by the wheel's
carrier (hub or rear frame), exactly as the wheel-torque inputs ``T_<wheel>``
(which stay: a brake or extra torque on top, 0 unless a scenario sets them).

* engine: ``J_e w_e' = T_e - (T_f + T_r) / i_g``; net torque
  ``T_e = r T_full(w_e) - c_e w_e`` with the full-load curve
  ``T_full = T_pk - (T_pk - P_rated / w_rated) ((w_e - w_pk) / (w_rated - w_pk))^2``
  and the droop governor's rack ``r = saturated_opening((w_set - w_e) / (droop w_rated))``;
* shafts (front ``f``, rear ``r``): wind-up ``phi' = w_e / i_g - i_axle (w_L + w_R) / 2``,
  torque ``T = k phi + c phi'``;
* axles: each wheel gets ``i_axle T / 2 -+ T_lock``, ``T_lock = lock (k_h (th_L - th_R)
  + c_h (w_L - w_R)) / 2`` (``lock`` 0: open differential, equal split; 1: locked,
  the two half shafts in series between the wheels).

Energy: the driveline's kinetic and stored energy enters the model's energy E;
four quadrature states integrate the engine's work and the driveline's, the
tyres' and the hydraulic losses (docs/driveline.md, "Energy balance").
"""
from __future__ import annotations

import sympy as sm
import sympy.physics.mechanics as me

from . import smooth
from .assembly import Assembly, StateEquation
from .builder import StagedBuilder
from .tractor import connect_circuit, tractor_mechanics

DRIVES = ("driveline",)
AXLES = {"front": ("FL", "FR"), "rear": ("BL", "BR")}
ENERGY_ATOL = 1e-3          # [J] absolute tolerance of the work integrals


def driveline_parameters(asm: Assembly) -> dict[str, sm.Symbol]:
    """The driveline's parameters (``engine.*``, ``driveline.*``), by short name."""
    P = asm.params
    s = {
        "J_e": P.scalar("engine.crank_inertia", "kg m^2", "engine and gearbox input inertia, at the crankshaft"),
        "P_rated": P.scalar("engine.rated_power", "W", "rated power"),
        "w_rated": P.scalar("engine.rated_speed", "rad/s", "rated speed (full-load end of the governor)"),
        "T_pk": P.scalar("engine.peak_torque", "N m", "peak of the full-load torque curve"),
        "w_pk": P.scalar("engine.peak_torque_speed", "rad/s", "speed of the peak torque"),
        "c_e": P.scalar("engine.friction", "N m s/rad", "engine friction torque per crankshaft speed"),
        "droop": P.scalar("engine.governor_droop", "1",
                          "governor droop: speed drop from no load to full load, a fraction of the rated speed"),
        "w_gov": P.scalar("engine.governor_smoothing", "1", "smoothing width of the rack's end stops (of the rack)"),
        "i_g": P.scalar("driveline.gearbox_ratio", "1", "ratio of the selected gear: engine speed / shaft speed"),
        "k_h": P.scalar("driveline.half_shaft_stiffness", "N m/rad", "torsional stiffness of one half shaft"),
        "c_h": P.scalar("driveline.half_shaft_damping", "N m s/rad", "torsional damping of one half shaft"),
    }
    for axle in AXLES:
        s[f"i_{axle}"] = P.scalar(f"driveline.{axle}.axle_ratio", "1",
                                  f"{axle} axle: shaft speed / mean wheel speed (bevel gear and final drive)")
        s[f"k_{axle}"] = P.scalar(f"driveline.{axle}.shaft_stiffness", "N m/rad",
                                  f"torsional stiffness from the gearbox to the {axle} differential, at the shaft")
        s[f"c_{axle}"] = P.scalar(f"driveline.{axle}.shaft_damping", "N m s/rad",
                                  f"torsional damping from the gearbox to the {axle} differential, at the shaft")
        s[f"lock_{axle}"] = P.scalar(f"driveline.{axle}.lock", "1",
                                     f"{axle} differential: 0 open (equal torque split), 1 locked")
    return s


def full_load_torque(w, peak, peak_speed, rated_power, rated_speed):
    """Full-load torque of the engine [N m] at speed ``w`` [rad/s]: the parabola
    through the peak torque (its vertex) and the rated point (P_rated / w_rated)."""
    rated_torque = rated_power / rated_speed
    return peak - (peak - rated_torque) * ((w - peak_speed) / (rated_speed - peak_speed)) ** 2


def governor_rack(w, w_set, droop, rated_speed, width):
    """Rack (fuel) fraction of the droop governor [1]: 0 at and above the set
    speed, 1 at ``droop * rated_speed`` below it, linear in between (C2 corners
    over ``width``)."""
    return smooth.saturated_opening((w_set - w) / (droop * rated_speed), width)


def add_driveline(asm: Assembly) -> None:
    """The driveline on the four wheels of ``asm`` (the module docstring)."""
    if asm.terrain is not None or asm.options["tyre"] != "pacejka87" or asm.options["oscillation"]:
        raise ValueError("drive 'driveline': only on flat ground, with the pacejka87 tyres and without the "
                         "oscillation joint (what its energy outputs account for)")
    s = driveline_parameters(asm)
    vehicle_energy = _vehicle_energy(asm)               # before the driveline adds its own
    tyre_spring_rate, stop_rate = _stored_rates(asm)
    w_e = me.dynamicsymbols("engine_speed")
    engine_torque = _engine_torque(asm, s, w_e)
    shaft_speed = w_e / s["i_g"]
    axles = {axle: _axle(asm, s, axle, shaft_speed) for axle in AXLES}
    t = me.dynamicsymbols._t
    load = sum((a["shaft_torque"] for a in axles.values()), sm.S.Zero) / s["i_g"]
    asm.add_state(StateEquation(w_e, s["J_e"] * w_e.diff(t) - engine_torque + load,
                                "rad/s", "engine (crankshaft) speed", 100.0, atol=1e-4))
    stored = s["J_e"] * w_e**2 / 2 + sum((a["stored"] for a in axles.values()), sm.S.Zero)
    _work_integrals(asm, {"engine": engine_torque * w_e,
                          "driveline_loss": sum((a["loss"] for a in axles.values()), sm.S.Zero),
                          "tyre_loss": _tyre_loss(asm, tyre_spring_rate),
                          "hydraulic_loss": _hydraulic_loss(asm, stop_rate)})
    asm.add_output("energy.driveline", stored, "J")
    asm.add_output("energy.vehicle", vehicle_energy, "J")
    asm.potential_energy.append(stored)


def _engine_torque(asm: Assembly, s: dict, w_e):
    """The engine's net torque at the crankshaft [N m] (full load times the governor's
    rack, minus friction) for the set-speed input ``engine_speed_set``."""
    d = asm.define
    w_set = asm.add_input("engine_speed_set", "rad/s",
                          "hand-throttle speed setting of the governor (no-load engine speed)")
    law = asm.law
    rack = d("engine_rack", law("engine", "governor rack", "engine.rack",
                                governor_rack(w_e, w_set, s["droop"], s["w_rated"], s["w_gov"]), "1",
                                "rack (fuel) fraction of the droop governor"))
    full = d("engine_full_load_torque", law("engine", "full-load torque", "engine.full_load_torque",
                                            full_load_torque(w_e, s["T_pk"], s["w_pk"], s["P_rated"], s["w_rated"]),
                                            "N m", "full-load torque curve of the engine"))
    torque = d("engine_torque", law("engine", "engine torque", "engine.torque", rack * full - s["c_e"] * w_e, "N m",
                                    "net torque of the engine at the crankshaft"))
    asm.add_output("engine.torque", torque, "N m")
    asm.add_output("engine.rack", rack, "1")
    asm.add_output("engine.full_load_torque", full, "N m")
    return torque


def _axle(asm: Assembly, s: dict, axle: str, shaft_speed) -> dict:
    """The cardan shaft (wind-up state) and the differential of ``axle``, their
    torques on its two wheels: the shaft's torque, stored energy and damping loss."""
    t = me.dynamicsymbols._t
    d = asm.define
    left, right = AXLES[axle]
    (th_l, w_l), (th_r, w_r) = ((asm.wheels[n]["joint"].coordinates[0], asm.wheels[n]["joint"].speeds[0])
                                for n in (left, right))
    phi = me.dynamicsymbols(f"shaft_{axle}_windup")
    rate = d(f"shaft_{axle}_windup_rate", shaft_speed - s[f"i_{axle}"] * (w_l + w_r) / 2)
    asm.add_state(StateEquation(phi, phi.diff(t) - rate, "rad",
                                f"wind-up of the {axle} cardan shaft (gearbox minus axle side, at the shaft)",
                                1e-2, atol=1e-6))
    torque = d(f"shaft_{axle}_torque", asm.law(f"shaft_{axle}", "shaft torque", f"shaft_{axle}.torque",
                                               s[f"k_{axle}"] * phi + s[f"c_{axle}"] * rate, "N m",
                                               f"torque of the {axle} cardan shaft (gearbox to differential)"))
    lock = s[f"lock_{axle}"]
    lock_torque = d(f"diff_{axle}_lock_torque",
                    asm.law(f"diff_{axle}", "differential lock", f"diff_{axle}.lock_torque",
                            lock * (s["k_h"] * (th_l - th_r) + s["c_h"] * (w_l - w_r)) / 2, "N m",
                            f"torque the locked {axle} differential takes from the left wheel and gives the right one"))
    for name, sign in ((left, -1), (right, 1)):
        wheel = asm.wheels[name]
        axis = wheel["carrier"].frame.y
        on_wheel = d(f"driveline_T_{name}", asm.law(name, "driveline torque", f"driveline.T_{name}",
                                                    s[f"i_{axle}"] * torque / 2 + sign * lock_torque, "N m",
                                                    f"the driveline's torque on wheel {name} (its differential)"))
        asm.add_load((wheel["body"].frame, on_wheel * axis), (wheel["carrier"].frame, -on_wheel * axis))
        asm.add_output(f"driveline.T_{name}", on_wheel, "N m")
    asm.add_output(f"shaft_{axle}.torque", torque, "N m")
    asm.add_output(f"diff_{axle}.lock_torque", lock_torque, "N m")
    return {"shaft_torque": torque,
            "stored": s[f"k_{axle}"] * phi**2 / 2 + lock * s["k_h"] * (th_l - th_r) ** 2 / 4,
            "loss": s[f"c_{axle}"] * rate**2 + lock * s["c_h"] * (w_l - w_r) ** 2 / 2}


WORK_DOCS = {"engine": "work of the engine (net torque at the crankshaft times its speed)",
             "driveline_loss": "work lost in the shafts' and half shafts' dampers",
             "tyre_loss": "work the tyres take from the vehicle beyond their vertical springs' stored energy",
             "hydraulic_loss": "work the cylinders (circuit forces and end stops) take from the vehicle "
                               "beyond the end stops' stored energy"}


def _work_integrals(asm: Assembly, powers: dict) -> None:
    """A quadrature state ``work_<key>`` [J] for each power [W], and the power as an
    output ``power.<key>`` (but for the hydraulic one: it reads the circuit's forces,
    which no definition or output of the mechanics may)."""
    t = me.dynamicsymbols._t
    for key, power in powers.items():
        work = me.dynamicsymbols(f"work_{key}")
        reads_forces = key == "hydraulic_loss"
        rate = power if reads_forces else asm.define(f"power_{key}", power)
        asm.add_state(StateEquation(work, work.diff(t) - rate, "J", WORK_DOCS[key], 1e3, atol=ENERGY_ATOL))
        if not reads_forces:
            asm.add_output(f"power.{key}", rate, "W")


def _vehicle_energy(asm: Assembly):
    """Kinetic, gravity and stored energy of the mechanics (E without the circuit's and
    the driveline's; the same sum as formulation's energy, taken before the driveline's is added)."""
    N = asm.N
    bodies = [b for b in asm.bodies.values() if not b.massless]
    kinetic = sum((b.rigid.kinetic_energy(N) for b in bodies), sm.S.Zero)
    gravity = sum((b.mass * asm.gravity * asm.height(b.masscenter) for b in bodies), sm.S.Zero)
    return kinetic + gravity + sum(asm.potential_energy, sm.S.Zero)


def _definition(asm: Assembly, name: str) -> sm.Symbol:
    symbol = sm.Symbol(f"def_{name}", real=True)
    if not any(s == symbol for s, _ in asm.definitions):
        raise ValueError(f"drive 'driveline': the tyre model defines no {name}")
    return symbol


def _stored_rates(asm: Assembly) -> tuple:
    """The rates of the mechanics' stored energies [W]: (the tyres' vertical springs,
    the cylinders' end stops), from the terms of ``asm.potential_energy`` (a tyre's
    term is a function of its penetration, a definition: times the penetration rate)."""
    t = me.dynamicsymbols._t
    pens = {_definition(asm, f"{n}_penetration"): _definition(asm, f"{n}_penetration_rate") for n in asm.wheels}
    tyre, other = sm.S.Zero, sm.S.Zero
    for term in asm.potential_energy:
        rate = term.diff(t) + sum((term.diff(pen) * pen_rate for pen, pen_rate in pens.items()), sm.S.Zero)
        if term.free_symbols & set(pens):
            tyre += rate
        else:
            other += rate
    return tyre, other


def _tyre_loss(asm: Assembly, spring_rate):
    """Power the tyres take from the vehicle [W]: minus the power of the contact
    forces and aligning moments on the wheels (F . v_patch + Mz n . w_wheel), minus
    the rate of the energy stored in the vertical springs (``spring_rate``)."""
    N = asm.N
    total = -spring_rate
    for name, w in asm.wheels.items():
        body, carrier = w["body"], w["carrier"]
        axle = carrier.frame.y
        a_z = axle.dot(N.z)
        rho = sm.sqrt(1 - a_z**2)
        e_r = (N.z - a_z * axle) / rho
        loaded_radius = asm.height(body.masscenter) / rho
        omega = body.frame.ang_vel_in(N)
        v_patch = body.masscenter.vel(N) + omega.cross(-loaded_radius * e_r)
        v_normal = asm.define(f"{name}_v_patch_normal", v_patch.dot(N.z))
        fx, fy, fz, mz = (_definition(asm, f"{name}_{k}") for k in ("Fx", "Fy", "Fz", "Mz"))
        v_sx, v_sy = _definition(asm, f"{name}_v_sx"), _definition(asm, f"{name}_v_sy")
        total -= fx * v_sx + fy * v_sy + fz * v_normal + mz * omega.dot(N.z)
    return total


def _hydraulic_loss(asm: Assembly, stop_rate):
    """Power the cylinders take from the vehicle [W]: minus (circuit force + end-stop
    force) times the stroke rate, minus the rate of the end stops' stored energy
    (``stop_rate``)."""
    return -sum(((c.force + asm.outputs[f"stop_{n}"]) * c.rate for n, c in asm.cylinders.items()), sm.S.Zero) \
        - stop_rate


def driveline_mechanics(options: dict | None = None) -> Assembly:
    """The tractor's mechanics with the driveline (the first stage of build_tractor_driveline)."""
    opts = dict(options or {})
    drive = opts.get("drive", "driveline")
    if drive not in DRIVES:
        raise ValueError(f"drive {drive!r}: allowed {DRIVES}")
    asm = tractor_mechanics(opts)
    add_driveline(asm)
    return asm


build_tractor_driveline = StagedBuilder(driveline_mechanics, connect_circuit)
