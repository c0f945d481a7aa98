"""Closed forms of a rigid tractor on four equal point supports at its wheels'
contact points (test helper, independent of the model): the articulation locked
at ``gamma`` (the rear frame V2 turned about the articulation pin by -gamma
about z of V1), the design configuration (tyres undeflected), on a plane rising
to the left of V1 at ``slope``.

Equal springs under a rigid body deflect linearly in the support's (x, y), so
the loads are N_i = a + b x_i + c y_i; a, b, c from the three balances normal
to the plane and about the in-plane axes (lateral tyre forces act in the plane
and have no moment about its axes): sum N = W cos(slope), sum N x = W cos(slope)
x_c, sum N y = W (cos(slope) y_c - sin(slope) h_c)."""
import math

import numpy as np

REAR = {"V2", "VBL", "VBR", "P1B", "P2B"}        # bodies that turn with the rear frame V2


def placer(params, gamma):
    """Position [m] of a body's mass centre with the articulation at ``gamma`` [rad]."""
    pivot = np.array(params.get("points.articulation"))
    c, s = math.cos(gamma), math.sin(gamma)
    turn = np.array([[c, s, 0.0], [-s, c, 0.0], [0.0, 0.0, 1.0]])

    def place(b):
        p = np.array(params.get(f"bodies.{b}.cm"), dtype=float)
        return pivot + turn @ (p - pivot) if b in REAR else p
    return place


def mass_centre(params, gamma):
    """(total mass [kg], mass centre [m]) at articulation ``gamma``."""
    place = placer(params, gamma)
    bodies = sorted({k.split(".")[1] for k in params.model.parameter_keys
                     if k.startswith("bodies.") and k.endswith(".mass")})
    mass = np.array([params.get(f"bodies.{b}.mass") for b in bodies])
    return mass.sum(), sum(m * place(b) for m, b in zip(mass, bodies)) / mass.sum()


def loads(params, gamma, slope=0.0) -> dict[str, float]:
    """Wheel loads [N] normal to the plane."""
    place = placer(params, gamma)
    mass, centre = mass_centre(params, gamma)
    weight = mass * params.get("gravity")
    wheels = {w.name: w.body for w in params.model.vehicle.wheels}
    A = np.column_stack([np.ones(len(wheels)), np.array([place(b)[:2] for b in wheels.values()])])
    rhs = weight * np.array([math.cos(slope), math.cos(slope) * centre[0],
                             math.cos(slope) * centre[1] - math.sin(slope) * centre[2]])
    return dict(zip(wheels, (A @ np.linalg.solve(A.T @ A, rhs)).tolist()))


def lift_slope(params, gamma, wheel) -> float:
    """Slope [deg] at which ``wheel``'s load reaches zero on four supports:
    N = A cos(slope) + B sin(slope), A and B the loads at 0 and 90 deg."""
    a, b = loads(params, gamma, 0.0)[wheel], loads(params, gamma, math.pi / 2)[wheel]
    return math.degrees(math.atan2(a, -b))
