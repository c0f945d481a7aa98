"""Steady motions of the tractor from the generated model: straight running at
a speed and steady turning at a speed and articulation (or on a circle), as
relative equilibria of the DAE F(t, y, y', p, u) = 0.

In a steady motion every state is constant except the cyclic coordinates
(:func:`cyclic`): the world position and heading of the vehicle's base body
(V1) and the wheels' spin angles, which the residual does not depend on (flat
ground, round wheels).  Their rates are unknowns (the yaw rate, the spin
rates); the kinematic rows of the base's world position only give the world
velocity and are left out.  Held: the forward speed of the base's reference
point (the ground point under the middle of the tractor's front axle,
``V1_vx``), the articulation angle (``gamma``; or the radius of the front
axle's circle) and the steer angle (``delta_FL``).  Trim inputs: the drive
torque (one total, split over the driven wheels).  Which states these are the
model's vehicle says (``model.vehicle``).

The steering systems hold their angles with closed valves: each line keeps the
oil it traps, so the line equations alone leave the pressures open (closed
valve, no flow: 0 = 0); they are fixed by the mean pressure of the two lines
of each system (``preload``, the oil trapped when the valve closed; default
:data:`DEFAULT_PRELOAD`).  With internal leakage in the cylinders a closed
valve cannot hold a moment (the oil leaks across the pistons until the line
pressures are equal), so in a turn a leaking system is held by its valve
instead: the valve signal is a trim input that feeds the leakage ("the driver
holds the steering wheel"), and the line pressures follow from the flows.

Everything is solved together by damped Gauss-Newton (:mod:`.newton`) in
variables scaled by the states' tolerances, starting from the settled static
state (or from a given nearby steady state: continuation along a sweep).  A
request that has no steady motion raises :class:`SteadyStateError` (one line:
what was asked, why there is none).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np
from dualsteer.runtime.errors import InputError
from dualsteer.runtime.files import Initial, ParameterSet
from dualsteer.runtime.model import Model
from dualsteer.runtime.solvers import InitialConditionError, consistent, initial_guess
from dualsteer.runtime.solvers import backend as make_backend

from ..equilibrium import DEFAULT_PRELOAD, NotConverged, gauss_newton, resolve_parameters, steering_systems
from ..equilibrium import as_parameters as _as_parameters
from ..option_range import option_range

DRIVES = ("front", "rear", "all")    # the driven wheels of the first axle, of the last, all of them
TORQUE_SCALE = 100.0          # [N m] scaling of the trim torque
VALVE_SCALE = 0.01            # [1] scaling of a trim valve signal
FD_STEP = 1e-6                # relative step of the finite differences in the trim inputs
WHEEL_LIFT = 0.0              # [N] a wheel with a vertical load at or below this has lifted
CONTINUATION_START = 1.0      # [m/s] a turn not found directly is approached from this speed
CONTINUATION_STEPS = 12


class SteadyStateError(InputError):
    """No steady motion for the request (one line: what was asked and why not)."""


def cyclic(model: Model) -> tuple[str, ...]:
    """Coordinates the residual does not depend on (in a steady motion they move at
    constant rates): the base's world position and heading, the wheels' spin angles."""
    v = model.vehicle
    return (v.base.x, v.base.y, v.base.yaw, *(w.spin for w in v.wheels)) if v.base else ()


def world_position(model: Model) -> tuple[str, ...]:
    """Cyclic coordinates whose kinematic rows are left out: they only give the world
    velocity (and depend on the heading, itself cyclic)."""
    base = model.vehicle.base
    return (base.x, base.y) if base else ()


def drive_inputs(model: Model, drive: str) -> tuple[str, ...]:
    """The torque inputs of the driven wheels of ``drive`` (one of :data:`DRIVES`)."""
    v = model.vehicle
    wheels = {"front": v.front_axle, "rear": v.rear_axle, "all": v.wheels}[drive]
    return tuple(w.torque for w in wheels if w.driven)


def _held_angles(model: Model) -> tuple[str | None, str | None]:
    """The articulation angle and the steer angle a steady motion holds (None: the model has none)."""
    v = model.vehicle
    return (v.articulation.angle if v.articulation else None, v.steering.angle if v.steering else None)


@dataclass
class SteadyState:
    """A steady motion: the full state y, its derivative yp and the inputs u."""

    model: Model
    params: ParameterSet
    backend: object
    y: np.ndarray
    yp: np.ndarray
    u: np.ndarray
    speed: float            # [m/s] forward speed of the base's reference point (front axle centre)
    gamma: float            # [rad] articulation angle
    delta: float            # [rad] steer angle (the steering's first angle, delta_FL)
    yaw_rate: float         # [rad/s] of the base body
    torque: float           # [N m] total drive torque (trim)
    drive: tuple[str, ...]
    hold: dict[str, str]    # steering system -> "trapped" (closed valve) or "valve" (trim signal)
    preload: float          # [Pa]
    iterations: int
    residual: float         # largest scaled residual at the solution
    valves: dict[str, float] = field(default_factory=dict)   # trim valve signals [1]
    turning: bool = False

    @property
    def kind(self) -> str:
        if self.model.vehicle.base is None:
            return "static equilibrium"
        return "steady turn" if self.turning else "straight running"

    @property
    def radius(self) -> float:
        """[m] radius of the path of the base's reference point (inf when straight)."""
        if not self.turning or abs(self.yaw_rate) < 1e-12:
            return math.inf
        i, base = self.model.state_index, self.model.vehicle.base
        return float(np.hypot(self.y[i[base.vx]], self.y[i[base.vy]]) / abs(self.yaw_rate))

    @property
    def p(self) -> np.ndarray:
        return self.params.vector()

    def outputs(self) -> dict[str, float]:
        """The model's output channels at the steady state (name -> value)."""
        values = self.backend.outputs(0.0, self.y, self.yp, self.p, self.u)
        return dict(zip(self.model.output_names, (float(v) for v in values)))

    def state(self, name: str) -> float:
        return float(self.y[self.model.state_index[name]])

    def describe(self) -> str:
        """One line: speed, radius, angles, trim."""
        r = "straight" if math.isinf(self.radius) else f"radius {self.radius:.2f} m"
        gamma, delta = _held_angles(self.model)
        return (f"{self.kind} at {self.speed:.2f} m/s ({r}), {gamma or 'articulation'} "
                f"{math.degrees(self.gamma):.2f} deg, {delta or 'steer'} {math.degrees(self.delta):.2f} deg, "
                f"drive torque {self.torque:.1f} N m")


def leaks(params: ParameterSet) -> bool:
    """Whether any cylinder has internal (cross-piston) leakage."""
    keys = [k for k in params.model.parameter_keys if k.startswith("cylinders.") and k.endswith(".leakage")]
    return any(params.get(k) > 0 for k in keys)


def steady_state(params=None, speed: float = 0.0, gamma: float = 0.0, delta: float = 0.0,
                 radius: float | None = None, *, model: str | None = None, backend="numba",
                 drive: str | tuple[str, ...] = "front", preload: float | None = None,
                 hold: str = "auto", guess: SteadyState | None = None) -> SteadyState:
    """The steady motion at ``speed`` [m/s] with the articulation at ``gamma``
    [rad] (or on a circle of ``radius`` [m] for the front axle centre, gamma
    then solved) and the front steer at ``delta`` [rad].

    ``params``: a ParameterSet, a parameter file or bundled set, or a scenario
    (its parameters; its initial pressure, if set, as ``preload``).
    ``drive``: the driven wheels, ``"front"`` (default), ``"rear"``, ``"all"`` or
    a tuple of torque inputs; the trim torque is split equally over them.
    ``hold``: ``"trapped"`` (closed valves, preload), ``"valve"`` (trim valve
    signals), ``"auto"`` (trapped unless the cylinders leak and the motion is a
    turn).  ``guess``: a nearby steady state to start from (continuation).
    Raises :class:`SteadyStateError` when there is none."""
    params, scenario = _as_parameters(params, model)
    model = params.model
    be = make_backend(model, backend) if isinstance(backend, str) else backend
    where = f"steady state of model {model.name}"
    for name, value in (("speed", speed), ("gamma", gamma), ("delta", delta)):
        if not isinstance(value, (int, float)) or not math.isfinite(value):
            raise SteadyStateError(f"{where}: {name} must be a finite number, got {value!r}")
    if radius is not None and not (isinstance(radius, (int, float)) and math.isfinite(radius) and radius > 0):
        raise SteadyStateError(f"{where}: radius must be a finite number > 0 [m], got {radius!r}")
    moving = model.vehicle.base is not None
    if not moving and (speed != 0.0 or radius is not None):
        raise SteadyStateError(f"{where}: a model without a moving vehicle has only a static equilibrium "
                               f"(speed 0, no radius), got speed {speed!r}, radius {radius!r}")
    if radius is not None and speed == 0.0:
        raise SteadyStateError(f"{where}: a circle needs a speed > 0, got speed 0")
    if isinstance(drive, str):
        driven = drive_inputs(model, drive) if drive in DRIVES else ()
    else:
        driven = tuple(drive)
    bad = [d for d in driven if d not in model.input_names] if moving else []
    if isinstance(drive, str) and drive not in DRIVES or bad:
        raise SteadyStateError(f"{where}: drive must be one of {', '.join(DRIVES)} or torque inputs of the "
                               f"model, got {drive!r}")
    if preload is None:
        preload = scenario.initial.pressure if scenario and scenario.initial.pressure is not None \
            else DEFAULT_PRELOAD
    if hold not in ("auto", "trapped", "valve"):
        raise SteadyStateError(f"{where}: hold must be auto, trapped or valve, got {hold!r}")
    turning = moving and (radius is not None or gamma != 0.0 or delta != 0.0)
    if hold == "auto":
        hold = "valve" if turning and leaks(params) else "trapped"
    if hold == "valve" and not turning:
        hold = "trapped"        # nothing to hold: the valves stay closed

    def make(v):
        return _Problem(model, be, params, float(v), float(gamma), float(delta), radius,
                        driven if moving else (), float(preload), hold)

    problem = make(speed)
    try:
        if guess is not None and guess.model.name == model.name:
            y0, yp0, u0 = guess.y.copy(), guess.yp.copy(), guess.u.copy()
            problem.set_held(y0)
            if guess.hold != {s: hold for s in problem.systems} and problem.valve_inputs:
                problem._valve_signs(y0, yp0, u0)
        else:
            y0, yp0, u0 = problem.initial_guess()
        z = problem.solve(y0, yp0, u0)
    except NotConverged as exc:
        if not turning or speed <= CONTINUATION_START:
            raise SteadyStateError(problem.why_not(exc)) from None
        z, problem = _by_continuation(make, speed, exc)
    return problem.result(z)


def _by_continuation(make, speed: float, first_failure: NotConverged):
    """A steady turn reached by raising the speed from CONTINUATION_START in
    steps (each solved from the last); the error says up to which speed the
    turn exists."""
    reached, state = None, None
    for v in np.linspace(CONTINUATION_START, speed, CONTINUATION_STEPS):
        problem = make(v)
        try:
            if state is None:
                y0, yp0, u0 = problem.initial_guess()
            else:
                y0, yp0, u0 = state
                problem.set_held(y0)
            z = problem.solve(y0, yp0, u0)
        except NotConverged as exc:
            if reached is None:
                raise SteadyStateError(problem.why_not(exc)) from None
            raise SteadyStateError(f"{make(speed)._request()}: none found (it exists up to {reached:.2f} m/s; "
                                   f"at {v:.2f} m/s {problem.reason(exc)})") from None
        state = problem.unpack(z)
        reached = float(v)
    return z, problem


@dataclass
class _Problem:
    model: Model
    backend: object
    params: ParameterSet
    speed: float
    gamma: float
    delta: float
    radius: float | None
    drive: tuple[str, ...]
    preload: float
    hold: str

    def __post_init__(self):
        m = self.model
        idx = m.state_index
        self.p = self.params.vector()
        self.n = m.n
        self.base = m.vehicle.base
        self.moving = self.base is not None
        self.angle, self.steer = _held_angles(m)
        self.cyclic = [idx[c] for c in cyclic(m)]
        held = []
        if self.moving:
            held.append(idx[self.base.vx])
            if self.radius is None and self.angle:
                held.append(idx[self.angle])
            if self.steer:
                held.append(idx[self.steer])
        self.held = held
        self.free = np.array([i for i in range(self.n) if i not in self.cyclic and i not in held], dtype=int)
        J1 = self._jacobians(*self._plain_guess())[1]
        world = world_position(m)
        self.world_rows = [int(np.argmax(np.abs(J1[:, idx[c]]))) for c in world]
        self.rows = np.array([r for r in range(self.n) if r not in self.world_rows], dtype=int)
        self.rates = np.array([i for i in self.cyclic if m.state_names[i] not in world], dtype=int)
        self.systems = steering_systems(m)
        self.trapped = self.systems if self.hold == "trapped" else []
        self.valve_inputs = [m.input_names.index(f"valve_{s}") for s in self.systems] \
            if self.hold == "valve" else []
        self.drive_idx = [m.input_names.index(d) for d in self.drive]
        self.scale_y = np.array([s["atol"] for s in m.manifest["states"]], dtype=float) * 100.0

    # --- layout of the unknowns z = [y_free, yp_rates, torque, valves] -----------------------
    def _plain_guess(self):
        y = np.zeros(self.n)
        return y, np.zeros(self.n), np.zeros(len(self.model.input_names))

    def set_held(self, y):
        idx = self.model.state_index
        if self.moving:
            y[idx[self.base.vx]] = self.speed
            if self.radius is None and self.angle:
                y[idx[self.angle]] = self.gamma
            if self.steer:
                y[idx[self.steer]] = self.delta

    def initial_guess(self):
        """The settled static state with the wheels rolling at the speed and the
        held angles (the solver layer's initial guess and consistent state)."""
        m = self.model
        states = {}
        if self.moving:
            if self.angle:
                states[self.angle] = self.gamma if self.radius is None else 0.0
            if self.steer:
                states[self.steer] = self.delta
        init = Initial(speed=self.speed, pressure=self.preload, states=states)
        y = initial_guess(m, self.params, init)
        u = np.zeros(len(m.input_names))
        try:
            st = consistent(m, self.backend, self.p, u, 0.0, y, settle=True)
        except InitialConditionError as exc:
            raise SteadyStateError(f"steady state of model {m.name}: no static equilibrium to start from "
                                   f"({exc})") from None
        y = st.y.copy()
        self.set_held(y)
        # a closed valve sends the pump flow over the relief valve (start there: below
        # its setting the relief is shut and the pump row has no slope)
        keys = self.params.model.parameter_keys
        for s in steering_systems(m):
            key = f"circuit.{s}"
            if f"p_{s}_pump" in m.state_index and f"{key}.relief_pressure" in keys:
                gain = self.params.get(f"{key}.relief_gain")
                y[m.state_index[f"p_{s}_pump"]] = self.params.get(f"{key}.relief_pressure") + \
                    (self.params.get(f"{key}.pump_flow") / gain if gain > 0 else 0.0)
        yp = np.zeros(self.n)
        if self.moving and self.radius is not None:
            yp[m.state_index[self.base.yaw]] = self.speed / self.radius
        for w in m.vehicle.wheels:              # the spin angles turn at the spin rates
            yp[m.state_index[w.spin]] = y[m.state_index[w.spin_rate]]
        if self.valve_inputs:
            self._valve_signs(y, yp, u)
        return y, yp, u

    def _valve_signs(self, y, yp, u):
        """Start a valve-held system's trim signal on the side that feeds the line
        the trapped (leak-free) solution loads."""
        leak_keys = [k for k in self.model.parameter_keys if k.endswith(".leakage")]
        tight = self.params.replace({k: 0.0 for k in leak_keys})
        trial = replace(self, params=tight, hold="trapped")
        z = trial.solve(y, yp, u)
        ys, yps, us = trial.unpack(z)
        y[:], yp[:] = ys, yps
        idx = self.model.state_index
        for s, k in zip(self.systems, self.valve_inputs):
            u[k] = VALVE_SCALE * np.sign(ys[idx[f"p_{s}_A"]] - ys[idx[f"p_{s}_B"]] or 1.0)
        u[self.drive_idx] = us[self.drive_idx]

    def pack(self, y, yp, u) -> np.ndarray:
        torque = float(np.sum(u[self.drive_idx])) if self.drive_idx else 0.0
        parts = [y[self.free] / self.scale_y[self.free], yp[self.rates] / self.scale_y[self.rates]]
        if self.drive_idx:
            parts.append([torque / TORQUE_SCALE])
        parts.append(u[self.valve_inputs] / VALVE_SCALE if self.valve_inputs else [])
        self._base = (y.copy(), yp.copy(), u.copy())
        return np.concatenate([np.asarray(v, dtype=float) for v in parts])

    def unpack(self, z):
        y, yp, u = (a.copy() for a in self._base)
        nf, nr = len(self.free), len(self.rates)
        y[self.free] = z[:nf] * self.scale_y[self.free]
        yp[self.rates] = z[nf:nf + nr] * self.scale_y[self.rates]
        k = nf + nr
        if self.drive_idx:
            u[self.drive_idx] = z[k] * TORQUE_SCALE / len(self.drive_idx)
            k += 1
        if self.valve_inputs:
            u[self.valve_inputs] = z[k:k + len(self.valve_inputs)] * VALVE_SCALE
        return y, yp, u

    # --- equations -----------------------------------------------------------------------------
    def _extra(self, y, yp):
        """Trapped-oil conditions and the circle condition."""
        idx = self.model.state_index
        out = [((y[idx[f"p_{s}_A"]] + y[idx[f"p_{s}_B"]]) / 2 - self.preload) / 1e5 for s in self.trapped]
        if self.radius is not None:
            v = np.hypot(y[idx[self.base.vx]], y[idx[self.base.vy]])
            out.append((yp[idx[self.base.yaw]] * self.radius - v) / max(self.speed, 1e-3))
        return np.array(out)

    def raw(self, z):
        y, yp, u = self.unpack(z)
        r = self.backend.residual(0.0, y, yp, self.p, u)[self.rows]
        return np.concatenate([r, self._extra(y, yp)])


    def _jacobians(self, y, yp, u):
        J0 = self.backend.iteration_matrix(0.0, y, yp, self.p, u, 0.0).copy()
        J1 = self.backend.iteration_matrix(0.0, y, yp, self.p, u, 1.0) - J0
        return J0, J1

    def raw_jac(self, z):
        y, yp, u = self.unpack(z)
        J0, J1 = self._jacobians(y, yp, u)
        cols = [J0[np.ix_(self.rows, self.free)] * self.scale_y[self.free],
                J1[np.ix_(self.rows, self.rates)] * self.scale_y[self.rates]]
        r0 = self.backend.residual(0.0, y, yp, self.p, u)[self.rows]
        for k, scale in self._input_columns():
            uu = u.copy()
            h = FD_STEP * max(1.0, abs(u[k[0]]))
            uu[k] += h / len(k)
            cols.append(((self.backend.residual(0.0, y, yp, self.p, uu)[self.rows] - r0) / h * scale)[:, None])
        top = np.hstack(cols)
        # the extra rows, by central differences (cheap: no model evaluation)
        e0 = self._extra(y, yp)
        bottom = np.zeros((len(e0), len(z)))
        for j in range(len(z)):
            h = 1e-7 * max(1.0, abs(z[j]))
            zp, zm = z.copy(), z.copy()
            zp[j] += h
            zm[j] -= h
            yy, yyp, _ = self.unpack(zp)
            ym, ypm, _ = self.unpack(zm)
            bottom[:, j] = (self._extra(yy, yyp) - self._extra(ym, ypm)) / (2 * h)
        return np.vstack([top, bottom])

    def _input_columns(self):
        """(input indices moved together, scale of the unknown) for each trim input."""
        cols = []
        if self.drive_idx:
            cols.append((self.drive_idx, TORQUE_SCALE))
        for k in self.valve_inputs:
            cols.append(([k], VALVE_SCALE))
        return cols

    def solve(self, y, yp, u) -> np.ndarray:
        z0 = self.pack(y, yp, u)
        sol = gauss_newton(self.raw, self.raw_jac, z0)
        self.iterations = sol.iterations
        self.final = sol
        return sol.z

    # --- answers -------------------------------------------------------------------------------
    def result(self, z) -> SteadyState:
        y, yp, u = self.unpack(z)
        idx = self.model.state_index
        # world velocity of the cyclic position from its (left out) kinematic rows
        if self.moving:
            J1 = self._jacobians(y, yp, u)[1]
            r = self.backend.residual(0.0, y, yp, self.p, u)
            for c, row in zip(world_position(self.model), self.world_rows):
                yp[idx[c]] -= r[row] / J1[row, idx[c]]
        res = float(np.max(np.abs(self.final.residual)))
        state = SteadyState(
            self.model, self.params, self.backend, y, yp, u, self.speed,
            float(y[idx[self.angle]]) if self.angle else 0.0,
            float(y[idx[self.steer]]) if self.steer else 0.0,
            float(yp[idx[self.base.yaw]]) if self.moving else 0.0,
            float(np.sum(u[self.drive_idx])) if self.drive_idx else 0.0, self.drive,
            {s: self.hold for s in self.systems}, self.preload, self.iterations, res,
            {s: float(u[k]) for s, k in zip(self.systems, self.valve_inputs)},
            self.moving and (self.radius is not None or self.gamma != 0.0 or self.delta != 0.0))
        self._check_contact(state)
        return state

    def _check_contact(self, state: SteadyState):
        out = state.outputs()
        lifted = [w.name for w in self.model.vehicle.wheels if out.get(w.channel("Fz"), math.inf) <= WHEEL_LIFT]
        if lifted:
            raise SteadyStateError(f"{self._request()}: no steady motion on four wheels: wheel(s) "
                                   f"{', '.join(lifted)} lift off (the tractor tips)")

    def _request(self) -> str:
        if not self.moving:
            return f"static equilibrium of model {self.model.name}"
        what = f"on a circle of {self.radius:g} m" if self.radius is not None else \
            f"at {self.angle or 'articulation'} {math.degrees(self.gamma):g} deg"
        return (f"steady {'turn' if self.radius or self.gamma or self.delta else 'straight running'} of "
                f"model {self.model.name} at {self.speed:g} m/s {what}, {self.steer or 'steer'} "
                f"{math.degrees(self.delta):g} deg")

    def reason(self, exc: NotConverged) -> str:
        """Why there is no solution, in words (what the residual minimum shows)."""
        y, yp, u = self.unpack(exc.z)
        o = dict(zip(self.model.output_names, self.backend.outputs(0.0, y, yp, self.p, u)))
        hints = []
        wheels = self.model.vehicle.wheels
        alphas = [abs(o[w.channel("alpha")]) for w in wheels if w.channel("alpha") in o]
        if alphas and max(alphas) > math.radians(8):
            hints.append(f"slip angles up to {math.degrees(max(alphas)):.1f} deg: the tyres cannot supply the "
                         "lateral force")
        fz = [o[w.channel("Fz")] for w in wheels if w.channel("Fz") in o]
        if fz and min(fz) <= WHEEL_LIFT:
            hints.append("a wheel lifts off (the tractor tips)")
        if not hints and self.hold == "trapped" and leaks(self.params) and self.moving:
            hints.append("the cylinders leak, so closed valves cannot hold a moment (use hold='valve')")
        if not hints:
            r = np.abs(exc.residual)
            worst = ", ".join(self._row_name(k) for k in np.argsort(r)[::-1][:2])
            hints.append(f"the equations cannot all be met (largest residuals: {worst})")
        return "; ".join(hints)

    def why_not(self, exc: NotConverged) -> str:
        """One line: the request and why there is no solution."""
        return f"{self._request()}: none found ({self.reason(exc)})"

    def _row_name(self, k: int) -> str:
        if k >= len(self.rows):
            extras = [f"preload of {s}" for s in self.trapped] + (["circle"] if self.radius is not None else [])
            return extras[k - len(self.rows)]
        row = self.rows[k]
        kind = self.model.row_kinds[row]
        if kind == "dynamic":
            return f"dynamics of {self.model.manifest['speed_order'][row - self.model.rows('dynamic')[0]]}"
        if kind == "state":
            return f"equation of {self.model.state_names[row]}"
        return f"{kind} row {row}"


def speeds_grid(text: str) -> np.ndarray:
    """``SPEED`` or ``start:stop:step`` (inclusive of stop when on the grid) -> speeds [m/s]."""
    grid = option_range("--speeds", text, "m/s", 2000, "0.5:10:0.25")
    if np.any(grid <= 0):
        raise InputError(f"--speeds: speeds must be > 0 m/s, got {text!r}")
    return grid


__all__ = ["SteadyState", "SteadyStateError", "steady_state", "resolve_parameters", "speeds_grid",
           "cyclic", "DEFAULT_PRELOAD"]
