"""Modes of a linear model: eigenvalues with frequency and damping, and a name
read off each mode shape.

What moves is measured by energies of the mode shape (complex amplitudes,
time averages):

* kinetic, ``1/2 v^H M v`` with the mass matrix M of the tree read off the
  dynamic rows (dF/du' and dF/d(a_dep)), split by groups of speeds
  (:func:`kinetic_groups`, from the model's vehicle): forward, lateral,
  bounce, roll, pitch, yaw of the base body (V1); articulation (with its
  cylinders); front steering (hubs, tie bar, front cylinders); wheel spins;
* oil compression in each line, ``1/2 (V / beta) |dp|^2`` (V / beta read off
  the line's pressure row);
* tyre patch deflections, ``1/2 k |du|^2`` with k the slope of the tyre force
  in the deflection (from the outputs, by central differences).

And the planar motion: the yaw rates of V1 (r1, the yaw-rate variable) and of
V2 (r2 = r1 - gamma'); the articulation index ``|gamma'| / (|r1| + |r2|)``
is 0 when the frames yaw together as one body and 1 when they turn against
each other with equal amplitudes.

Names (:func:`name_mode`), in the order tried:

* |lambda| below :data:`NEUTRAL` [1/s] (time constant over 100 s): *neutral*
  (zero: the oil trapped in a closed steering system, the forward speed
  without rolling resistance) or *slow* (the creep that the cylinders'
  leakage allows: articulation, front steer, crab, a slight turn relaxing),
  named after the indicator state that moves most (:func:`slow_indicators`);
* a pump line (its own pressure, relaxed by the relief valve);
* the tyre lags (first-order relaxation of the contact patches), lateral or
  longitudinal, when the patch energy dominates a real mode;
* the lateral plane (lateral, yaw, articulation energy dominant):
  **snaking** (oscillatory, V1 and V2 yawing out of phase; "with the front
  steering" when the hubs swing more than twice the yaw rate),
  **jack-knife** (non-oscillatory, articulation index above 1/2: the
  articulation folds), **yaw/sideslip (oversteer mode)** (non-oscillatory,
  the frames yawing nearly together: the yaw/sideslip mode of the rigid
  vehicle, He et al.'s "oversteer" mode, which diverges when the vehicle
  oversteers), **yaw/sideslip oscillation** (the same mode pair when it
  oscillates, as in an understeering vehicle with lagging tyres);
* roll, bounce, pitch ("bounce and pitch" when both carry at least half as
  much energy), surge (forward), front steering (hubs on the front
  cylinders), wheel spin (each wheel against its tyre carcass; which
  wheels).

There is no suspension in the tractor model: no wheel-hop modes.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..equilibrium import steering_systems
from .linearise import LinearModel

ZERO = 1e-7             # [1/s] below this an eigenvalue is zero: a conserved quantity
NEUTRAL = 1e-2          # [1/s] below this a mode is neutral for driving (time constant over 100 s,
                        # a driver corrects it without noticing): listed, never counted as least
                        # damped or unstable
OSCILLATORY = 1e-3      # relative imaginary part above which a mode oscillates
GROUPS = ("forward", "lateral", "bounce", "roll", "pitch", "yaw", "articulation", "steering", "spin")
PLANAR = ("lateral", "yaw", "articulation")
LATERAL_NAMES = ("snaking", "jack-knife", "yaw/sideslip")


def slow_indicators(model) -> list[tuple[str, float, str]]:
    """Indicators of the slow modes, from the model's vehicle and steering systems:
    (state, typical size, what it means)."""
    v = model.vehicle
    rows = [(v.base.vx, 0.1, "forward speed (no rolling resistance)")] if v.base else []
    for system in steering_systems(model):
        rows += [(f"p_{system}_{line}", 1e5, f"oil trapped in the {system} lines (valve closed)") for line in "AB"]
    if v.articulation:
        rows.append((v.articulation.angle, 0.01, "articulation creep (cylinder leakage)"))
    if v.steering:
        rows.append((v.steering.angle, 0.01, "front steer creep (cylinder leakage)"))
    if v.base:
        rows += [(v.base.vy, 0.01, "crab: articulation and front steer creep together (cylinder leakage)"),
                 (f"{v.base.yaw}'", 0.001, "turning drift: a slight turn that the cylinder leakage relaxes")]
    return rows


def kinetic_groups(model) -> dict[str, tuple[str, ...]]:
    """The speeds of each group of :data:`GROUPS` (the model's vehicle)."""
    v = model.vehicle
    b = v.base
    groups = dict.fromkeys(GROUPS, ())
    if b:
        groups.update(forward=(b.vx,), lateral=(b.vy,), bounce=(b.vz,), roll=(b.wx,), pitch=(b.wy,), yaw=(b.wz,))
    if v.articulation:
        groups["articulation"] = v.articulation.speeds
    if v.steering:
        groups["steering"] = v.steering.speeds
    groups["spin"] = tuple(w.spin_rate for w in v.wheels)
    return groups


@dataclass
class Mode:
    eigenvalue: complex
    name: str
    energy: dict[str, float]           # shares (sum 1) by group: kinetic groups, "tyre_x", "tyre_y", "oil"
    articulation_index: float          # |gamma'| / (|r1| + |r2|), nan when the frames do not yaw
    yaw_phase: float                   # [deg] phase of r2 against r1 (0: together, 180: against)
    shape: dict[str, complex] = field(repr=False, default_factory=dict)

    @property
    def frequency(self) -> float:
        """[Hz] damped frequency (0 for a real mode)."""
        return abs(self.eigenvalue.imag) / (2 * math.pi)

    @property
    def natural_frequency(self) -> float:
        return abs(self.eigenvalue) / (2 * math.pi)

    @property
    def damping_ratio(self) -> float:
        """-Re(lambda) / |lambda| (1 for a decaying real mode, < 0 when unstable)."""
        lam = self.eigenvalue
        return -lam.real / abs(lam) if abs(lam) > 0 else 0.0

    @property
    def neutral(self) -> bool:
        return abs(self.eigenvalue) < NEUTRAL

    @property
    def oscillatory(self) -> bool:
        return abs(self.eigenvalue.imag) > OSCILLATORY * abs(self.eigenvalue)

    @property
    def stable(self) -> bool:
        return self.neutral or self.eigenvalue.real < 0

    @property
    def lateral(self) -> bool:
        """A mode of the lateral plane (snaking, jack-knife, yaw/sideslip)."""
        return not self.neutral and self.name.startswith(LATERAL_NAMES)


def modes(lin: LinearModel) -> list[Mode]:
    """Every mode of ``lin`` (one per complex-conjugate pair, the one with
    Im >= 0), least damped first (neutral modes last).  The zero eigenvalues
    (conserved quantities) span a subspace whose eigenvectors are arbitrary:
    its basis is rotated so that each vector moves one indicator
    (:func:`slow_indicators`, chosen by a pivoted QR decomposition) and named
    after it."""
    lam, V = lin.eigen()
    tools = _EnergyTools(lin)
    out = []
    zero = np.flatnonzero(np.abs(lam) < ZERO)
    if len(zero):
        V = V.copy()
        V[:, zero] = _rotate_zero_space(np.real(V[:, zero]), lin)
    for k in range(len(lam)):
        if lam[k].imag < -OSCILLATORY * abs(lam[k]):
            continue
        out.append(name_mode(lam[k], V[:, k], lin, tools))
    out.sort(key=lambda m: (m.neutral, -m.eigenvalue.real / max(abs(m.eigenvalue), 1e-300)
                            if not m.neutral else 0.0, m.eigenvalue.real))
    return out


def _indicators(lin: LinearModel):
    rows = [(k, lin.index[name], size, text) for k, (name, size, text) in enumerate(slow_indicators(lin.steady.model))
            if name in lin.index]
    return rows


def _rotate_zero_space(X: np.ndarray, lin: LinearModel) -> np.ndarray:
    """A basis of span(X) whose vectors each move one indicator (the others chosen stay 0)."""
    import scipy.linalg
    rows = _indicators(lin)
    if not rows:
        return X
    R = np.array([X[i] / size for _, i, size, _ in rows])          # indicators x basis
    k = X.shape[1]
    _, _, piv = scipy.linalg.qr(R.T, pivoting=True)
    chosen = piv[:min(k, len(rows))]
    S = R[chosen]
    if S.shape[0] < k or np.linalg.matrix_rank(S) < k:
        return X
    return X @ np.linalg.inv(S)


def _slow_name(lin: LinearModel, shape: dict) -> str:
    rows = _indicators(lin)
    if not rows:
        return "conserved quantity"
    amps = [abs(shape.get(lin.names[i], 0.0)) / size for _, i, size, _ in rows]
    return rows[int(np.argmax(amps))][3]


class _EnergyTools:
    """Mass matrix, line compliances and tyre stiffnesses at the steady state."""

    def __init__(self, lin: LinearModel):
        self.lin = lin
        st = lin.steady
        m, be = st.model, st.backend
        self.vehicle = m.vehicle
        self.groups = kinetic_groups(m)
        J0 = be.iteration_matrix(0.0, st.y, st.yp, st.p, st.u, 0.0).copy()
        J1 = be.iteration_matrix(0.0, st.y, st.yp, st.p, st.u, 1.0) - J0
        speeds = m.manifest["speed_order"]
        idx = m.state_index
        dyn = m.rows("dynamic")
        cols = []
        for s in speeds:
            i = idx[s]
            cols.append(J1[dyn, i] if m.blocks[i] == "u" else J0[dyn, idx[s + "_acc"]])
        self.M = np.column_stack(cols)
        self.speeds = speeds
        x_states = m.states_in("x")
        state_rows = m.rows("state")
        self.compliance = {}
        for i, row in zip(x_states, state_rows):
            if m.manifest["states"][i]["unit"] == "Pa":
                self.compliance[m.state_names[i]] = float(J1[row, i])
        self.stiffness = {}             # deflection state -> (stiffness of its force [N/m], "x" or "y")
        for wheel in self.vehicle.wheels:
            for name, axis in zip(wheel.deflections, "xy"):
                channel = wheel.channel(f"F{axis}")
                if channel not in m.output_names:
                    continue
                i, k = m.state_index[name], m.output_names.index(channel)
                h = 1e-6
                yy = st.y.copy()
                yy[i] += h
                up = be.outputs(0.0, yy, st.yp, st.p, st.u)[k]
                yy[i] -= 2 * h
                down = be.outputs(0.0, yy, st.yp, st.p, st.u)[k]
                self.stiffness[name] = (abs(up - down) / (2 * h), axis)


def name_mode(lam: complex, x: np.ndarray, lin: LinearModel, tools: _EnergyTools | None = None) -> Mode:
    """Energies, planar motion and a name for the mode (lam, x) of ``lin``."""
    tools = tools or _EnergyTools(lin)
    index = lin.index
    shape = {n: complex(v) for n, v in zip(lin.names, x)}

    def amp(name):
        return shape.get(name, 0.0)

    v = np.array([amp(s) for s in tools.speeds])
    energy = {}
    for group, members in tools.groups.items():
        sel = [k for k, s in enumerate(tools.speeds) if s in members]
        if sel:
            energy[group] = 0.25 * float(np.real(np.conj(v[sel]) @ tools.M[np.ix_(sel, sel)] @ v[sel]))
    oil = {n: 0.25 * c * abs(amp(n)) ** 2 for n, c in tools.compliance.items()}
    energy["oil"] = sum(oil.values())
    for axis in "xy":
        energy[f"tyre_{axis}"] = sum(0.25 * k * abs(amp(n)) ** 2 for n, (k, a) in tools.stiffness.items() if a == axis)
    total = sum(energy.values()) or 1.0
    shares = {k: e / total for k, e in energy.items()}

    vehicle = tools.vehicle
    base = vehicle.base
    r1 = (amp(f"{base.yaw}'") if f"{base.yaw}'" in index else amp(base.wz)) if base else 0.0
    g_dot = amp(vehicle.articulation.rate) if vehicle.articulation else 0.0
    r2 = r1 - g_dot
    denom = abs(r1) + abs(r2)
    art = abs(g_dot) / denom if denom > 1e-300 else float("nan")
    phase = math.degrees(abs(np.angle(r2 / r1))) if abs(r1) > 1e-300 and abs(r2) > 1e-300 else float("nan")
    mode = Mode(complex(lam), "", shares, art, phase, shape)
    mode.name = _name(mode, oil, tools, shape)
    return mode


def _wheels(shape, vehicle, axis: int) -> str:
    """Which wheels' tyre deflections (``axis`` 0: longitudinal, 1: lateral) carry the motion."""
    amps = {w.name: abs(shape.get(w.deflections[axis], 0.0)) if len(w.deflections) > axis else 0.0
            for w in vehicle.wheels}
    return _which(amps, vehicle)


def _which(amps: dict[str, float], vehicle) -> str:
    """An axle's name ('front', 'rear'), 'all wheels' or the wheels that carry the motion."""
    top = max(amps.values()) or 1.0
    big = {w for w, a in amps.items() if a > 0.3 * top}
    for axle, wheels in vehicle.axles.items():
        if big == {w.name for w in wheels}:
            return axle
    if len(big) == len(vehicle.wheels):
        return "all wheels"
    return ", ".join(w for w in amps if w in big)


def _name(mode: Mode, oil: dict, tools: _EnergyTools, shape: dict) -> str:
    e = mode.energy
    if mode.neutral:
        what = _slow_name(tools.lin, shape)
        if abs(mode.eigenvalue) < ZERO:
            return f"neutral: {what}"
        return f"slow: {what}"
    if e["oil"] > 0.5:
        pumps = {n: v for n, v in oil.items() if n.endswith("_pump")}
        if pumps and sum(pumps.values()) > 0.5 * sum(oil.values()):
            system = max(pumps, key=pumps.get).split("_")[1]
            return f"{system} pump line (relief valve)"
        system = max(oil, key=oil.get).split("_")[1]
        return f"oil column of the {system} lines"
    kinetic = {g: e.get(g, 0.0) for g in GROUPS}
    tyre = e["tyre_x"] + e["tyre_y"]
    if not mode.oscillatory and tyre > sum(kinetic.values()):
        if e["tyre_y"] >= e["tyre_x"]:
            planar = sum(kinetic[g] for g in PLANAR)
            if planar > 0.1 * tyre:
                return _planar_name(mode, shape, tools.vehicle)
            return f"lateral tyre lag ({_wheels(shape, tools.vehicle, 1)})"
        return f"longitudinal tyre lag ({_wheels(shape, tools.vehicle, 0)})"
    group = max(kinetic, key=kinetic.get)
    if group in PLANAR:
        return _planar_name(mode, shape, tools.vehicle)
    if group == "spin":
        vehicle = tools.vehicle
        amps = {w.name: abs(shape.get(w.spin_rate, 0.0)) for w in vehicle.wheels}
        which = _which(amps, vehicle)
        axles = vehicle.axles
        if which in axles or which == "all wheels":
            pair = axles[which] if which in axles else vehicle.rear_axle
            a, b = shape.get(pair[0].spin_rate, 0.0), shape.get(pair[-1].spin_rate, 0.0)
            together = abs(a + b) > abs(a - b)
            return f"wheel spin, {which}, {'together' if together else 'against each other'} (tyre carcass)"
        return f"wheel spin, {which} (tyre carcass)"
    if group in ("bounce", "pitch"):
        other = "pitch" if group == "bounce" else "bounce"
        if kinetic[other] > 0.5 * kinetic[group]:
            return "bounce and pitch" if group == "bounce" else "pitch and bounce"
    return {"forward": "surge (forward speed)", "bounce": "bounce", "roll": "roll", "pitch": "pitch",
            "steering": "front steering (hubs on the front cylinders)"}[group]


def _planar_name(mode: Mode, shape: dict, vehicle) -> str:
    base = vehicle.base
    r1 = abs(shape.get(f"{base.yaw}'", shape.get(base.wz, 0.0))) if base else 0.0
    steer = abs(shape.get(vehicle.steering.rate, 0.0)) if vehicle.steering else 0.0
    if mode.oscillatory:
        if not math.isnan(mode.yaw_phase) and mode.yaw_phase > 90.0:
            return "snaking, with the front steering" if steer > 2.0 * r1 else "snaking"
        return "yaw/sideslip oscillation"
    if not math.isnan(mode.articulation_index) and mode.articulation_index > 0.5:
        return "jack-knife"
    return "yaw/sideslip (oversteer mode)"


def least_damped(mode_list: list[Mode], lateral: bool = False) -> Mode | None:
    """The non-neutral mode with the smallest damping ratio (the most unstable
    first); ``lateral``: among the modes of the lateral plane only."""
    live = [m for m in mode_list if not m.neutral and (m.lateral or not lateral)]
    return min(live, key=lambda m: (m.damping_ratio, -m.eigenvalue.real)) if live else None
