"""ds.explore (issue 27): from a slider's change event to the figures updated,
the model warm, on the headland turn (10 s, model tractor, numba): the app
driven as its widgets drive it (``slider.value = x`` runs the handler, which
re-runs the scenario and redraws the trajectory, angles and pressures), round
by round against a plain ``simulate`` of the same scenario in the same round (a
busy machine slows both alike).  Three ways: the figures made ahead in the idle
time before the change (what the app does between two changes in a kernel), not
made ahead, and with the 3D view redrawn too.  Each round first waits (at most
QUIET_WAIT s) for other users' load to drop (bench/sweep.py's OtherLoad), and
each change records the load the others put on the machine while it ran."""
from __future__ import annotations

import statistics
import time

from .common import ROOT
from .sweep import OtherLoad

HEADLAND = ROOT / "scenarios" / "headland_turn.toml"
MASSES = (1100.0, 1300.0)      # [kg] the rear frame's mass, alternated (each change is a real change)
GOAL = 0.5                     # [s] change event -> figures updated
QUIET_WAIT = 20.0              # [s] at most, before each round
QUIET = 0.25                   # [cores] other users' load of a quiet change


def _change(app, prepared: bool, load: OtherLoad) -> dict:
    mass = MASSES[1] if app.explorer.values["bodies.V2.mass"] == MASSES[0] else MASSES[0]
    if prepared:
        app.prepare()

    def step():
        tic = time.perf_counter()
        app.sliders["bodies.V2.mass"].value = mass
        return time.perf_counter() - tic
    wall, other = load.measure(step, [p for p in (app.renderer.pid,) if p is not None])
    assert app.explorer.current.values["bodies.V2.mass"] == mass, app.status.value
    return {"wall": wall, "other_load": other, **app.timings}


def run(quick: bool = False) -> dict:
    from dualsteer.explore import explore
    from dualsteer.runtime.simulation import simulate

    rounds = 3 if quick else 9
    load = OtherLoad()
    app = explore(HEADLAND, vary={"bodies.V2.mass": MASSES}, debounce=0, view=False)     # loads and compiles
    simulate(HEADLAND)
    deadline = time.monotonic() + 60
    while not app.renderer.parallel and time.monotonic() < deadline:      # the figure worker has started
        time.sleep(0.1)
    parallel = app.renderer.parallel
    plain, ahead, fresh, view, waits = [], [], [], [], []
    for _ in range(rounds):
        waits.append(load.quiet(QUIET_WAIT, QUIET))
        tic = time.perf_counter()
        simulate(HEADLAND)
        plain.append(time.perf_counter() - tic)
        app.show_view.value = False
        ahead.append(_change(app, True, load))
        fresh.append(_change(app, False, load))
        app.show_view.value = True
        view.append(_change(app, True, load))
    app.close()

    def median(rows, key="wall"):
        return statistics.median(r[key] for r in rows)
    base = statistics.median(plain)
    res = {"rounds": rounds, "simulate": base, "simulated": float(app.explorer.current.result.t[-1]),
           "goal": GOAL, "parallel": parallel, "quiet_waits": waits}
    for name, rows in (("prepared", ahead), ("not_prepared", fresh), ("with_3d_view", view)):
        quiet = [r for r in rows if r["other_load"] is not None and r["other_load"] < QUIET]
        res[name] = {"wall": median(rows), "run": median(rows, "run"), "figures": median(rows, "figures"),
                     "first_figure": median(rows, "first_figure"),
                     "view": median(rows, "view"), "ratio": median(rows) / base,
                     "other_load": median([r for r in rows if r["other_load"] is not None], "other_load")
                     if any(r["other_load"] is not None for r in rows) else None,
                     "quiet": len(quiet), "quiet_wall": median(quiet) if quiet else None,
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
         f"(explore/renderer.py: the pressures in a worker){one}.  Each round waited up to {QUIET_WAIT:g} s for "
         f"other users' load to drop below {QUIET:g} cores; the load they put on the machine during each change "
         "is measured (median below), and the median of the changes made while it stayed below that is given "
         "apart (quiet).", "",
         "| update | change -> figures [s] | of it: run [s] | figures [s] | 3D view [s] | vs plain simulate | "
         "change -> first figure (trajectory, the first tab) [s] | others' load [cores] | "
         "quiet changes: n, median [s] |",
         "|---|---|---|---|---|---|---|---|---|"]
    for title, key in rows:
        v = r[key]
        other = f"{v['other_load']:.2f}" if v.get("other_load") is not None else "-"
        quiet = f"{v['quiet']}, {v['quiet_wall']:.3f}" if v.get("quiet_wall") is not None else f"{v.get('quiet', 0)}, -"
        first = f"{v['first_figure']:.3f}" if v.get("first_figure") is not None else "-"
        L.append(f"| {title} | {v['wall']:.3f} | {v['run']:.3f} | {v['figures']:.3f} | {v['view']:.3f} | "
                 f"{v['ratio']:.2f} x | {first} | {other} | {quiet} |")
    return L
