"""Quasi-static tip-over on a side slope: the slope at which the uphill wheels
unload, as a function of the articulation angle (``dualsteer tipover``).

The tractor stands on the plane of a model of its family on a sloped plane
(:func:`slope_model`: ``tractor_terrain``; slope ``theta`` rising to the left
of its base body V1, ``terrain.slope_heading = pi/2``), wheels
braked, valves closed, at rest.  For each slope the static equilibrium is
solved from the generated model: height, pitch and roll on the tyres, the
loop closures and forces, the tyre patch deflections that hold the tractor
on the slope (the contact patches stick: their creep equations are left
out; the wheels are braked: their spin equations are left out) and the line
pressures (closed valves, trapped oil at ``preload``).  The tyre forces on the
slope are statically indeterminate (eight patch deflections for three
in-plane balances): the least-squares steps take the smallest deflections
that balance, which leaves the wheel loads unaffected.

As the slope rises the uphill wheels unload; the lighter one (rear) lifts
first (``first_lift``), the tractor then stands on three wheels until the
other uphill wheel lifts (``tip``): beyond it there is no equilibrium on the
wheels.  Both are roots of the lifting wheel's penetration in the slope,
found by bracketing and Brent's method on static solutions (continued from
the previous slope).

The tyres may slide before the tractor tips: the wheel loads are computed
with the tyres' peak force raised (``grip``: the Pacejka D coefficients a1,
a2 of Fx and Fy scaled, or MF 6.1's LMUX, LMUY; the cornering stiffness
unchanged), i.e. for a
tractor that does not slide, and ``slides`` is the slope at which the actual
tyres' peak lateral forces at those loads (Pacejka's D, all four at their
peak: the best case) just hold the tractor, sum D(Fz_i) = W sin(slope).
"""
from __future__ import annotations

import argparse
import json
import math
import sys
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from dualsteer.runtime.cli import FORCE_HELP
from dualsteer.runtime.errors import InputError, finite_number, shown
from dualsteer.runtime.files import RUN_MARKER, Initial, ParameterSet, check_output_folder, output_folder
from dualsteer.runtime.model import Model
from dualsteer.runtime.solvers import backend as make_backend
from dualsteer.runtime.solvers import consistent, initial_guess

from .equilibrium import DEFAULT_PRELOAD, NotConverged, gauss_newton, resolve_parameters, steering_systems
from .option_range import check_articulation, option_range

SLOPE_KEYS = ("terrain.slope", "terrain.slope_heading")   # a model on a sloped plane has these
GRIP_FOR_TIP = 4.0                    # Pacejka peak scale when the tip-over limit is computed
SLOPE_STEP = math.radians(5.0)        # [rad] continuation step
MIN_STEP = math.radians(0.002)        # [rad] smallest step before a slope counts as without equilibrium
MAX_SLOPE = math.radians(75.0)


class TipoverError(InputError):
    pass


def tyre_of(model: Model) -> str | None:
    """The model's tyre option (pacejka87, seed, mf61)."""
    return model.manifest.get("options", {}).get("tyre")


def slope_model(family: str, tyre: str | None = None) -> Model | None:
    """The first model of ``family`` (in the registry's order) whose vehicle has
    wheels and stands on a sloped plane (parameters ``terrain.slope``,
    ``terrain.slope_heading``), with ``tyre`` tyres if given; None if there is none."""
    for name in Model.available():
        model = Model.load(name)
        if (model.family == family and model.vehicle.base is not None and len(model.vehicle.wheels) >= 3
                and all(k in model.parameter_keys for k in SLOPE_KEYS) and tyre in (None, tyre_of(model))):
            return model
    return None


def uphill(model: Model) -> tuple[str, ...]:
    """The wheels on the uphill side: the slope rises to the left (+y) of the base body."""
    return tuple(w.name for w in model.vehicle.wheels if w.side > 0)


@dataclass
class StaticState:
    slope: float
    y: np.ndarray
    loads: dict[str, float]           # [N] wheel loads Fz
    penetration: dict[str, float]     # [m]


@dataclass
class TipoverPoint:
    gamma: float                      # [rad]
    first_lift: float | None          # [rad] slope at which the first uphill wheel lifts
    first_wheel: str | None
    tip: float | None                 # [rad] slope at which the second uphill wheel lifts
    slides: float | None              # [rad] slope beyond which the tyres (actual grip) cannot hold
    loads_level: dict[str, float] = field(default_factory=dict)   # [N] on level ground
    reasons: dict[str, str] = field(default_factory=dict)   # why a value is None: "first_lift", "tip", "slides"
    computed_to: float = 0.0          # [rad] the steepest slope with a static equilibrium found
    failed: bool = False              # the continuation stopped before it reached a limit (not physics)

    def row(self) -> dict:
        def deg(v):
            return (None if v is None else round(math.degrees(v), 3))
        return {"gamma_deg": round(math.degrees(self.gamma), 3), "first_lift_deg": deg(self.first_lift),
                "first_wheel": self.first_wheel, "tip_deg": deg(self.tip), "slides_deg": deg(self.slides),
                "computed_to_deg": deg(self.computed_to),
                **{f"Fz_{w}_level_N": round(v, 1) for w, v in self.loads_level.items()},
                **{f"{k}_reason": self.reasons.get(k) for k in ("first_lift", "tip", "slides")}}

    def notes(self) -> list[str]:
        """One line for each value that is None: why."""
        return [f"gamma {math.degrees(self.gamma):.1f} deg, {_COLUMNS[k]}: {self.reasons[k]}"
                for k in ("first_lift", "tip", "slides") if k in self.reasons]


_COLUMNS = {"first_lift": "first lift", "tip": "uphill wheels unloaded", "slides": "slides at"}


@dataclass
class TipoverResult:
    points: list[TipoverPoint]
    params: ParameterSet
    grip: float

    def table(self) -> list[dict]:
        return [p.row() for p in self.points]

    @property
    def complete(self) -> bool:
        """False when the continuation stopped at some angle before it reached a limit."""
        return not any(p.failed for p in self.points)

    def text(self) -> str:
        """The table, a footnote mark (*) on each missing value, and the footnotes: why."""
        lines = ["gamma [deg]  first lift [deg] (wheel)  uphill wheels unloaded [deg]  slides at [deg]"]
        for p in self.points:
            fl = f"{math.degrees(p.first_lift):8.2f} ({p.first_wheel})" if p.first_lift is not None else "      --*"
            tip = f"{math.degrees(p.tip):8.2f}" if p.tip is not None else "      --*"
            sl = f"{math.degrees(p.slides):8.2f}" if p.slides is not None else \
                f"> {math.degrees(p.computed_to):.2f}*"
            lines.append(f"{math.degrees(p.gamma):11.1f}  {fl:>24s}  {tip:>28s}  {sl:>15s}")
        notes = [n for p in self.points for n in p.notes()]
        return "\n".join(lines + [f"* {n}" for n in notes])

    def figure(self):
        import matplotlib
        matplotlib.use("Agg") if "matplotlib.pyplot" not in sys.modules else None
        import matplotlib.pyplot as plt
        g = [math.degrees(p.gamma) for p in self.points]
        fig, ax = plt.subplots(figsize=(7, 4.5))
        ax.plot(g, [math.degrees(p.tip) if p.tip is not None else np.nan for p in self.points], "o-",
                label="uphill wheels unloaded (tip-over)")
        ax.plot(g, [math.degrees(p.first_lift) if p.first_lift is not None else np.nan for p in self.points],
                "s--", label="first uphill wheel lifts")
        if any(p.slides is not None for p in self.points):
            ax.plot(g, [math.degrees(p.slides) if p.slides is not None else np.nan for p in self.points],
                    "^:", label="tyres slide (actual grip)")
        ax.set_xlabel("articulation angle gamma [deg]")
        ax.set_ylabel("side slope [deg]")
        ax.set_title("Quasi-static side-slope limit (slope rising to the left of V1)")
        ax.grid(True, alpha=0.3)
        ax.legend()
        fig.tight_layout()
        return fig

    def write(self, out_dir: str | Path, force: bool = False) -> Path:
        """tipover.csv, summary.json (the table, with the run-folder marker) and
        tipover.png, written to a temporary folder next to ``out_dir`` and moved
        into place (docs/errors.md: a new or empty folder, or an earlier
        tip-over folder; a folder with other files only with ``force``)."""
        out_dir = Path(out_dir)
        with output_folder(out_dir, force, kind="tipover", inputs=self.params.files()) as (tmp, marker):
            rows = self.table()
            keys = list(rows[0])
            with (tmp / "tipover.csv").open("w") as fh:
                fh.write(",".join(keys) + "\n")
                for r in rows:
                    fh.write(",".join("" if r[k] is None else str(r[k]) for k in keys) + "\n")
            (tmp / "summary.json").write_text(json.dumps(
                {RUN_MARKER: marker, "study": "tipover", "complete": self.complete,
                 "model": self.params.model.name, "parameters": str(self.params.path) if self.params.path else None,
                 "uphill": "left of V1 (+y)", "grip_for_tip": self.grip, "points": rows}, indent=1) + "\n")
            import matplotlib.pyplot as plt
            fig = self.figure()
            fig.savefig(tmp / "tipover.png", dpi=110)
            plt.close(fig)
        return out_dir


class _Statics:
    """Static equilibrium of a vehicle on a sloped plane, wheels braked, patches sticking."""

    def __init__(self, params: ParameterSet, gamma: float, preload: float, backend="numba"):
        self.model = params.model
        self.params = params
        self.be = make_backend(self.model, backend) if isinstance(backend, str) else backend
        m = self.model
        idx = m.state_index
        vehicle = m.vehicle
        self.wheels = tuple(w.name for w in vehicle.wheels)
        self.gamma = gamma
        self.preload = preload
        self.systems = steering_systems(m)
        self.p_base = params.replace({"terrain.slope_heading": math.pi / 2, "terrain.slope": 0.0}).vector()
        self.slope_index = m.parameter_names.index("terrain.slope")
        base = vehicle.base
        self.roll = idx[base.roll]
        unknown = [base.z, base.pitch, base.roll]
        unknown += [m.state_names[i] for i in m.states_in("q_dep", "lambda")]
        deflections = {d for w in vehicle.wheels for d in w.deflections}
        unknown += [n for n in m.state_names if n in deflections or m.manifest["states"][idx[n]]["unit"] == "Pa"]
        self.unknown = np.array([idx[n] for n in unknown], dtype=int)
        speeds = m.manifest["speed_order"]
        dyn = m.rows("dynamic")
        braked = {w.spin_rate for w in vehicle.wheels}
        rows = [dyn[k] for k, s in enumerate(speeds) if s not in braked]
        rows += list(m.rows("position"))
        rows += [r for r, i in zip(m.rows("state"), m.states_in("x"))
                 if m.manifest["states"][i]["unit"] == "Pa"]
        self.rows = np.array(rows, dtype=int)
        self.scale = np.array([s["atol"] for s in m.manifest["states"]], dtype=float)[self.unknown] * 100.0
        self.level = self._level_state()

    def _level_state(self) -> np.ndarray:
        m = self.model
        init = Initial(pressure=self.preload, states={m.vehicle.articulation.angle: self.gamma})
        y = initial_guess(m, self.params, init)
        st = consistent(m, self.be, self.p_base, np.zeros(len(m.input_names)), 0.0, y, settle=True)
        y = st.y.copy()
        y[m.states_in("u", "u_dep", "a_dep")] = 0.0
        for s in self.systems:
            key = f"circuit.{s}"
            if f"p_{s}_pump" in m.state_index:
                gain = self.params.get(f"{key}.relief_gain")
                y[m.state_index[f"p_{s}_pump"]] = self.params.get(f"{key}.relief_pressure") + \
                    (self.params.get(f"{key}.pump_flow") / gain if gain > 0 else 0.0)
        return y

    def _p(self, slope):
        p = self.p_base.copy()
        p[self.slope_index] = slope
        return p

    def solve(self, slope: float, guess: np.ndarray, guess_slope: float | None = None) -> StaticState:
        """The static state on ``slope`` from ``guess`` (a state on ``guess_slope``:
        it is first tilted with the plane, which turns about V1's x axis)."""
        m, be = self.model, self.be
        p = self._p(slope)
        u = np.zeros(len(m.input_names))
        zeros = np.zeros(m.n)
        idx = m.state_index
        pairs = [(idx[f"p_{s}_A"], idx[f"p_{s}_B"]) for s in self.systems]
        guess = guess.copy()
        if guess_slope is not None:
            guess[self.roll] += slope - guess_slope
        base = guess.copy()

        def unpack(z):
            y = base.copy()
            y[self.unknown] = z * self.scale
            return y

        def fun(z):
            y = unpack(z)
            r = be.residual(0.0, y, zeros, p, u)[self.rows]
            extra = [((y[a] + y[b]) / 2 - self.preload) / 1e5 for a, b in pairs]
            return np.concatenate([r, extra])

        def jac(z):
            y = unpack(z)
            J = be.iteration_matrix(0.0, y, zeros, p, u, 0.0)[np.ix_(self.rows, self.unknown)] * self.scale
            extra = np.zeros((len(pairs), len(self.unknown)))
            pos = {i: k for k, i in enumerate(self.unknown)}
            for k, (a, b) in enumerate(pairs):
                extra[k, pos[a]] = extra[k, pos[b]] = 0.5 * self.scale[pos[a]] / 1e5
            return np.vstack([J, extra])

        sol = gauss_newton(fun, jac, guess[self.unknown] / self.scale, tol=1e-9, max_iter=20)
        y = unpack(sol.z)
        out = dict(zip(m.output_names, be.outputs(0.0, y, zeros, p, u)))
        return StaticState(slope, y, {w: float(out[f"{w}.Fz"]) for w in self.wheels},
                           {w: float(out[f"{w}.penetration"]) for w in self.wheels})


def _solve_or_none(statics: _Statics, slope, guess: StaticState):
    try:
        return statics.solve(slope, guess.y, guess.slope)
    except (NotConverged, np.linalg.LinAlgError):
        return None


def _step(statics: _Statics, state: StaticState, target: float):
    """The static state at ``target`` from ``state``, in smaller steps where a
    step does not converge; None when even the smallest step fails (no
    equilibrium beyond ``state.slope``)."""
    while state.slope < target - 1e-12:
        step = target - state.slope
        while True:
            nxt = _solve_or_none(statics, state.slope + step, state)
            if nxt is not None:
                state = nxt
                break
            step /= 4.0
            if step < MIN_STEP:
                return None
    return state


def _lift_slope(states: list[StaticState], wheel: str) -> float:
    """The slope at which ``wheel``'s load reaches zero, from the last two states
    before it lifts: on rigid supports the loads are exactly A cos(theta) +
    B sin(theta) (the statics are linear in the two components of gravity), so
    the fit through two nearby states extrapolates to the lift."""
    a, b = states[-2], states[-1]
    M = np.array([[math.cos(a.slope), math.sin(a.slope)], [math.cos(b.slope), math.sin(b.slope)]])
    A, B = np.linalg.solve(M, [a.loads[wheel], b.loads[wheel]])
    root = math.atan2(A, -B)
    return root if root > b.slope - 1e-9 else b.slope


def _approach(statics: _Statics, states: list[StaticState], wheel: str, limit: float) -> list[StaticState]:
    """States closer and closer to the slope where ``wheel`` lifts (it keeps a
    load in each), until the next step would be smaller than MIN_STEP or reach
    ``limit``: the last two are what :func:`_lift_slope` extrapolates from."""
    for _ in range(12):
        estimate = min(_lift_slope(states, wheel), limit) if len(states) > 1 else limit
        gap = estimate - states[-1].slope
        if gap < 4 * MIN_STEP:
            break
        st = _step(statics, states[-1], states[-1].slope + 0.5 * gap)
        if st is None or st.loads[wheel] <= 0.0:
            break
        states.append(st)
    return states


@dataclass
class Scan:
    """What :func:`_scan` found: the level state, each uphill wheel lift (slope,
    wheel) in order, the states passed, and why it stopped before every uphill
    wheel had lifted (None when they all did, or when they kept load to MAX_SLOPE)."""

    level: StaticState
    lifts: list[tuple[float, str]]
    states: list[StaticState]
    stopped: str | None = None


def _deg(v: float) -> str:
    return f"{math.degrees(v):.2f} deg"


def _no_equilibrium(statics: _Statics, state: StaticState, target: float) -> str:
    """Why the step from ``state`` towards ``target`` failed: the Gauss-Newton
    message of the smallest step tried."""
    try:
        statics.solve(state.slope + MIN_STEP, state.y, state.slope)
        return f"the static solution did not converge between {_deg(state.slope)} and {_deg(target)}"
    except NotConverged as exc:
        return f"no static equilibrium found beyond {_deg(state.slope)} ({exc})"
    except np.linalg.LinAlgError as exc:
        return f"no static equilibrium found beyond {_deg(state.slope)} (singular Jacobian: {exc})"


def _scan(statics: _Statics) -> Scan:
    """Walk up the slope from level ground until every uphill wheel has lifted
    (each lift a root of its load, extrapolated from nearby states), the slope
    reaches MAX_SLOPE, or the continuation stops (``Scan.stopped`` says where and why)."""
    level = statics.solve(0.0, statics.level)
    scan = Scan(level, [], [level])
    lifted: set[str] = set()
    slope = 0.0
    up = uphill(statics.model)
    while slope < MAX_SLOPE and len(scan.lifts) < len(up):
        target = min(slope + SLOPE_STEP, MAX_SLOPE)
        nxt = _step(statics, scan.states[-1], target)
        loaded = [w for w in up if w not in lifted]
        if nxt is not None and all(nxt.loads[w] > 0.0 for w in loaded):
            scan.states.append(nxt)
            slope = target
            continue
        # a wheel lifts before target (or the equilibrium ends): the one whose load runs out first
        branch = [s for s in scan.states if all(s.loads[w] > 0.0 for w in loaded)]
        if len(branch) < 2:
            scan.stopped = (_no_equilibrium(statics, scan.states[-1], target) if nxt is None else
                            f"a wheel lifted within one step of {_deg(scan.states[-1].slope)}; "
                            f"too few states with load to extrapolate from")
            break
        wheel = min(loaded, key=lambda w: _lift_slope(branch, w))
        branch = _approach(statics, branch, wheel, target)
        root = _lift_slope(branch, wheel)
        if nxt is None and root > target + MIN_STEP:       # no wheel lifts here: the equilibrium ends
            scan.states = branch
            scan.stopped = (_no_equilibrium(statics, branch[-1], target)
                            + f" with every uphill wheel loaded (wheel {wheel} would lift at {_deg(root)})")
            break
        scan.lifts.append((root, wheel))
        lifted.add(wheel)
        scan.states = branch
        if len(scan.lifts) == len(up):
            break
        after = root + 0.1 * SLOPE_STEP
        beyond = _step(statics, scan.states[-1], after)   # onto the next regime
        if beyond is None:
            scan.stopped = (f"after wheel {wheel} lifted at {_deg(root)}: "
                            + _no_equilibrium(statics, scan.states[-1], after))
            break
        if beyond.loads[wheel] > 0.0:
            scan.stopped = (f"wheel {wheel}'s load extrapolated to zero at {_deg(root)} but it still carries "
                            f"{beyond.loads[wheel]:.0f} N at {_deg(after)}")
            break
        scan.states.append(beyond)
        slope = beyond.slope
    return scan


def _point(gamma: float, scan: Scan, slides: float | None, n_uphill: int) -> TipoverPoint:
    """The table row of one articulation angle, with a reason for each value the scan did not find."""
    top = max(s.slope for s in scan.states)
    first = scan.lifts[0] if scan.lifts else (None, None)
    tip = scan.lifts[1][0] if len(scan.lifts) > 1 else None
    reasons = {}
    missing = "the continuation stopped: " + scan.stopped if scan.stopped else \
        f"the uphill wheels keep load up to {_deg(MAX_SLOPE)}, the steepest slope computed"
    if first[0] is None:
        reasons["first_lift"] = missing
    if tip is None and n_uphill > 1:
        reasons["tip"] = missing
    if slides is None:
        reasons["slides"] = f"the tyres' peak lateral forces hold the tractor up to {_deg(top)}, the steepest " \
                            "slope with a static equilibrium computed"
    return TipoverPoint(float(gamma), first[0], first[1], tip, slides, scan.level.loads, reasons, top,
                        scan.stopped is not None)


def peak_lateral_force(params: ParameterSet, fz: float) -> float:
    """Peak lateral force [N] of a tyre at load ``fz`` [N]: Pacejka '87's D = (a1 Fz + a2) Fz (Fz in kN),
    or MF 6.1's D_y = mu_y Fz at zero camber (4.E22, 4.E23)."""
    if tyre_of(params.model) == "mf61":
        g = {k: params.get(f"mf61.{k}") for k in ("FNOMIN", "LFZO", "PDY1", "PDY2", "PPY3", "PPY4", "LMUY",
                                                  "INFLPRES", "NOMPRES")}
        dfz = max(fz, 0.0) / (g["LFZO"] * g["FNOMIN"]) - 1.0
        dpi = (g["INFLPRES"] - g["NOMPRES"]) / g["NOMPRES"]
        mu = (g["PDY1"] + g["PDY2"] * dfz) * (1 + g["PPY3"] * dpi + g["PPY4"] * dpi**2) * g["LMUY"]
        return max(mu * max(fz, 0.0), 0.0)
    f = max(fz, 0.0) / 1000.0
    return max((params.get("pacejka.Fy.a1") * f + params.get("pacejka.Fy.a2")) * f, 0.0)


def _with_grip(params: ParameterSet, grip: float) -> ParameterSet:
    """The tyres' peak force scaled by ``grip``, the cornering and slip stiffness unchanged:
    Pacejka '87's a1, a2 of Fx and Fy, or MF 6.1's LMUX, LMUY."""
    keys = ("mf61.LMUX", "mf61.LMUY") if tyre_of(params.model) == "mf61" else \
        tuple(f"pacejka.{f}.{a}" for f in ("Fx", "Fy") for a in ("a1", "a2"))
    return params.replace({k: params.get(k) * grip for k in keys})


def _slide_slope(params: ParameterSet, states: list[StaticState]) -> float | None:
    """The slope where the tyres' peak lateral forces at their loads just hold the
    tractor: sum D(Fz_i) = W sin(slope) (all four at their peak: the best case),
    interpolated between the scanned states; None when they hold all the way."""
    mass = sum(params.get(k) for k in params.model.parameter_keys if k.startswith("bodies.") and k.endswith(".mass"))
    weight = mass * params.get("gravity")
    margin = [sum(peak_lateral_force(params, load) for load in st.loads.values()) - weight * math.sin(st.slope)
              for st in states]
    for k in range(1, len(states)):
        if margin[k - 1] > 0 >= margin[k]:
            a, b = states[k - 1].slope, states[k].slope
            return a + (b - a) * margin[k - 1] / (margin[k - 1] - margin[k])
    return None


def tipover(params="vega85", gammas=(0.0,), *, grip: float = GRIP_FOR_TIP, preload: float = DEFAULT_PRELOAD,
            backend="numba") -> TipoverResult:
    """For each articulation angle in ``gammas`` [rad]: the side slopes at which
    the first uphill wheel lifts and at which both have (tip-over), computed
    with the tyres' peak force scaled by ``grip`` (so that the tractor does not
    slide first), and the slope at which the actual tyres' peak lateral forces
    no longer hold it."""
    params = _checked_parameters(params)
    gammas = _checked_angles(gammas)
    if not finite_number(grip) or grip < 1.0:
        raise TipoverError(f"tipover: grip must be a finite number >= 1, got {shown(grip)}")
    if not finite_number(preload) or preload <= 0:
        raise TipoverError(f"tipover: preload must be a finite pressure > 0 [Pa], got {shown(preload)}")
    if backend not in ("numba", "casadi"):
        raise TipoverError(f"tipover: backend must be numba or casadi, got {shown(backend)}")
    gripped = _with_grip(params, grip)
    be = make_backend(params.model, backend)
    points = []
    for g in gammas:
        statics = _Statics(gripped, g, float(preload), be)
        scan = _scan(statics)
        points.append(_point(g, scan, _slide_slope(params, scan.states), len(uphill(statics.model))))
    return TipoverResult(points, params, grip)


def _checked_parameters(params) -> ParameterSet:
    """The parameter set a tip-over study takes, for its family's model of a wheeled
    vehicle on a sloped plane (tractor_terrain for the tractor)."""
    params, _ = resolve_parameters(params, None)
    model = slope_model(params.model.family, tyre_of(params.model))
    if model is None and slope_model(params.model.family) is not None:
        raise TipoverError(f"{params.path}: this parameter set is for {tyre_of(params.model)!r} tyres (model "
                           f"{params.model.name}), and no model of its family has them on a sloped plane")
    if model is None:
        raise TipoverError(f"{params.path}: tip-over needs a tractor parameter set (of a family with a model "
                           f"of a wheeled vehicle on a sloped plane, terrain.slope), got model family "
                           f"{params.model.family!r}")
    return params.for_model(model)


def _checked_angles(gammas) -> list[float]:
    """Articulation angles [rad]: finite, within the stroke."""
    if finite_number(gammas):
        gammas = [gammas]
    values = [g.item() if isinstance(g, np.generic) else g for g in gammas] \
        if isinstance(gammas, (list, tuple, np.ndarray)) else []
    if not values or not all(finite_number(g) for g in values):
        raise TipoverError(f"tipover: gammas must be finite articulation angles [rad], got {shown(gammas)}")
    gammas = [float(g) for g in values]
    check_articulation("tipover: gammas", np.degrees(gammas))
    return gammas


# --- command line ------------------------------------------------------------------------------

def _angles(text: str) -> list[float]:
    grid = option_range("--gamma", text, "degrees", 200, "-30:30:5")
    check_articulation("--gamma", grid)
    return [math.radians(v) for v in grid]


def add_arguments(command: str, parser: argparse.ArgumentParser) -> None:
    parser.add_argument("params", nargs="?", default="vega85",
                        help="parameter set (file or bundled name) or scenario; default vega85")
    parser.add_argument("--gamma", default="-30:30:10",
                        help="articulation angles [deg]: DEG or START:STOP:STEP (default -30:30:10; "
                             "a negative start needs the = form: --gamma=-20:20:5)")
    parser.add_argument("--grip", type=float, default=GRIP_FOR_TIP,
                        help=f"scale of the tyres' peak force for the tip-over limit, >= 1 (default {GRIP_FOR_TIP})")
    parser.add_argument("--out", help="output folder (default results/tipover): new, empty or an earlier "
                                      "output folder of tipover (replaced as a whole)")
    parser.add_argument("--force", action="store_true", help=FORCE_HELP)


def prepare(command: str, args: argparse.Namespace):
    """Everything ``tipover`` checks before it works: the angles, the grip, the
    parameter set, the output folder; returns (parameters, angles [rad], out)."""
    gammas = _angles(args.gamma)
    if not finite_number(args.grip) or args.grip < 1.0:
        raise TipoverError(f"--grip: must be a finite number >= 1, got {shown(args.grip)}")
    params = _checked_parameters(args.params)
    out = Path(args.out) if args.out else Path("results") / "tipover"
    check_output_folder(out, args.force, kind="tipover", inputs=params.files())     # before the long work
    return params, gammas, out


def run(command: str, args: argparse.Namespace) -> int:
    try:
        params, gammas, out = prepare(command, args)
        result = tipover(params, gammas, grip=args.grip)
        print(result.text())
        result.write(out, force=args.force)
    except InputError as exc:
        print(f"dualsteer: error: {exc}", file=sys.stderr)
        return 2
    print(f"results in {out.resolve()}")
    if not result.complete:
        print("dualsteer: error: tipover: the continuation stopped before a limit at some angle "
              "(the lines marked * above; results kept, summary.json complete = false)", file=sys.stderr)
        return 1
    return 0
