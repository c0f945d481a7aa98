"""The kinematic articulated tractor, from a parameter set: the lengths, the
steering limits the cylinders' strokes allow, the steering rates the
hydraulics can give, and the curvature a steering pair (gamma, delta) drives.

Kinematics (no tyre slip), in V2's frame with the rear axle's centre B at the
origin: the articulation J at (b, 0), the front axle's centre F at
J + a (cos gamma, sin gamma), the (bicycle-equivalent) front wheel at
gamma + delta.  The instantaneous centre lies on the rear axle's line, so B
runs on a circle of curvature

    kappa_B = sin(gamma + delta) / (b cos(gamma + delta) + a cos(delta))

(front steering only: tan(delta) / (a + b); articulation only: sin(gamma) /
(a + b cos(gamma))).  ``a``: front axle to articulation, ``b``: articulation
to rear axle [m].  The bicycle front angle is the mean of the two hub angles
(the tie bar's geometry sets the outer one).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["MODES", "Geometry", "curvature", "steering_for"]

MODES = ("both", "front", "articulation")


def curvature(a: float, b: float, gamma, delta):
    """kappa_B [1/m] of the rear axle's centre for articulation ``gamma`` and front angle ``delta`` [rad]."""
    gamma, delta = np.asarray(gamma, dtype=float), np.asarray(delta, dtype=float)
    return np.sin(gamma + delta) / (b * np.cos(gamma + delta) + a * np.cos(delta))


def _rot(p, angle):
    c, s = math.cos(angle), math.sin(angle)
    return np.array([c * p[0] - s * p[1], s * p[0] + c * p[1]])


def _bisect(f, lo, hi, tol=1e-11):
    flo = f(lo)
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        fm = f(mid)
        if (fm > 0) == (flo > 0):
            lo, flo = mid, fm
        else:
            hi = mid
        if hi - lo < tol:
            break
    return 0.5 * (lo + hi)


def _stroke_limit(length, closed: float, stroke: float, sign: float, span: float = 1.4) -> float:
    """The first angle from 0 in the direction ``sign`` [rad] where
    ``length(angle)`` leaves [closed, closed + stroke]."""
    def out(x):
        L = length(x)
        return max(closed - L, L - closed - stroke)
    grid = np.linspace(0.0, sign * span, 141)
    for x0, x1 in zip(grid, grid[1:]):
        if out(x1) > 0:
            return _bisect(out, x0, x1)
    return sign * span


@dataclass(frozen=True)
class Geometry:
    """The articulated tractor seen kinematically.  Lengths [m], angles [rad],
    rates [rad/s]; ``steer_per_wheel`` [rad/rad]: front steering per
    steering-wheel angle (orbitrol circuit; 0 on the simple one),
    ``follow_ratio`` [1]: articulation per front angle of the orbitrol
    circuit's controller (1 on the simple circuit: the driver's split)."""

    a: float
    b: float
    track: float
    wheel_radius: float
    gamma_max: float
    delta_inner_max: float
    delta_outer_max: float
    gamma_rate: float
    delta_rate: float
    mass: float
    steer_per_wheel: float = 0.0
    follow_ratio: float = 1.0
    wheel_rate_max: float = 2 * math.pi
    body_mass: float = 0.0           # [kg] the bodies' masses (``mass`` adds the wheels' spin inertia over r^2)

    @property
    def delta_max(self) -> float:
        """The bicycle front angle at full lock: the mean of inner and outer hub."""
        return 0.5 * (self.delta_inner_max + self.delta_outer_max)

    @property
    def wheelbase(self) -> float:
        return self.a + self.b

    def split(self, mode: str) -> tuple[float, float]:
        """(gamma, delta) per unit of steering in ``mode``, scaled so the larger is 1."""
        if mode == "front":
            return 0.0, 1.0
        if mode == "articulation":
            return 1.0, 0.0
        if mode == "both":
            r = self.follow_ratio
            return (1.0, 1.0 / r) if r >= 1 else (r, 1.0)
        raise ValueError(f"steering mode {mode!r}: allowed {', '.join(MODES)}")

    def lock(self, mode: str) -> tuple[float, float]:
        """(gamma, delta) at full lock to the left in ``mode`` (the first of them to reach its limit)."""
        g, d = self.split(mode)
        scale = min(self.gamma_max / g if g else math.inf, self.delta_max / d if d else math.inf)
        return g * scale, d * scale

    def max_curvature(self, mode: str) -> float:
        """The largest |kappa_B| [1/m] the mode can drive."""
        g, d = self.lock(mode)
        return float(curvature(self.a, self.b, g, d))

    def min_radius(self, mode: str) -> float:
        return 1.0 / self.max_curvature(mode)

    def lock_time(self, mode: str) -> float:
        """[s] from straight ahead to full lock at the hydraulics' full rate (the slower system)."""
        g, d = self.lock(mode)
        return max(g / self.gamma_rate, d / self.delta_rate)

    def steering_for(self, kappa: float, mode: str) -> tuple[float, float]:
        """(gamma, delta) [rad] that drive the rear axle's centre on curvature
        ``kappa`` [1/m] in ``mode`` (saturated at full lock)."""
        g1, d1 = self.lock(mode)
        fractions, kappas = self._table(mode)
        if abs(kappa) >= kappas[-1]:
            return math.copysign(g1, kappa), math.copysign(d1, kappa)
        x = float(np.interp(abs(kappa), kappas, fractions))      # kappa_B rises monotonically with the lock
        def k_of(f):
            return math.sin((g1 + d1) * f) / (self.b * math.cos((g1 + d1) * f) + self.a * math.cos(d1 * f))

        for _ in range(2):                                        # secant polish on the table's guess
            k, h = k_of(x), 1e-6
            x -= (k - abs(kappa)) * h / (k_of(x + h) - k)
        return math.copysign(x * g1, kappa), math.copysign(x * d1, kappa)

    def _table(self, mode: str):
        """(fraction of lock, kappa_B) on a grid from straight ahead to full lock."""
        cache = self.__dict__.setdefault("_tables", {})
        if mode not in cache:
            g1, d1 = self.lock(mode)
            f = np.linspace(0.0, 1.0, 201)
            cache[mode] = (f, curvature(self.a, self.b, f * g1, f * d1))
        return cache[mode]

    @classmethod
    def of(cls, params, model=None) -> Geometry:
        """The geometry of a parameter set (:class:`~dualsteer.runtime.files.ParameterSet`)."""
        g = params.get
        joint, king_l, king_r = g("points.articulation"), g("points.kingpin_FL"), g("points.kingpin_FR")
        rear = g("bodies.VBL.cm")
        a, b = float(king_l[0] - joint[0]), float(joint[0] - rear[0])
        names = ("V1", "V2", "VFL", "VFR", "VBL", "VBR", "VAL", "VAR", "BD", "P1A", "P1B", "P2A", "P2B", "P3A",
                 "P3B", "P4A", "P4B")
        mass = sum(float(g(f"bodies.{n}.mass")) for n in names if _has(params, f"bodies.{n}.mass"))
        radius = float(g("tyre.radius"))
        wheel_inertia = sum(float(g(f"bodies.{n}.inertia")[1]) for n in ("VFL", "VFR", "VBL", "VBR"))
        mass_eff = mass + wheel_inertia / radius**2

        def cylinder(name):
            return (np.asarray(g(f"points.{name}_barrel"))[:2], np.asarray(g(f"points.{name}_rod"))[:2],
                    float(g(f"cylinders.{name}.closed_length")), float(g(f"cylinders.{name}.stroke")),
                    float(g(f"cylinders.{name}.bore")), float(g(f"cylinders.{name}.rod_diameter")))

        def lever(barrel, rod, pivot):
            d = (rod - barrel) / np.linalg.norm(rod - barrel)
            w = pivot - barrel
            return abs(w[0] * d[1] - w[1] * d[0])

        def swept(bore, rod_d):          # cap + annulus: one cylinder of a pair pushes, the other pulls
            return math.pi / 4 * bore**2 + math.pi / 4 * (bore**2 - rod_d**2)

        J = np.asarray(joint)[:2]
        # articulation: V2 turns by -gamma about J relative to V1
        gammas = []
        def central_length(barrel, rod):
            return lambda x: float(np.linalg.norm(J + _rot(rod - J, -x) - barrel))

        for name in ("P1", "P2"):
            B, R, closed, stroke, _, _ = cylinder(name)
            length = central_length(B, R)
            gammas += [_stroke_limit(length, closed, stroke, +1), -_stroke_limit(length, closed, stroke, -1)]
        gamma_max = min(abs(v) for v in gammas)
        Bc, Rc, _, _, bore_c, rd_c = cylinder("P1")
        central_capacity = swept(bore_c, rd_c) * lever(Bc, Rc, J)           # [m^3/rad]
        # front: hubs about the kingpins, tied by the tie bar (four-bar: its length is kept)
        KL, KR = np.asarray(king_l)[:2], np.asarray(king_r)[:2]
        NL, MR = np.asarray(g("points.tiebar_FL"))[:2], np.asarray(g("points.tiebar_FR"))[:2]
        bar = float(np.linalg.norm(NL - MR))

        def right_of(dl):
            n = KL + _rot(NL - KL, dl)
            return _bisect(lambda dr: float(np.linalg.norm(n - (KR + _rot(MR - KR, dr)))) - bar, dl - 0.8, dl + 0.8)

        B4, R4, closed4, stroke4, bore_f, rd_f = cylinder("P4")
        B3, R3, closed3, stroke3, _, _ = cylinder("P3")
        len4 = lambda dl: float(np.linalg.norm(KL + _rot(R4 - KL, dl) - B4))          # noqa: E731
        len3 = lambda dl: float(np.linalg.norm(KR + _rot(R3 - KR, right_of(dl)) - B3))  # noqa: E731
        left = min(_stroke_limit(len4, closed4, stroke4, +1, 1.2), _stroke_limit(len3, closed3, stroke3, +1, 1.2))
        inner, outer = left, right_of(left)
        front_capacity = swept(bore_f, rd_f) * lever(B4, R4, KL)              # [m^3/rad]
        if not _has(params, "circuit.orbitrol.displacement"):
            gamma_rate = float(g("circuit.central.pump_flow")) / central_capacity
            delta_rate = float(g("circuit.front.pump_flow")) / front_capacity
            steer_per_wheel, follow = 0.0, 1.0
            wheel_rate = 2 * math.pi
        else:
            pump = float(g("circuit.pump.displacement")) * float(g("circuit.pump.speed"))
            displacement = float(g("circuit.orbitrol.displacement"))
            steer_per_wheel = displacement / front_capacity
            follow = float(g("circuit.controller.follow_ratio"))
            # the orbitrol meters what the wheel turns; the pump bounds how fast (priority flow first)
            delta_rate = pump / front_capacity
            gamma_rate = pump / central_capacity
            wheel_rate = min(2 * math.pi, pump / displacement)     # a driver's 1 turn/s, or the pump
        return cls(a, b, 2 * float(rear[1]), radius, float(gamma_max), float(inner), float(outer),
                   float(gamma_rate), float(delta_rate),
                   mass_eff, steer_per_wheel, follow, wheel_rate, mass)


def _has(params, key: str) -> bool:
    try:
        params.get(key)
    except KeyError:
        return False
    return True


def steering_for(geometry: Geometry, kappa: float, mode: str) -> tuple[float, float]:
    return geometry.steering_for(kappa, mode)
