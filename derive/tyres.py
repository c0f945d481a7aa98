"""Wheels on flat ground: contact geometry, vertical spring-damper, slip with
relaxation, and the tyre force models.

Contact geometry of a wheel of radius r with centre c and axle unit vector a on
the ground plane z = 0 (normal n = +z):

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
"""
from __future__ import annotations

import sympy as sm
import sympy.physics.mechanics as me

from . import pacejka, smooth
from .assembly import Assembly, StateEquation
from .bodies import Body, rigid_body
from .joints import pin

TYRE_MODELS = ("pacejka87", "seed")


def tyre_parameters(asm: Assembly) -> dict[str, sm.Symbol]:
    P = asm.params
    s = {
        "radius": P.scalar("tyre.radius", "m", "unloaded tyre radius"),
        "k": P.scalar("tyre.vertical_stiffness", "N/m", "vertical stiffness of the contact"),
        "c": P.scalar("tyre.vertical_damping", "N s/m", "vertical damping of the contact"),
        "w": P.scalar("tyre.contact_width", "m",
                      "smoothing width of the vertical contact (exact beyond it)"),
        "sigma_x": P.scalar("tyre.relaxation_length_x", "m", "longitudinal relaxation length"),
        "v_eps": P.scalar("tyre.speed_floor", "m/s",
                          "speed below which |V_cx| is rounded off in the relaxation equations"),
    }
    if asm.options["tyre"] == "pacejka87":
        s["sigma_y"] = P.scalar("tyre.relaxation_length_y", "m", "lateral relaxation length")
    else:
        s["c_lat"] = P.scalar("tyre.lateral_damping", "N s/m",
                              "lateral damper of the seed's contact model (section 7.6)")
    return s


def pacejka_parameters(asm: Assembly, which: str) -> dict[str, sm.Symbol]:
    return {c: asm.params.scalar(f"pacejka.{which}.{c}", _pacejka_unit(which, c),
                                 f"Pacejka '87 coefficient {c} of {which} (Fz in kN, slip in %, angles in deg)")
            for c in pacejka.COEFFICIENTS[which]}


def _pacejka_unit(which, c):
    return "1" if c == "C" else "paper units"


def wheel(asm: Assembly, name: str, body_name: str, carrier: Body, doc: str,
          tyre: dict, pac: dict | None) -> Body:
    """Add wheel ``name`` (FL, FR, BL, BR) spinning about ``carrier``'s y axis
    through its mass centre, with drive torque input ``T_<name>`` and its tyre."""
    N = asm.N
    t = me.dynamicsymbols._t
    w = asm.add_body(rigid_body(asm.params, body_name, doc))
    spin = asm.add_joint(pin(f"spin_{name}", carrier, w, w.cm, "y"))
    torque = asm.add_input(f"T_{name}", "N m", f"drive (+) or brake (-) torque on wheel {name}, "
                                              "reacted by its carrier")
    axle = carrier.frame.y
    asm.add_load((w.frame, torque * axle), (carrier.frame, -torque * axle))

    n = N.z
    c = w.masscenter
    a_z = axle.dot(n)
    rho = sm.sqrt(1 - a_z**2)
    heading = axle.cross(n) / rho
    lateral = n.cross(heading)
    e_r = (n - a_z * axle) / rho
    loaded_radius = asm.height(c) / rho
    pen_expr = tyre["radius"] - loaded_radius
    v_c = c.vel(N)
    r_cp = -loaded_radius * e_r
    v_patch = v_c + w.frame.ang_vel_in(N).cross(r_cp)
    d = asm.define
    pen = d(f"{name}_penetration", pen_expr)
    pen_rate = d(f"{name}_penetration_rate", pen_expr.diff(t))
    v_cx = d(f"{name}_v_cx", v_c.dot(heading))
    v_sx = d(f"{name}_v_sx", v_patch.dot(heading))
    v_sy = d(f"{name}_v_sy", v_patch.dot(lateral))
    fz = d(f"{name}_Fz", smooth.unilateral(pen, pen_rate, tyre["k"], tyre["c"], tyre["w"], 1.0))
    speed = smooth.smooth_abs(v_cx, tyre["v_eps"])

    ux = me.dynamicsymbols(f"tyre_{name}_ux")
    asm.add_state(StateEquation(ux, ux.diff(t) + v_sx + speed * ux / tyre["sigma_x"], "m",
                                f"longitudinal deflection of the contact patch of wheel {name}", 1e-3))
    fx = d(f"{name}_Fx", pacejka.longitudinal(100 * ux / tyre["sigma_x"], fz / 1000, pac["Fx"]))
    if asm.options["tyre"] == "pacejka87":
        uy = me.dynamicsymbols(f"tyre_{name}_uy")
        asm.add_state(StateEquation(uy, uy.diff(t) + v_sy + speed * uy / tyre["sigma_y"], "m",
                                    f"lateral deflection of the contact patch of wheel {name}", 1e-3))
        alpha_deg = d(f"{name}_alpha_deg", sm.atan(uy / tyre["sigma_y"]) * 180 / sm.pi)
        # Camber thrust acts towards the side the wheel top leans to; a_z > 0
        # leans the top to the right (-y), hence the minus sign.
        camber_deg = d(f"{name}_camber_deg", -sm.asin(a_z) * 180 / sm.pi)
        fy = d(f"{name}_Fy", pacejka.lateral(alpha_deg, fz / 1000, camber_deg, pac["Fy"]))
        mz = d(f"{name}_Mz", pacejka.aligning(alpha_deg, fz / 1000, camber_deg, pac["Mz"]))
        asm.add_output(f"{name}.alpha", alpha_deg * sm.pi / 180, "rad")
    else:
        fy = d(f"{name}_Fy", -tyre["c_lat"] * v_sy * smooth.ramp_slope(pen, tyre["w"]))
        mz = sm.S.Zero
    force = fx * heading + fy * lateral + fz * n
    asm.add_load((c, force), (w.frame, r_cp.cross(force) + mz * n))
    asm.potential_energy.append(smooth.unilateral_energy(pen, tyre["k"], tyre["w"]))
    asm.add_output(f"{name}.Fx", fx, "N")
    asm.add_output(f"{name}.Fy", fy, "N")
    asm.add_output(f"{name}.Fz", fz, "N")
    asm.add_output(f"{name}.Mz", mz, "N m")
    asm.add_output(f"{name}.kappa", ux / tyre["sigma_x"], "1")
    asm.add_output(f"{name}.v_sx", v_sx, "m/s")
    asm.add_output(f"{name}.v_sy", v_sy, "m/s")
    asm.add_output(f"{name}.penetration", pen, "m")
    asm.wheels[name] = {"body": w, "joint": spin, "carrier": carrier}
    return w
