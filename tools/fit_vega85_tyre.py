"""The bundled MF 6.1 tyre of the Vega 85 (params/vega85.tir): MF 6.1 fitted
by ``dualsteer.tyres.fit_tyre`` to the seed's Pacejka '87 curves (the
coefficients of params/vega85.toml), and the agreement figure
docs/img/tyre_fit_vega85.png.  ``python tools/fit_vega85_tyre.py``.

The '87 curves: pure slip at zero camber, loads 2 to 10 kN (the Vega 85's
static wheel loads are 2.7 to 8.6 kN), slip -0.4 to 0.4, slip angle -0.3 to
0.3 rad.  TNO's slip angle is minus the '87's (derive/tyres.py).  What the
curves do not determine comes from vega85.toml (radius, vertical stiffness
and damping) or is chosen: FNOMIN 6 kN; the combined-slip coefficients give
the weighting of the '87 combination (RBX1 = Bx_alpha, RBY1 = By_kappa, shape 1,
no shift or curvature); camber, pressure and the other terms 0 (the '87 camber
terms are not carried over)."""
from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import sympy as sm

ROOT = Path(__file__).resolve().parent.parent
TIR = ROOT / "params" / "vega85.tir"
FIGURE = ROOT / "docs" / "img" / "tyre_fit_vega85.png"
RIG = ROOT / "tyres" / "examples" / "vega85_87_rig.csv"      # the curves as a rig file (docs/tyres.md)
LOADS = (2000.0, 4000.0, 6000.0, 8000.0, 10000.0)      # [N]
# terms the '87 tyre at zero camber has not (shifts, drive/brake asymmetry, residual torque): kept 0
NOT_IN_87 = ("PEX4", "PHX1", "PHX2", "PVX1", "PVX2", "PEY3", "PHY1", "PHY2", "PVY1", "PVY2", "QHZ1", "QHZ2",
             "QBZ10", "QDZ6", "QDZ7")


def curves_87(params):
    """Rig columns of the '87 tyre: pure longitudinal and pure lateral sweeps."""
    from dualsteer.derive import pacejka
    a = {w: {c: params.get(f"pacejka.{w}.{c}") for c in pacejka.COEFFICIENTS[w]} for w in ("Fx", "Fy", "Mz")}
    s, al, fz = sm.symbols("s al fz")
    fx = sm.lambdify((s, fz), pacejka.longitudinal(s, fz, a["Fx"]), "numpy")
    fy = sm.lambdify((al, fz), pacejka.lateral(al, fz, 0, a["Fy"]), "numpy")
    mz = sm.lambdify((al, fz), pacejka.aligning(al, fz, 0, a["Mz"]), "numpy")
    sl = np.linspace(-0.4, 0.4, 41)
    sa = np.linspace(-0.3, 0.3, 41)
    cols = {k: [] for k in ("FZ", "SA", "SL", "IA", "FX", "FY", "MZ")}
    for load in LOADS:
        for x, y in ((sl, np.zeros_like(sl)), (np.zeros_like(sa), sa)):
            kn = load / 1000
            alpha_87 = np.degrees(-y)                         # TNO's slip angle is minus ours
            cols["FZ"].append(np.full_like(x, load))
            cols["SL"].append(x)
            cols["SA"].append(y)
            cols["IA"].append(np.zeros_like(x))
            cols["FX"].append(fx(100 * x, kn) * np.ones_like(x))
            cols["FY"].append(fy(alpha_87, kn) * np.ones_like(x))
            cols["MZ"].append(mz(alpha_87, kn) * np.ones_like(x))
    return {k: np.concatenate(v) for k, v in cols.items()}


def main() -> None:
    from dualsteer.tyres.fit import default_free, fit_tyre
    from dualsteer.tyres.rig import RigData, write_rig
    from dualsteer.tyres.tir_writer import write_tir

    import dualsteer as ds
    params = ds.load_parameters("vega85", "tractor_combined")
    cols = curves_87(params)
    base = {"FNOMIN": 6000.0, "UNLOADED_RADIUS": params.get("tyre.radius"),
            "VERTICAL_STIFFNESS": params.get("tyre.vertical_stiffness"),
            "VERTICAL_DAMPING": params.get("tyre.vertical_damping"),
            "RBX1": params.get("pacejka.combined.Bx_alpha"), "RCX1": 1.0,
            "RBY1": params.get("pacejka.combined.By_kappa"), "RCY1": 1.0}
    RIG.parent.mkdir(parents=True, exist_ok=True)
    write_rig(RIG, cols)
    data = RigData(RIG, cols)
    fit = fit_tyre(data, base=base, free=tuple(k for k in default_free(data) if k not in NOT_IN_87))
    print(fit.table())
    comments = {k: f"fitted to the '87 curves (+- {fit.interval[k]:.3g}, 95 %)" for k in fit.free}
    write_tir(TIR, fit.values, comments,
              "BCS/Ferrari Vega 85 tyres: MF 6.1 fitted to the seed's Pacejka '87 curves\n"
              "(params/vega85.toml) by tools/fit_vega85_tyre.py; docs/tyres.md")
    figure(params, fit.values, cols)
    print(f"{TIR}\n{FIGURE}\n{RIG}")


def figure(params, values, cols) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from dualsteer.tyres.fit import evaluate
    fig, axes = plt.subplots(1, 3, figsize=(13, 4))
    model = evaluate(values, cols)
    for load in (2000.0, 6000.0, 10000.0):
        for ax, channel, x, which in ((axes[0], "FX", "SL", 0), (axes[1], "FY", "SA", 1), (axes[2], "MZ", "SA", 1)):
            k = np.flatnonzero((cols["FZ"] == load) & ((cols["SA"] == 0) if which == 0 else (cols["SL"] == 0)))
            k = k[np.argsort(cols[x][k], kind="stable")]
            line, = ax.plot(cols[x][k], cols[channel][k], "-", lw=3, alpha=0.4, label=f"'87, {load / 1000:g} kN")
            ax.plot(cols[x][k], model[channel][k], "--", color=line.get_color(), label=f"MF 6.1, {load / 1000:g} kN")
    for ax, title, xl, yl in ((axes[0], "longitudinal", "slip SL [1]", "FX [N]"),
                              (axes[1], "lateral", "slip angle SA [rad] (TNO)", "FY [N]"),
                              (axes[2], "aligning moment", "slip angle SA [rad] (TNO)", "MZ [N m]")):
        ax.set_title(title)
        ax.set_xlabel(xl)
        ax.set_ylabel(yl)
        ax.grid(True, alpha=0.3)
    axes[0].legend(fontsize=7)
    fig.suptitle("Vega 85 tyre: Pacejka '87 (seed) and the MF 6.1 fit of params/vega85.tir")
    fig.tight_layout()
    FIGURE.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(FIGURE, dpi=100)


if __name__ == "__main__":
    sys.path.insert(0, str(ROOT))
    main()
