"""The vertical tyre contact's onset smoothing (derive/tyres.py
``contact_smoothing_width``) leaves the statics alone for any radial stiffness:
the static wheel loads of the tractor standing articulated against the closed
form of a rigid body on four equal springs (tests/four_springs.py)."""
import math

import four_springs
import pytest
from dualsteer.studies.tipover import _checked_parameters, _Statics

import dualsteer as ds

GAMMA = math.radians(30.0)


def static_loads(params, gamma):
    statics = _Statics(params, gamma, 2e6)
    return statics.solve(0.0, statics.level).loads


@pytest.fixture(scope="module")
def standing():
    return _checked_parameters(ds.load_parameters("vega85"))      # tractor_terrain, level plane


@pytest.mark.parametrize("stiffness", [1e7, 1e8, 1e9])
def test_static_loads_of_stiff_tyres_are_the_four_spring_loads(standing, stiffness):
    """Within 0.05 % for 1e7 to 1e9 N/m (the deflection too small to tilt the
    body); before issue 24's fix 2.75 % off at 3e7 N/m."""
    params = standing.replace({"tyre.vertical_stiffness": stiffness})
    loads = static_loads(params, GAMMA)
    closed = four_springs.loads(params, GAMMA)
    for wheel, load in loads.items():
        assert abs(load / closed[wheel] - 1) < 5e-4, (stiffness, wheel, load, closed[wheel])


@pytest.mark.parametrize("stiffness", [1e5, 1e6, 3e7, 1e9])
def test_the_onset_smoothing_does_not_move_the_static_loads(standing, stiffness):
    """From soft to rigid (1e5 to 1e9 N/m) the bundled smoothing gives the loads
    of a contact smoothed 100 times less (1e-9 relative): every wheel stands
    where the contact law is exactly k pen + c pen_rate."""
    params = standing.replace({"tyre.vertical_stiffness": stiffness})
    finer = params.replace({"tyre.contact_force_width": params.get("tyre.contact_force_width") / 100,
                            "tyre.contact_width": params.get("tyre.contact_width") / 100})
    loads, reference = static_loads(params, GAMMA), static_loads(finer, GAMMA)
    for wheel, load in loads.items():
        assert abs(load / reference[wheel] - 1) < 1e-9, (stiffness, wheel, load, reference[wheel])
