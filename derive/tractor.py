"""The dual-steering articulated tractor of the seed (BCS/Ferrari Vega 85).

Seventeen bodies: front frame V1 (free in space), rear frame V2 on the central
articulation at C, steering hubs VAL/VAR on vertical kingpins of V1, four
wheels, barrel and rod of the four cylinders (P1/P2 central, P3/P4 front) and
the tie bar BD.  Closed loops (four cylinders, the tie-bar four-bar) are cut at
one pin each and closed by holonomic constraints.

Structural options (need regeneration): ``oscillation`` adds a roll joint at
the articulation (the central cylinder loops become spatial), ``tyre`` selects
the tyre model, ``circuit`` the hydraulic circuit, ``terrain`` the ground
(``"flat"``, the default, or ``"height_field"``: a sloped plane with bumps,
:mod:`terrain`).
"""
from __future__ import annotations

import sympy.physics.mechanics as me

from . import loops, smooth, terrain, tyres
from .assembly import Assembly
from .bodies import massless_link, rigid_body
from .builder import StagedBuilder
from .cylinders import hydraulic_cylinder
from .hydraulics import build_circuit
from .hydraulics.circuit_data import available as available_circuits
from .joints import pin

# key, letter in the seed's drawings / Table 2, description
POINTS = (
    ("articulation", "C (P12)", "central articulation between V1 and V2"),
    ("kingpin_FL", "D (P1AL)", "left kingpin (hub VAL on V1)"),
    ("kingpin_FR", "E (P1AR)", "right kingpin (hub VAR on V1)"),
    ("tiebar_FL", "N (BD1)", "tie bar on the left hub"),
    ("tiebar_FR", "M (BD3)", "tie bar on the right hub"),
    ("P1_barrel", "Q", "right central cylinder P1, barrel on V1"),
    ("P1_rod", "P", "right central cylinder P1, rod on V2"),
    ("P2_barrel", "R", "left central cylinder P2, barrel on V1"),
    ("P2_rod", "S", "left central cylinder P2, rod on V2"),
    ("P3_barrel", "K", "right front cylinder P3, barrel on V1"),
    ("P3_rod", "L", "right front cylinder P3, rod on hub VAR"),
    ("P4_barrel", "J", "left front cylinder P4, barrel on V1"),
    ("P4_rod", "I", "left front cylinder P4, rod on hub VAL"),
)

DEFAULT_OPTIONS = {"oscillation": False, "tyre": "pacejka87", "circuit": "simple"}


def tractor_mechanics(options: dict | None = None) -> Assembly:
    """The tractor without its hydraulic circuit (the first stage of build_tractor)."""
    opts = {**DEFAULT_OPTIONS, **(options or {})}
    if opts["tyre"] not in tyres.TYRE_MODELS:
        raise ValueError(f"tyre model {opts['tyre']!r}: allowed {tyres.TYRE_MODELS}")
    if opts.get("terrain", "flat") not in terrain.TERRAINS:
        raise ValueError(f"terrain {opts['terrain']!r}: allowed {terrain.TERRAINS}")
    asm = Assembly("tractor")
    asm.options = opts
    P = asm.params
    g = P.scalar("gravity", "m/s^2", "gravitational acceleration")
    pts = {key: P.point(key, f"{doc}, {letter}") for key, letter, doc in POINTS}
    V1, V2 = _frames(asm, pts, opts["oscillation"])
    VAL = asm.add_body(rigid_body(P, "VAL", "the left steering hub"))
    VAR = asm.add_body(rigid_body(P, "VAR", "the right steering hub"))
    asm.add_joint(pin("delta_FL", V1, VAL, pts["kingpin_FL"], "z"))
    asm.add_joint(pin("delta_FR", V1, VAR, pts["kingpin_FR"], "z"), dependent=True)
    if opts.get("terrain", "flat") == "height_field":
        asm.terrain = terrain.height_field(asm)
    _wheels(asm, VAL, VAR, V2)
    _tie_bar(asm, pts, V1, VAL, VAR)
    spatial = opts["oscillation"]
    hydraulic_cylinder(asm, "P1", V1, pts["P1_barrel"], V2, pts["P1_rod"],
                       "the right central cylinder P1", spatial=spatial)
    hydraulic_cylinder(asm, "P2", V1, pts["P2_barrel"], V2, pts["P2_rod"],
                       "the left central cylinder P2", spatial=spatial)
    hydraulic_cylinder(asm, "P3", V1, pts["P3_barrel"], VAR, pts["P3_rod"],
                       "the right front cylinder P3")
    hydraulic_cylinder(asm, "P4", V1, pts["P4_barrel"], VAL, pts["P4_rod"],
                       "the left front cylinder P4")

    asm.gravity = g
    asm.system.apply_uniform_gravity(-g * asm.N.z)
    asm.settle = {"unknowns": ["V1_z", "V1_pitch", "V1_roll"], "speeds": ["V1_vz", "V1_wx", "V1_wy"]}
    if opts["oscillation"]:
        asm.settle["unknowns"].append("oscillation")
        asm.settle["speeds"].append("oscillation_dot")
    q = {s.name: s for s in asm.system.q}
    for name in ("gamma", "delta_FL", "delta_FR") + (("oscillation",) if opts["oscillation"] else ()):
        asm.add_output(name, q[name], "rad")
    asm.add_output("speed", V1.masscenter.vel(asm.N).dot(V1.frame.x), "m/s")
    _imu(asm, V1, g)
    _describe(asm, opts["oscillation"])
    return asm


def _frames(asm: Assembly, pts: dict, oscillation: bool):
    """The front frame V1 free in space and the rear frame V2 on the central
    articulation (with the oscillation joint and its stops, if asked for)."""
    V1 = rigid_body(asm.params, "V1", "the front frame")
    asm.add_free_body(V1)
    V2 = asm.add_body(rigid_body(asm.params, "V2", "the rear frame"))
    C = pts["articulation"]
    # gamma is the yaw of V1 relative to V2: V2 turns about -z of V1.
    if oscillation:
        yoke = asm.add_body(massless_link("articulation_yoke", C))
        asm.add_joint(pin("gamma", V1, yoke, C, "-z"))
        asm.add_joint(pin("oscillation", yoke, V2, C, "x"))
        _oscillation_stops(asm, yoke, V2)
    else:
        asm.add_joint(pin("gamma", V1, V2, C, "-z"))
    return V1, V2


def _wheels(asm: Assembly, VAL, VAR, V2) -> None:
    """The four wheels with their tyres: the front ones on the hubs, the rear ones on V2."""
    tyre = tyres.tyre_parameters(asm)
    pac = tyres.slip_parameters(asm)
    tyres.wheel(asm, "FL", "VFL", VAL, "the front left wheel", tyre, pac, side=1, axle="front")
    tyres.wheel(asm, "FR", "VFR", VAR, "the front right wheel", tyre, pac, side=-1, axle="front")
    tyres.wheel(asm, "BL", "VBL", V2, "the rear left wheel", tyre, pac, side=1, axle="rear")
    tyres.wheel(asm, "BR", "VBR", V2, "the rear right wheel", tyre, pac, side=-1, axle="rear")


def _tie_bar(asm: Assembly, pts: dict, V1, VAL, VAR) -> None:
    """The tie bar BD between the hubs (a four-bar closed at the right hub) and the
    checks of the steering geometry."""
    N = asm.N
    BD = asm.add_body(rigid_body(asm.params, "BD", "the tie bar"))
    asm.add_joint(pin("tiebar", VAL, BD, pts["tiebar_FL"], "z"), dependent=True)
    loops.close_loop(asm, "tiebar", BD.point("right_end", pts["tiebar_FR"], N),
                     VAR.point("tiebar_pin", pts["tiebar_FR"], N), loops.planar(V1.frame))
    asm.add_check("distinct", ("points.tiebar_FL", "points.tiebar_FR"), "the tie bar ends", "xy")
    for side in ("FL", "FR"):
        asm.add_check("distinct", (f"points.kingpin_{side}", f"points.tiebar_{side}"),
                      f"kingpin and tie-bar pin of hub {side} (steering arm)", "xy")
        asm.add_check("distinct", (f"points.kingpin_{side}", f"points.P{4 if side == 'FL' else 3}_rod"),
                      f"kingpin and cylinder pin of hub {side} (cylinder lever)", "xy")


def _describe(asm: Assembly, oscillation: bool) -> None:
    """What the runtime needs to know beyond the equations (derive/vehicle.py): the
    articulation and the steering with their valves, and what the drawing shows."""
    v = asm.vehicle
    v.set_articulation("gamma", "valve_central", joints=("oscillation",) if oscillation else (),
                       cylinders=("P1", "P2"))
    v.set_steering(("delta_FL", "delta_FR"), "valve_front", joints=("tiebar",), cylinders=("P3", "P4"))
    v.draw_frame("V1", "articulation", "kingpin_FL", "kingpin_FR", "P1_barrel", "P2_barrel", "P3_barrel",
                 "P4_barrel")
    v.draw_frame("V2", "articulation", "P1_rod", "P2_rod")
    v.draw_hub("VAL", "kingpin_FL", "tiebar_FL", "P4_rod")
    v.draw_hub("VAR", "kingpin_FR", "tiebar_FR", "P3_rod")
    v.draw_link("BD", "tiebar_FL", "tiebar_FR")


def connect_circuit(asm: Assembly) -> None:
    """The circuit stage of build_tractor: the hydraulic circuit ``asm.options["circuit"]``
    on the four cylinders (adds parameters, inputs, states, outputs and energy only)."""
    opts = asm.options
    if opts["circuit"] not in available_circuits("tractor"):
        raise ValueError(f"circuit {opts['circuit']!r}: allowed {available_circuits('tractor')}")
    asm.cylinder_forces = build_circuit("tractor", opts["circuit"]).connect(asm, asm.cylinders)


build_tractor = StagedBuilder(tractor_mechanics, connect_circuit)


def _imu(asm: Assembly, V1, g) -> None:
    """An inertial measurement unit fixed on the front frame at ``points.imu``:
    gyro rates and accelerometer readings (specific force a - g, so +g on az at
    rest) in V1's axes, as a strapdown IMU aligned with the frame measures them."""
    N = asm.N
    at = V1.point("imu", asm.params.point("imu", "inertial measurement unit (IMU) on the front frame V1"), N)
    at.a2pt_theory(V1.masscenter, N, V1.frame)
    specific = at.acc(N) + g * N.z
    omega = V1.frame.ang_vel_in(N)
    for axis, name in zip((V1.frame.x, V1.frame.y, V1.frame.z), ("roll_rate", "pitch_rate", "yaw_rate")):
        asm.add_output(f"imu.{name}", omega.dot(axis), "rad/s")
    for axis, c in zip((V1.frame.x, V1.frame.y, V1.frame.z), "xyz"):
        asm.add_output(f"imu.a{c}", specific.dot(axis), "m/s^2")


def _oscillation_stops(asm: Assembly, yoke, V2) -> None:
    P = asm.params
    limit = P.scalar("articulation.oscillation_limit", "rad", "travel of the oscillation joint each way")
    k = P.scalar("articulation.oscillation_stop_stiffness", "N m/rad", "stiffness of the oscillation stops")
    c = P.scalar("articulation.oscillation_stop_damping", "N m s/rad", "damping of the oscillation stops")
    w = P.scalar("articulation.oscillation_stop_width", "rad", "smoothing width of the oscillation stops")
    theta = me.dynamicsymbols("oscillation")
    rate = me.dynamicsymbols("oscillation_dot")
    torque = oscillation_stop_torque(theta, rate, limit, k, c, w)
    axis = yoke.frame.x
    asm.add_load((V2.frame, torque * axis), (yoke.frame, -torque * axis))
    asm.potential_energy.append(smooth.unilateral_energy(-theta - limit, k, w)
                                + smooth.unilateral_energy(theta - limit, k, w))


def oscillation_stop_torque(theta, rate, limit, stiffness, damping, width):
    """Torque of the two oscillation stops on V2 about the roll axis [N m]: a
    unilateral spring-damper beyond +-``limit``, C2 at first contact."""
    return (smooth.unilateral(-theta - limit, -rate, stiffness, damping, width, 1.0)
            - smooth.unilateral(theta - limit, rate, stiffness, damping, width, 1.0))
