"""The ground under the tyres: flat (the plane z = 0, the default) or a height
field z = h(x, y) with numeric parameters.

The height field (structural option ``terrain = "height_field"``) is a plane
of any slope and heading plus :data:`N_BUMPS` smooth bumps:

    h(x, y) = tan(slope) (x cos(heading) + y sin(heading))
              + sum_k height_k (1 - r_k^2 / radius_k^2)^3_+ ,   r_k = |(x, y) - centre_k|

``terrain.slope`` [rad] is the angle of the plane to the horizontal and
``terrain.slope_heading`` [rad] the world direction (yaw, from +x) in which
it rises: a tractor heading along +x sees a side slope rising to its left for
heading = pi/2, an uphill for heading = 0.  Each bump (``terrain.bump<k>.*``)
is a dome (negative height: a hollow) of the given radius, C2 at its rim
(its height, slope and curvature vanish there), so a wheel rolls onto it
without a jump in the Jacobian.  A bump of height 0 is no bump: with slope 0
and every height 0 the height field is the flat ground exactly.

Contact with a height field (:func:`contact`): the wheel plane meets the
ground's tangent plane, evaluated where the wheel touches.  Two passes: the
tangent plane at the point below the wheel centre gives a first contact
point; the tangent plane there gives the contact point, normal and
penetration used.  Exact for a plane; on a bump the contact point is found
to second order in the change of slope under the tyre.  A single contact
point, no tyre enveloping: bumps should be smooth on the scale of the tyre
(radius of curvature of the ground larger than the wheel radius).
"""
from __future__ import annotations

from dataclasses import dataclass

import sympy as sm
import sympy.physics.mechanics as me

from . import smooth

TERRAINS = ("flat", "height_field")
N_BUMPS = 3


@dataclass
class HeightField:
    slope: sm.Symbol
    heading: sm.Symbol
    bumps: list[tuple[sm.Symbol, sm.Matrix, sm.Symbol]]    # (height, centre (x, y), radius)

    def height(self, x, y):
        plane = sm.tan(self.slope) * (x * sm.cos(self.heading) + y * sm.sin(self.heading))
        domes = sum((height * dome(((x - centre[0]) ** 2 + (y - centre[1]) ** 2) / radius ** 2)
                     for height, centre, radius in self.bumps), sm.S.Zero)
        return plane + domes

    def gradient(self, x, y):
        """(dh/dx, dh/dy) at (x, y) (any expressions)."""
        h = self.height(_X, _Y)
        return h.diff(_X).xreplace({_X: x, _Y: y}), h.diff(_Y).xreplace({_X: x, _Y: y})


_X, _Y = sm.symbols("terrain_x terrain_y", real=True)


def dome(s):
    """(1 - s)^3 for s < 1, else 0: a C2 bump profile in s = r^2 / radius^2."""
    return smooth.cube(1 - s)


def height_field(asm) -> HeightField:
    P = asm.params
    slope = P.scalar("terrain.slope", "rad", "slope of the ground plane (0: level)")
    heading = P.scalar("terrain.slope_heading", "rad",
                       "world direction (yaw from +x) in which the ground plane rises")
    bumps = []
    for k in range(1, N_BUMPS + 1):
        key = f"terrain.bump{k}"
        bumps.append((P.scalar(f"{key}.height", "m", f"height of bump {k} above the plane (< 0: a hollow)"),
                      P.vector(f"{key}.centre", "m", f"world x, y of the centre of bump {k}", ("x", "y")),
                      P.scalar(f"{key}.radius", "m", f"radius of bump {k} (where it meets the plane)")))
    return HeightField(slope, heading, bumps)


@dataclass
class Contact:
    """Where and how a wheel touches the ground (vectors in world components)."""

    normal: me.Vector          # ground normal at the contact point (unit, up)
    axle: me.Vector            # the wheel's axle (unit), world components
    loaded_radius: sm.Expr     # distance from the wheel centre to the contact point in the wheel plane
    e_r: me.Vector             # unit vector in the wheel plane towards the ground normal
    penetration: sm.Expr       # radius - loaded radius
    penetration_rate: sm.Expr  # its exact time derivative


def _tangent_plane_contact(ground: HeightField, c, a, x, y):
    """Contact of the wheel plane (centre c, axle a: world components) with the
    tangent plane of the ground at (x, y): normal, e_r (components) and loaded radius."""
    gx, gy = ground.gradient(x, y)
    norm = sm.sqrt(1 + gx ** 2 + gy ** 2)
    n = [-gx / norm, -gy / norm, 1 / norm]
    surface = [x, y, ground.height(x, y)]
    a_n = sum(ai * ni for ai, ni in zip(a, n))
    rho = sm.sqrt(1 - a_n ** 2)
    e_r = [(ni - a_n * ai) / rho for ni, ai in zip(n, a)]
    loaded = sum((ci - si) * ni for ci, si, ni in zip(c, surface, n)) / rho
    return n, e_r, loaded


def contact(asm, ground: HeightField, name: str, centre: me.Point, axle: me.Vector, carrier_frame,
            radius) -> Contact:
    """The contact of wheel ``name`` (centre point, axle unit vector fixed in
    ``carrier_frame``) with the height field (two passes, see the module
    docstring).  The wheel centre, the axle and their rates are named
    definitions in world components, so that the contact is built and
    differentiated in plain symbols: the penetration rate is the chain rule
    through them and through the first contact point."""
    N = asm.N
    d = asm.define
    axes = (N.x, N.y, N.z)
    position, velocity = asm.position(centre), centre.vel(N)
    axle_rate = carrier_frame.ang_vel_in(N).cross(axle)
    c = [d(f"{name}_centre_{k}", position.dot(e)) for k, e in zip("xyz", axes)]
    c_rate = [d(f"{name}_centre_rate_{k}", velocity.dot(e)) for k, e in zip("xyz", axes)]
    a = [d(f"{name}_axle_{k}", axle.dot(e)) for k, e in zip("xyz", axes)]
    a_rate = [d(f"{name}_axle_rate_{k}", axle_rate.dot(e)) for k, e in zip("xyz", axes)]

    def rate(expr, extra=()):
        """Time derivative of ``expr`` through the centre, the axle and ``extra`` (symbol, rate) pairs."""
        pairs = list(zip(c, c_rate)) + list(zip(a, a_rate)) + list(extra)
        return sum((expr.diff(s) * r for s, r in pairs), sm.S.Zero)

    _, e_r0, loaded0 = _tangent_plane_contact(ground, c, a, c[0], c[1])
    first = [ci - loaded0 * ei for ci, ei in zip(c, e_r0)]
    x1 = d(f"{name}_contact_guess_x", first[0])
    y1 = d(f"{name}_contact_guess_y", first[1])
    x1_rate = d(f"{name}_contact_guess_x_rate", rate(first[0]))
    y1_rate = d(f"{name}_contact_guess_y_rate", rate(first[1]))
    n, e_r, loaded_expr = _tangent_plane_contact(ground, c, a, x1, y1)
    n = [d(f"{name}_normal_{k}", v) for k, v in zip("xyz", n)]
    e_r = [d(f"{name}_e_r_{k}", v) for k, v in zip("xyz", e_r)]
    loaded = d(f"{name}_loaded_radius", loaded_expr)
    pen = radius - loaded
    pen_rate = -rate(loaded_expr, ((x1, x1_rate), (y1, y1_rate)))

    def vector(components):
        return sum((v * e for v, e in zip(components, axes)), me.Vector(0))

    return Contact(vector(n), vector(a), loaded, vector(e_r), pen, pen_rate)
