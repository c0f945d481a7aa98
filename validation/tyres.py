"""The tyre forces the generated model computes, against the Pacejka '87
formulas (Bakker, Nyborg & Pacejka, SAE 870421; coefficients of the thesis'
Table 5) evaluated here independently, in the paper's units: slip in %, slip
angle and camber in deg, Fz in kN, forces in N, moment in N m.

Sign conventions (ISO, wheel axes x forward, y left, z up): kappa > 0 is
traction slip and gives Fx > 0; alpha > 0 when the contact patch slides to the
right of the wheel heading, giving Fy > 0 (to the left) and a negative
(restoring) Mz; camber > 0 leans the wheel top to the left.

The model's Fx and Fy also carry the carcass damper, c_x du_x/dt and
c_y du_y/dt (derive/tyres.py); the reference adds it, with the rates of the
patch deflections from their relaxation equations and the parameter set."""
from __future__ import annotations

import math

import numpy as np

from .check import Check, check

# Table 5 of the thesis (the paper's coefficients)
FX = dict(C=1.65, a1=-21.3, a2=1144, a3=49.6, a4=226, a5=0.069, a6=-0.006, a7=0.056, a8=0.486)
FY = dict(C=1.30, a1=-22.1, a2=1011, a3=1078, a4=1.82, a5=0.208, a6=0, a7=-0.354, a8=0.707,
          a9=0.028, a10=0, a11=14.8)
MZ = dict(C=2.40, a1=-2.72, a2=-2.28, a3=-1.86, a4=-2.73, a5=0.11, a6=-0.07, a7=0.643, a8=-4.04,
          a9=0.015, a10=-0.07, a11=0.945)


def paper_fx(s, fz):
    """Fx [N] at slip s [%] and load fz [kN] (the paper's equations, written out)."""
    C = FX["C"]
    D = FX["a1"] * fz**2 + FX["a2"] * fz
    if D == 0.0:
        return 0.0
    BCD = (FX["a3"] * fz**2 + FX["a4"] * fz) / math.exp(FX["a5"] * fz)
    B = BCD / (C * D)
    E = FX["a6"] * fz**2 + FX["a7"] * fz + FX["a8"]
    phi = (1 - E) * s + E / B * math.atan(B * s)
    return D * math.sin(C * math.atan(B * phi))


def paper_lateral(c, alpha, fz, gamma, moment):
    """Fy [N] (moment False) or Mz [N m] (True) at slip angle alpha [deg],
    load fz [kN], camber gamma [deg]."""
    C = c["C"]
    D = c["a1"] * fz**2 + c["a2"] * fz
    if D == 0.0:
        return 0.0
    if moment:
        BCD = (c["a3"] * fz**2 + c["a4"] * fz) / math.exp(c["a5"] * fz)
    else:
        BCD = c["a3"] * math.sin(c["a4"] * math.atan(c["a5"] * fz))
    B = BCD / (C * D)
    E = c["a6"] * fz**2 + c["a7"] * fz + c["a8"]
    Sh = c["a9"] * gamma
    Sv = (c["a10"] * fz**2 + c["a11"] * fz) * gamma
    phi = (1 - E) * (alpha + Sh) + E / B * math.atan(B * (alpha + Sh))
    return D * math.sin(C * math.atan(B * phi)) + Sv


def paper_fy(alpha, fz, gamma=0.0):
    return paper_lateral(FY, alpha, fz, gamma, False)


def paper_mz(alpha, fz, gamma=0.0):
    return paper_lateral(MZ, alpha, fz, gamma, True)


def camber_deg(run, wheel_body):
    """Camber from the wheel pose: the axle's world z component a_z > 0 leans
    the top to the right, so camber = -asin(a_z)."""
    from dualsteer.runtime.viewing import body_pose
    _, R = body_pose(run, wheel_body)
    return -np.degrees(np.arcsin(np.clip(R[:, 2, 1], -1, 1)))


@check("Tyres", slow=True)
def tyre_forces_against_formula(ctx) -> list[Check]:
    """Every output row of the figure eight (all four wheels, loads 1.8 to 9 kN,
    slip from both traction and cornering)."""
    from .numerics import figure8
    run = figure8(ctx)
    coeff_ok = all(ctx.params.get(f"pacejka.Fx.{k}") == v for k, v in FX.items()) and \
        all(ctx.params.get(f"pacejka.Fy.{k}") == v for k, v in FY.items()) and \
        all(ctx.params.get(f"pacejka.Mz.{k}") == v for k, v in MZ.items())
    worst = {"Fx": 0.0, "Fy": 0.0, "Mz": 0.0}
    scale = {"Fx": 0.0, "Fy": 0.0, "Mz": 0.0}
    samples = {}
    contact_ok = True
    for w, body in (("FL", "VFL"), ("FR", "VFR"), ("BL", "VBL"), ("BR", "VBR")):
        kappa, alpha = 100 * run.channel(f"{w}.kappa"), np.degrees(run.channel(f"{w}.alpha"))
        fz, cam = run.channel(f"{w}.Fz") / 1e3, camber_deg(run, body)
        # rates of the patch deflections from the relaxation equations (the outputs are IDA's
        # interpolation between steps, where y' is the interpolant's, not the equation's)
        speed = np.sqrt(run.channel(f"{w}.v_cx") ** 2 + ctx.params.get("tyre.speed_floor") ** 2)
        rate = {d: -run.channel(f"{w}.v_s{d}") - speed * run.channel(f"tyre_{w}_u{d}")
                / ctx.params.get(f"tyre.relaxation_length_{d}") for d in "xy"}
        # the carcass damper acts fully beyond the contact width, where every wheel is here throughout
        contact_ok &= bool(np.all(run.channel(f"{w}.penetration") >= ctx.params.get("tyre.contact_width")))
        ref = {"Fx": np.array([paper_fx(s, z) for s, z in zip(kappa, fz)])
               + ctx.params.get("tyre.carcass_damping_x") * rate["x"],
               "Fy": np.array([paper_fy(a, z, g) for a, z, g in zip(alpha, fz, cam)])
               + ctx.params.get("tyre.carcass_damping_y") * rate["y"],
               "Mz": np.array([paper_mz(a, z, g) for a, z, g in zip(alpha, fz, cam)])}
        for k in worst:
            model = run.channel(f"{w}.{k}")
            worst[k] = max(worst[k], float(np.max(np.abs(model - ref[k]))))
            scale[k] = max(scale[k], float(np.max(np.abs(ref[k]))))
        samples[w] = (alpha, fz, run.channel(f"{w}.Fy"), kappa, run.channel(f"{w}.Fx"))
    figure = _figure(ctx, samples)
    rows = []
    for k, unit in (("Fx", "N"), ("Fy", "N"), ("Mz", "N m")):
        rel = worst[k] / scale[k]
        rows.append(Check("Tyres", f"{k} of the generated model along the figure eight",
                          "Pacejka '87 formula (Bakker et al. 1987, thesis Table 5) evaluated "
                          "independently at the model's slip, slip angle, camber and load"
                          + (" (+ carcass damper c du/dt)" if k != "Mz" else ""),
                          "< 1e-9 of the largest force", f"{rel:.1e} (largest |{k}| {scale[k]:.0f} {unit})",
                          rel < 1e-9 and coeff_ok and contact_ok, figure=figure if k == "Fy" else None,
                          note="" if coeff_ok else "parameter file coefficients differ from Table 5"))
    return rows


def _figure(ctx, samples):
    if ctx.figure_dir is None:
        return None
    from matplotlib.figure import Figure
    fig = Figure(figsize=(11, 4))
    ax1, ax2, ax3 = fig.subplots(1, 3)
    a = np.linspace(-12, 12, 200)
    s = np.linspace(-30, 30, 200)
    for j, load in enumerate((2.0, 4.0, 8.0)):
        ax1.plot(s, [paper_fx(x, load) for x in s], color=f"C{j}", label=f"{load:.0f} kN")
        ax2.plot(a, [paper_fy(x, load) for x in a], color=f"C{j}", label=f"{load:.0f} kN")
        ax3.plot(a, [paper_mz(x, load) for x in a], color=f"C{j}", label=f"{load:.0f} kN")
    for _w, (alpha, _fz, fy, kappa, fx) in samples.items():
        ax1.plot(kappa, fx, ".", ms=2, color="k", alpha=0.3)
        ax2.plot(alpha, fy, ".", ms=2, color="k", alpha=0.3)
    ax1.set_xlabel("slip kappa [%]")
    ax1.set_ylabel("Fx [N]")
    ax2.set_xlabel("slip angle alpha [deg]")
    ax2.set_ylabel("Fy [N]")
    ax3.set_xlabel("slip angle alpha [deg]")
    ax3.set_ylabel("Mz [N m]")
    for ax in (ax1, ax2, ax3):
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8)
    ax1.set_title("Pacejka '87 at 2, 4, 8 kN;\ndots: model along figure 8 (1.8-9 kN)", fontsize=9)
    fig.tight_layout()
    return ctx.figure(fig, "tyres")
