"""ds.explore (issue 27): from a slider's change event to the figures updated,
the model warm, on the headland turn (10 s, model tractor, numba): the app
driven as its widgets drive it (``slider.value = x`` runs the handler, which
re-runs the scenario and redraws the trajectory, angles and pressures), round
by round against a plain ``simulate`` of the same scenario in the same run (a
busy machine slows both alike).  Three ways: the figures made ahead in the idle
time before the change (what the app does between two changes in a kernel), not
made ahead, and with the 3D view redrawn too."""
from __future__ import annotations

import os
import statistics
import time

from .common import ROOT

HEADLAND = ROOT / "scenarios" / "headland_turn.toml"
MASSES = (1100.0, 1300.0)      # [kg] the rear frame's mass, alternated (each change is a real change)
GOAL = 0.5                     # [s] change event -> figures updated


def _change(app, prepared: bool) -> dict:
    mass = MASSES[1] if app.explorer.values["bodies.V2.mass"] == MASSES[0] else MASSES[0]
    if prepared:
        app.prepare()
    tic = time.perf_counter()
    app.sliders["bodies.V2.mass"].value = mass
    wall = time.perf_counter() - tic
    assert app.explorer.current.values["bodies.V2.mass"] == mass, app.status.value
    return {"wall": wall, **app.timings}


def run(quick: bool = False) -> dict:
    from dualsteer.explore import explore
    from dualsteer.runtime.simulation import simulate

    rounds = 3 if quick else 9
    app = explore(HEADLAND, vary={"bodies.V2.mass": MASSES}, debounce=0, view=False)     # loads and compiles
    simulate(HEADLAND)
    deadline = time.monotonic() + 60
    while not app.renderer.parallel and time.monotonic() < deadline:      # the figure worker has started
        time.sleep(0.1)
    parallel = app.renderer.parallel
    load_before = os.getloadavg()[0]
    plain, ahead, fresh, view = [], [], [], []
    for _ in range(rounds):
        tic = time.perf_counter()
        simulate(HEADLAND)
        plain.append(time.perf_counter() - tic)
        app.show_view.value = False
        ahead.append(_change(app, prepared=True))
        fresh.append(_change(app, prepared=False))
        app.show_view.value = True
        view.append(_change(app, prepared=True))
    app.close()

    def median(rows, key="wall"):
        return statistics.median(r[key] for r in rows)
    base = statistics.median(plain)
    res = {"rounds": rounds, "simulate": base, "simulated": float(app.explorer.current.result.t[-1]),
           "goal": GOAL, "parallel": parallel, "load_average": [load_before, os.getloadavg()[0]]}
    for name, rows in (("prepared", ahead), ("not_prepared", fresh), ("with_3d_view", view)):
        res[name] = {"wall": median(rows), "run": median(rows, "run"), "figures": median(rows, "figures"),
                     "view": median(rows, "view"), "ratio": median(rows) / base,
                     "all": sorted(r["wall"] for r in rows)}
    return res


def render(r: dict) -> list[str]:
    rows = (("figures made ahead in the idle time (the app in a kernel)", "prepared"),
            ("figures not made ahead", "not_prepared"), ("figures made ahead, 3D view redrawn too", "with_3d_view"))
    one = "" if r["parallel"] else " (the worker did not start: here one)"
    L = ["", "## Exploring in Jupyter (ds.explore, docs/visualisation.md)", "",
         f"From a slider's change event to the figures updated (trajectory, angles, pressures as SVG), model warm, "
         f"`scenarios/headland_turn.toml` ({r['simulated']:.0f} s, numba), the rear frame's mass changed each time; "
         f"median of {r['rounds']} rounds.  Baseline in the same rounds: a plain `simulate` of the same scenario, "
         f"{r['simulate']:.3f} s.  The figures are drawn by two processes "
         f"(explore/renderer.py: the pressures in a worker){one}.",
         "",
         "| update | change -> figures [s] | of it: run [s] | figures [s] | 3D view [s] | vs plain simulate |",
         "|---|---|---|---|---|---|"]
    for title, key in rows:
        v = r[key]
        L.append(f"| {title} | {v['wall']:.3f} | {v['run']:.3f} | {v['figures']:.3f} | {v['view']:.3f} | "
                 f"{v['ratio']:.2f} x |")
    load = r.get("load_average")
    if load:
        L += ["", f"The machine's load average (1 min) was {load[0]:.1f} before and {load[1]:.1f} after the rounds "
              "(2 cores: above about 1, other users share them and every time above grows)."]
    return L
