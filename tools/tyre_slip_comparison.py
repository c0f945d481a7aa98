"""figure8 and the headland turn with pure and combined slip, Pacejka '87 and
MF 6.1 (docs/tyres.md, "Combined against pure slip"):
``python tools/tyre_slip_comparison.py`` prints the table of docs/tyres.md and
writes docs/img/tyre_slip_comparison.png."""
from __future__ import annotations

import dataclasses
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
FIGURE = ROOT / "docs" / "img" / "tyre_slip_comparison.png"
MODELS = (("tractor", "vega85", "'87, pure"), ("tractor_combined", "vega85", "'87, combined"),
          ("tractor_mf61", "vega85_mf61", "MF 6.1, pure"), ("tractor_mf61_combined", "vega85_mf61", "MF 6.1, combined"))
SCENARIOS = ("figure8", "headland_turn")


def main() -> None:
    import dualsteer as ds
    runs = {}
    for scenario in SCENARIOS:
        base = ds.load_scenario(scenario)
        for model, params, label in MODELS:
            sc = dataclasses.replace(base, model=model)
            runs[scenario, label] = ds.simulate(sc, ds.load_parameters(params, model), label=label)
    print("| scenario | tyres | end x [m] | end y [m] | heading [deg] | max yaw rate [deg/s] "
          "| largest distance from '87 pure [mm] | largest kappa, alpha [1, deg] | complete |")
    print("|---|---|---|---|---|---|---|---|---|")
    for scenario in SCENARIOS:
        ref = runs[scenario, MODELS[0][2]]
        for _, _, label in MODELS:
            r = runs[scenario, label]
            x, y = r.channel("V1.x"), r.channel("V1.y")
            n = min(len(x), len(ref.t))
            gap = np.max(np.hypot(x[:n] - ref.channel("V1.x")[:n], y[:n] - ref.channel("V1.y")[:n]))
            kappa = max(np.max(np.abs(r.channel(f"{w}.kappa"))) for w in ("FL", "FR", "BL", "BR"))
            alpha = max(np.max(np.abs(r.channel(f"{w}.alpha"))) for w in ("FL", "FR", "BL", "BR"))
            print(f"| {scenario} | {label} | {x[-1]:.3f} | {y[-1]:.3f} | {np.degrees(r.channel('V1.yaw')[-1]):.2f} | "
                  f"{np.degrees(np.max(np.abs(r.channel('imu.yaw_rate')))):.1f} | {1000 * gap:.1f} | "
                  f"{kappa:.3f}, {np.degrees(alpha):.1f} | {r.complete} |")
    figure(runs)


def figure(runs) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, 2, figsize=(12, 5))
    for ax, scenario in zip(axes, SCENARIOS):
        for (_, _, label), style in zip(MODELS, ("-", "--", "-", "--")):
            r = runs[scenario, label]
            ax.plot(r.channel("V1.x"), r.channel("V1.y"), style, label=label, lw=1.5)
        ax.set_title(scenario)
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")
        ax.axis("equal")
        ax.grid(True, alpha=0.3)
        ax.legend()
    fig.suptitle("Path of V1: Pacejka '87 and MF 6.1 tyres, pure and combined slip")
    fig.tight_layout()
    fig.savefig(FIGURE, dpi=100)


if __name__ == "__main__":
    sys.path.insert(0, str(ROOT))
    main()
