"""Wheels on the ground: contact geometry, vertical spring-damper, slip with
relaxation, and the tyre force models.

Contact geometry of a wheel of radius r with centre c and axle unit vector a on
the ground plane z = 0 (normal n = +z; on a height field, :mod:`terrain`, the
same with the ground's tangent plane and normal at the contact point):

* heading  e_x = a x n / |a x n|, lateral e_y = n x e_x;
* the wheel plane meets the ground at the contact point P = c - (c_z / rho) e_r,
  e_r = (n - (n.a) a) / rho, rho = |n - (n.a) a|;
* penetration pen = r - c_z / rho (positive in contact).

Slip is regularised by first-order relaxation of the contact patch (Pacejka,
*Tire and Vehicle Dynamics*, ch. 7): deflections u_x, u_y with

    du_x/dt = -V_sx - |V_cx|_eps u_x / sigma_x,   du_y/dt = -V_sy - |V_cx|_eps u_y / sigma_y

where V_s is the velocity of the wheel's material point at P and V_cx the
forward speed of the centre; kappa = u_x / sigma_x, tan(alpha) = u_y / sigma_y.
This is well-posed at standstill (the patch acts as a spring) and for traction
and braking alike.

The carcass between rim and contact patch is a spring *and* a damper (Pacejka,
ch. 7, the single-contact-point model with carcass damping): the force is the
slip force of the Magic Formula plus ``c_x du_x/dt`` (``c_y du_y/dt``).  In
steady state du/dt = 0, so the steady slip characteristics are unchanged; what
the damper removes is the lightly damped oscillation of the wheel's spin (and
of the steering hubs) against the carcass spring, which without it rings at
about 20 Hz after every disturbance at low speed (the relaxation term damps it
only in proportion to |V_cx|).  The damper transmits force only while the
tyre touches the ground (faded in with the vertical contact, C2).  The model
neglects ``c |V_cx| / C_Fkappa`` against 1 (the speed-dependence of the damped
model), below 1 % at these speeds.

Vertical contact: :func:`vertical_force`, a unilateral spring-damper that is C2
at first contact (see :mod:`smooth`).
"""
from __future__ import annotations

import sympy as sm
import sympy.physics.mechanics as me

from . import mf61, pacejka, smooth, terrain
from .assembly import Assembly, StateEquation
from .bodies import Body, rigid_body
from .joints import pin

TYRE_MODELS = ("pacejka87", "seed", "mf61")
SLIP_MODELS = ("pure", "combined")   # options["slip"]: combined slip for pacejka87 and mf61 (docs/tyres.md)
COMBINED_87 = {"Bx_alpha": "reduction of Fx by the slip angle: Gx = cos(atan(Bx_alpha tan(alpha)))",
               "By_kappa": "reduction of Fy by the longitudinal slip: Gy = cos(atan(By_kappa kappa))"}
SIDES = (1, -1)             # +1 left (+y), -1 right
DEFLECTION_ATOL = 1e-5      # [m] absolute tolerance of the patch deflections (about 1 N of slip force per
                            # 0.1 mm of carcass; docs/model.md, "Tolerances")


def tyre_parameters(asm: Assembly) -> dict[str, sm.Symbol]:
    P = asm.params
    s = {
        "radius": P.scalar("tyre.radius", "m", "unloaded tyre radius"),
        "k": P.scalar("tyre.vertical_stiffness", "N/m", "vertical stiffness of the contact"),
        "c": P.scalar("tyre.vertical_damping", "N s/m", "vertical damping of the contact"),
        "contact_width": P.scalar("tyre.contact_width", "m",
                                  "largest smoothing width of the vertical contact onset (exact beyond it)"),
        "contact_force": P.scalar("tyre.contact_force_width", "N",
                                  "largest spring force of the smoothed contact onset (exact above it)"),
        "c_x": P.scalar("tyre.carcass_damping_x", "N s/m",
                        "longitudinal damping of the carcass between rim and contact patch"),
        "sigma_x": P.scalar("tyre.relaxation_length_x", "m", "longitudinal relaxation length"),
        "v_eps": P.scalar("tyre.speed_floor", "m/s",
                          "speed below which |V_cx| is rounded off in the relaxation equations"),
    }
    s["w"] = contact_smoothing_width(s["contact_width"], s["contact_force"], s["k"])
    if asm.options["tyre"] in ("pacejka87", "mf61"):
        s["sigma_y"] = P.scalar("tyre.relaxation_length_y", "m", "lateral relaxation length")
        s["c_y"] = P.scalar("tyre.carcass_damping_y", "N s/m",
                            "lateral damping of the carcass between rim and contact patch")
    else:
        s["c_lat"] = P.scalar("tyre.lateral_damping", "N s/m",
                              "lateral damper of the seed's contact model (section 7.6)")
    return s


def slip(asm: Assembly) -> str:
    """The model's slip combination: ``"pure"`` (the thesis) or ``"combined"``."""
    value = asm.options.get("slip", "pure")
    if value not in SLIP_MODELS or (value == "combined" and asm.options["tyre"] == "seed"):
        raise ValueError(f"slip {value!r}: allowed {SLIP_MODELS} (combined for pacejka87 and mf61)")
    return value


def slip_parameters(asm: Assembly) -> dict:
    """The coefficients of the model's slip forces: Pacejka '87 ("Fx", "Fy", "Mz",
    and "combined" for combined slip), the seed's Fx only, or MF 6.1 ("mf61": by
    .tir key, UNLOADED_RADIUS being tyre.radius)."""
    kind = asm.options["tyre"]
    if kind == "seed":
        return {"Fx": pacejka_parameters(asm, "Fx")}
    if kind == "mf61":
        return {"mf61": mf61_parameters(asm)}
    pac = {k: pacejka_parameters(asm, k) for k in ("Fx", "Fy", "Mz")}
    if slip(asm) == "combined":
        pac["combined"] = {k: asm.params.scalar(f"pacejka.combined.{k}", "1", doc) for k, doc in COMBINED_87.items()}
    return pac


_MF61_UNITS = {"FNOMIN": "N", "NOMPRES": "Pa", "INFLPRES": "Pa"}


def mf61_parameters(asm: Assembly) -> dict[str, sm.Symbol]:
    """``mf61.<KEY>`` for each MF 6.1 coefficient the model uses (a .tir file's keys)."""
    return {k: asm.params.scalar(f"mf61.{k}", _MF61_UNITS.get(k, "1"), f"MF 6.1 coefficient {k} (.tir file)")
            for k in mf61.KEYS[slip(asm)] if k != "UNLOADED_RADIUS"}


def pacejka_parameters(asm: Assembly, which: str) -> dict[str, sm.Symbol]:
    return {c: asm.params.scalar(f"pacejka.{which}.{c}", _pacejka_unit(which, c),
                                 f"Pacejka '87 coefficient {c} of {which} (Fz in kN, slip in %, angles in deg)")
            for c in pacejka.COEFFICIENTS[which]}


def _pacejka_unit(which, c):
    return "1" if c == "C" else "paper units"


def contact_smoothing_width(width, force_width, stiffness):
    """Penetration [m] over which the contact onset is smoothed: ``width``, but
    never more than the penetration at which the spring carries ``force_width``
    (``force_width / stiffness``).  Beyond it the contact law is exactly
    ``k pen + c pen_rate``; a stiff tyre (3e7 N/m: 0.1 to 0.3 mm static
    deflection) would otherwise stand inside a fixed 1 mm smoothing zone, and its
    cubic onset would shift the static wheel loads by percent (issue 24).  As a
    force, the smoothed zone stays a small fraction of any wheel's static load
    for every stiffness (docs/tyres.md, "Vertical contact")."""
    return smooth.smaller(width, force_width / stiffness)


def vertical_force(penetration, penetration_rate, stiffness, damping, width):
    """Vertical tyre force [N]: spring-damper on the penetration, never a pull,
    C2 at first contact (:func:`smooth.unilateral`, clamp width 1 N)."""
    return smooth.unilateral(penetration, penetration_rate, stiffness, damping, width, 1.0)


def carcass_damper_force(deflection_rate, damping, contact):
    """Force of the carcass damper [N] for the rate of the patch deflection,
    transmitted only while the tyre touches the ground (``contact``: the
    contact fade, 0 in the air, 1 beyond the contact width)."""
    return damping * deflection_rate * contact


def seed_lateral_force(v_sy, penetration, damping, width):
    """The seed's lateral damper [N], faded in with the contact (C2)."""
    return -damping * v_sy * smooth.fade(penetration, width)


def wheel(asm: Assembly, name: str, body_name: str, carrier: Body, doc: str,
          tyre: dict, pac: dict | None, *, side: int, axle: str, driven: bool = True) -> Body:
    """Add wheel ``name`` (FL, FR, BL, BR) spinning about ``carrier``'s y axis
    through its mass centre, with drive torque input ``T_<name>`` and its tyre;
    ``side`` (+1 left, -1 right), ``axle`` (its name) and ``driven`` describe it
    for the runtime (the manifest's vehicle section, derive/vehicle.py)."""
    if side not in SIDES:
        raise ValueError(f"wheel {name}: side must be +1 (left) or -1 (right), got {side!r}")
    t = me.dynamicsymbols._t
    w = asm.add_body(rigid_body(asm.params, body_name, doc))
    spin = asm.add_joint(pin(f"spin_{name}", carrier, w, w.cm, "y"))
    torque = asm.add_input(f"T_{name}", "N m", f"drive (+) or brake (-) torque on wheel {name}, "
                                              "reacted by its carrier")
    axle_vector = carrier.frame.y
    asm.add_load((w.frame, torque * axle_vector), (carrier.frame, -torque * axle_vector))

    c = w.masscenter
    d = asm.define
    n, e_r, loaded_radius, pen_expr, pen_rate_expr, a_z, heading = _contact(asm, name, c, axle_vector,
                                                                            carrier, tyre["radius"])
    lateral = n.cross(heading)
    v_c = c.vel(asm.N)
    r_cp = -loaded_radius * e_r
    v_patch = v_c + w.frame.ang_vel_in(asm.N).cross(r_cp)
    pen = d(f"{name}_penetration", pen_expr)
    pen_rate = d(f"{name}_penetration_rate", pen_rate_expr)
    v_cx = d(f"{name}_v_cx", v_c.dot(heading))
    v_sx = d(f"{name}_v_sx", v_patch.dot(heading))
    v_sy = d(f"{name}_v_sy", v_patch.dot(lateral))
    fz = d(f"{name}_Fz", asm.law(name, "tyre vertical force", f"{name}.Fz",
                                 vertical_force(pen, pen_rate, tyre["k"], tyre["c"], tyre["w"]), "N",
                                 f"vertical (normal) force of the tyre of wheel {name}"))
    speed = smooth.smooth_abs(v_cx, tyre["v_eps"])

    ux = me.dynamicsymbols(f"tyre_{name}_ux")
    ux_rate = d(f"{name}_ux_rate", -v_sx - speed * ux / tyre["sigma_x"])
    asm.add_state(StateEquation(ux, ux.diff(t) - ux_rate, "m",
                                f"longitudinal deflection of the contact patch of wheel {name}", 1e-3,
                                atol=DEFLECTION_ATOL))
    contact = d(f"{name}_contact", smooth.fade(pen, tyre["w"]))     # 0 in the air, 1 in contact (C2)
    kappa = ux / tyre["sigma_x"]
    fx_slip, fy, mz, deflections = _lateral(asm, name, v_sy, speed, pen, fz, kappa, contact, a_z, tyre, pac)
    fx = d(f"{name}_Fx", asm.law(name, "tyre longitudinal force", f"{name}.Fx",
                                 fx_slip + carcass_damper_force(ux_rate, tyre["c_x"], contact), "N",
                                 f"longitudinal force of the tyre of wheel {name} (slip and carcass damping)"))
    force = fx * heading + fy * lateral + fz * n
    asm.add_load((c, force), (w.frame, r_cp.cross(force) + mz * n))
    asm.potential_energy.append(smooth.unilateral_energy(pen, tyre["k"], tyre["w"]))
    for what, expr, unit in (("Fx", fx, "N"), ("Fy", fy, "N"), ("Fz", fz, "N"), ("Mz", mz, "N m"),
                             ("kappa", ux / tyre["sigma_x"], "1"), ("v_cx", v_cx, "m/s"),
                             ("v_sx", v_sx, "m/s"), ("v_sy", v_sy, "m/s"), ("penetration", pen, "m")):
        asm.add_output(f"{name}.{what}", expr, unit)
    asm.wheels[name] = {"body": w, "joint": spin, "carrier": carrier, "side": side, "axle": axle,
                        "driven": driven, "torque": torque, "deflections": [ux, *deflections],
                        "tyre": {"radius": tyre["radius"], "vertical_stiffness": tyre["k"],
                                 "contact_width": tyre["contact_width"]}}
    return w


def _contact(asm: Assembly, name: str, c, axle, carrier: Body, radius):
    """Contact geometry of a wheel with centre ``c`` on its ``axle`` (module docstring):
    ground normal n, e_r, loaded radius, penetration and its rate, the axle's
    component a_z along n and the heading e_x."""
    t = me.dynamicsymbols._t
    if asm.terrain is None:             # flat ground z = 0
        n = asm.N.z
        a_z = axle.dot(n)
        rho = sm.sqrt(1 - a_z**2)
        heading = axle.cross(n) / rho
        e_r = (n - a_z * axle) / rho
        loaded_radius = asm.height(c) / rho
        pen_expr = radius - loaded_radius
        return n, e_r, loaded_radius, pen_expr, pen_expr.diff(t), a_z, heading
    ground = terrain.contact(asm, asm.terrain, name, c, axle, carrier.frame, radius)   # on its tangent plane
    n = ground.normal
    a_z = ground.axle.dot(n)
    heading = ground.axle.cross(n) / sm.sqrt(1 - a_z**2)
    return n, ground.e_r, ground.loaded_radius, ground.penetration, ground.penetration_rate, a_z, heading


def _lateral(asm: Assembly, name: str, v_sy, speed, pen, fz, kappa, contact, a_z, tyre: dict, pac: dict):
    """The longitudinal slip force, lateral force, aligning moment and the lateral
    deflection state (if any) of the tyre model of ``asm.options["tyre"]``:
    Pacejka '87 or MF 6.1 with relaxation, or the seed's Fx and damper."""
    if asm.options["tyre"] == "seed":
        fy = asm.define(f"{name}_Fy", asm.law(name, "tyre lateral force", f"{name}.Fy",
                                              seed_lateral_force(v_sy, pen, tyre["c_lat"], tyre["w"]), "N",
                                              f"lateral force of the tyre of wheel {name} (the seed's damper)"))
        return pacejka.longitudinal(100 * kappa, fz / 1000, pac["Fx"]), fy, sm.S.Zero, []
    t = me.dynamicsymbols._t
    d = asm.define
    uy = me.dynamicsymbols(f"tyre_{name}_uy")
    uy_rate = d(f"{name}_uy_rate", -v_sy - speed * uy / tyre["sigma_y"])
    asm.add_state(StateEquation(uy, uy.diff(t) - uy_rate, "m",
                                f"lateral deflection of the contact patch of wheel {name}", 1e-3,
                                atol=DEFLECTION_ATOL))
    tan_alpha = uy / tyre["sigma_y"]
    asm.add_output(f"{name}.alpha", sm.atan(tan_alpha), "rad")
    fx, fy, mz = _slip_forces(asm, name, kappa, tan_alpha, a_z, fz, tyre, pac)
    fy = d(f"{name}_Fy", asm.law(name, "tyre lateral force", f"{name}.Fy",
                                 fy + carcass_damper_force(uy_rate, tyre["c_y"], contact), "N",
                                 f"lateral force of the tyre of wheel {name} (slip and carcass damping)"))
    mz = asm.law(name, "tyre aligning moment", f"{name}.Mz", mz, "N m",
                 f"aligning moment of the tyre of wheel {name}")
    return fx, fy, d(f"{name}_Mz", mz), [uy]


def _slip_forces(asm: Assembly, name: str, kappa, tan_alpha, a_z, fz, tyre: dict, pac: dict):
    """(Fx, Fy, Mz) of the slip for longitudinal slip ``kappa``, slip angle
    ``atan(tan_alpha)`` (positive when the patch slides to the right: the force
    points left), the axle's component ``a_z`` along the ground normal (the
    camber) and load ``fz`` [N]: Pacejka '87 (pure slip, or combined with the
    weighting functions of COMBINED_87) or MF 6.1 (:mod:`mf61`; TNO's slip
    angle and camber are minus ours)."""
    d = asm.define
    if asm.options["tyre"] == "mf61":
        p = {**pac["mf61"], "UNLOADED_RADIUS": tyre["radius"]}
        cos_alpha = 1 / sm.sqrt(1 + tan_alpha**2)
        gamma = d(f"{name}_camber", sm.asin(a_z))      # TNO: positive with the top leaning to -y
        return mf61.forces(p, kappa, -tan_alpha, gamma, fz, cos_alpha, slip(asm))
    alpha_deg = d(f"{name}_alpha_deg", sm.atan(tan_alpha) * 180 / sm.pi)
    # Camber thrust acts towards the side the wheel top leans to; a_z > 0
    # leans the top to the right (-y), hence the minus sign.
    camber_deg = d(f"{name}_camber_deg", -sm.asin(a_z) * 180 / sm.pi)
    fx = pacejka.longitudinal(100 * kappa, fz / 1000, pac["Fx"])
    fy = pacejka.lateral(alpha_deg, fz / 1000, camber_deg, pac["Fy"])
    mz = pacejka.aligning(alpha_deg, fz / 1000, camber_deg, pac["Mz"])
    if slip(asm) == "combined":
        b = pac["combined"]
        fx, fy = pacejka.combined(fx, fy, kappa, tan_alpha, b["Bx_alpha"], b["By_kappa"])
    return fx, fy, mz
