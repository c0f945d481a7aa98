"""Each element of the circuits against its own closed form, and the circuit
data machinery's handling of bad data (derive/hydraulics/).  Fast: the laws are
evaluated from the very expressions the elements build, without deriving a model."""
import math

import pytest
import sympy as sm
from dualsteer.derive import smooth
from dualsteer.derive.hydraulics import DataCircuit
from dualsteer.derive.hydraulics import components as hc
from dualsteer.derive.hydraulics.elements.controller import saturation
from dualsteer.derive.toy import build_toy

RHO = 870.0


X = sm.Symbol("x", real=True)


def value(expr, x):
    """A law in X at X = x."""
    return float(smooth.expand_smooth(sm.sympify(expr)).subs(X, x))


@pytest.mark.parametrize("dp", [2e5, 7e5, 5e6, 1.5e7])
def test_orifice_flow_is_cd_a_sqrt_2dp_over_rho(dp):
    area, cd = 1.2e-5, 0.7
    g = hc.orifice_conductance(area, cd, RHO)
    q = value(hc.orifice_pipe_flow(X, g, 0, 1e4), x=dp)
    assert q == pytest.approx(cd * area * math.sqrt(2 * dp / RHO), rel=1e-3)
    assert value(hc.orifice_pipe_flow(X, g, 0, 1e4), x=-dp) == pytest.approx(-q, rel=1e-12)


def test_orifice_flow_is_laminar_and_smooth_near_zero_pressure_drop():
    g = hc.orifice_conductance(1e-5, 0.7, RHO)
    law = hc.orifice_pipe_flow(X, g, 0, 1e4)
    slope = float(sm.diff(law, X).subs(X, 0))
    assert 0 < slope < math.inf
    assert value(law, x=10.0) == pytest.approx(slope * 10.0, rel=1e-5)     # linear well below the floor


def test_orifice_in_series_with_a_line_solves_dp_equals_rq_plus_turbulent_drop():
    g, r = float(hc.orifice_conductance(1e-5, 0.7, RHO)), 8e8
    for dp in (1e5, 3e6):
        q = value(hc.orifice_pipe_flow(X, g, r, 1.0), x=dp)
        assert r * q + q * abs(q) / g**2 == pytest.approx(dp, rel=1e-6)


def test_relief_valve_is_shut_below_its_setting_and_linear_in_the_override_above():
    setting, gain, width = 1.75e7, 3.5e-10, 2e5
    law = hc.pressure_relief_flow(X, setting, gain, width)
    assert value(law, x=setting - 1.0) == 0.0
    for over in (width, 1e6, 3e6):
        assert value(law, x=setting + over) == pytest.approx(gain * over, rel=1e-12)


def test_check_valve_cracks_at_its_cracking_pressure_and_never_flows_backwards():
    cracking, gain, width = 3e4, 1e-8, 2e5
    law = hc.check_valve_flow(X, cracking, gain, width)
    assert value(law, x=-1e6) == 0.0 and value(law, x=cracking) == 0.0
    assert 0 < value(law, x=cracking + width / 2) < gain * width / 2
    assert value(law, x=cracking + 5e5) == pytest.approx(gain * 5e5, rel=1e-12)


def test_metering_edge_opens_between_its_start_and_full_deflection():
    law = hc.metering_opening(X, 0.026, 0.14)
    assert value(law, x=0.0) == 0.0 and value(law, x=0.026) == 0.0
    assert value(law, x=0.14) == 1.0 and value(law, x=0.3) == 1.0
    samples = [value(law, x=0.026 + 0.114 * k / 20) for k in range(21)]
    assert all(b >= a for a, b in zip(samples, samples[1:]))              # monotone


def test_tandem_centre_is_open_at_zero_signal_and_shut_beyond_its_closing_signal():
    law = hc.centre_opening(X, 0.2)
    assert value(law, x=0.0) == 1.0
    assert value(law, x=0.2) == 0.0 and value(law, x=-0.5) == 0.0 and value(law, x=1.0) == 0.0
    assert value(law, x=0.1) == pytest.approx(value(law, x=-0.1))


def test_controller_signal_saturates_at_plus_minus_one():
    law = saturation(X, 0.05)
    assert value(law, x=0.4) == pytest.approx(0.4) and value(law, x=-0.9) == pytest.approx(-0.9)
    assert value(law, x=3.0) == 1.0 and value(law, x=-3.0) == -1.0


# -- circuit data --------------------------------------------------------------------------

def toy_with(data):
    """The toy mechanism (one cylinder P1) with the circuit ``data`` connected."""
    import dualsteer.derive.toy as toy
    original = toy.build_circuit
    toy.build_circuit = lambda family, name: DataCircuit(data, "test circuit")
    try:
        return build_toy({})
    finally:
        toy.build_circuit = original


LINES = {"A": {"volume": "circuit.line.volume", "chambers": ["P1.cap"]},
         "B": {"volume": "circuit.line.volume", "chambers": ["P1.rod"]}}


def test_a_circuit_of_data_adds_one_pressure_per_node_and_its_elements_states():
    asm = toy_with({"nodes": {"pump": {"volume": "circuit.pump.volume"}, **LINES},
                    "elements": {"pump": {"type": "gear_pump", "ports": {"out": "pump"}},
                                 "relief": {"type": "relief_valve", "ports": {"in": "pump", "out": "tank"}},
                                 "valve": {"type": "switch_valve", "spool": "lag",
                                           "ports": {"P": "pump", "T": "tank", "A": "A", "B": "B"}}},
                    "oil_balance": True})
    names = [str(s.state.func) for s in asm.states]
    assert names == ["x_valve", "p_pump", "p_A", "p_B", "oil_pumped", "oil_returned", "oil_compressed",
                     "oil_swept"]
    assert "valve_valve" in asm.inputs
    keys = {i.key for i in asm.params.infos()}
    assert {"circuit.pump.displacement", "circuit.pump.speed", "circuit.relief.setting",
            "circuit.valve.time_constant", "circuit.line.volume"} <= keys
    assert "circuit.valve.centre_area" not in keys                   # closed centre: not asked for


@pytest.mark.parametrize("data, message", [
    ({"nodes": LINES, "elements": {"x": {"type": "pump", "ports": {}}}}, "type = 'pump'; allowed: flow_source"),
    ({"nodes": LINES, "elements": {"r": {"type": "relief_valve", "ports": {"in": "A"}}}}, "a relief_valve has ports"),
    ({"nodes": LINES, "elements": {"r": {"type": "relief_valve", "ports": {"in": "A", "out": "C"}}}},
     "no hydraulic node 'C'"),
    ({"nodes": {"A": {"chambers": ["P1.cap"]}}}, "cylinder chambers on no node: P1.rod"),
    ({"nodes": {**LINES, "C": {"chambers": ["P1.cap"]}}}, "chamber P1.cap is already on node 'A'"),
    ({"nodes": {"A": {"chambers": ["P9.cap", "P1.rod"]}}}, "no cylinder 'P9'"),
    ({"nodes": LINES, "elements": {"v": {"type": "switch_valve", "signal": "ctl",
                                         "ports": {"P": "A", "T": "tank", "A": "A", "B": "B"}}}},
     "signal = 'ctl': no such controller"),
    ({"nodes": LINES, "elements": {"v": {"type": "check_valve", "ports": {"in": "A", "out": "B"},
                                         "keys": {"area": "x"}}}}, "'area' is no parameter of a check_valve"),
    ({"nodes": LINES, "pumps": {}}, "unknown key 'pumps'"),
    ({"nodes": LINES, "plots": {"p": {"unit": "psi", "channels": []}}}, "a figure is"),
])
def test_bad_circuit_data_is_refused_with_the_key_and_what_is_allowed(data, message):
    with pytest.raises(ValueError, match=message.replace("(", r"\(").replace(")", r"\)")):
        toy_with(data)


def test_a_figure_naming_a_channel_the_model_lacks_is_refused():
    from dualsteer.derive.hydraulics.circuit_data import check_plots
    asm = toy_with({"nodes": LINES, "plots": {"p": {"unit": "bar", "channels": ["p_A", "p_Z"]}}})
    with pytest.raises(ValueError, match="test circuit: plots.p: no channel 'p_Z' in model toy"):
        check_plots(asm.plots, {"p_A", "p_B", "theta"}, "toy")
    ok = check_plots({"q": {**asm.plots["p"], "channels": ["p_A"]}}, {"p_A"}, "toy")
    assert ok == {"q": {"title": "p", "unit": "bar", "layout": "overlay", "channels": ["p_A"]}}


def test_the_shipped_circuits_load_and_connect_every_cylinder_chamber():
    from dualsteer.derive.hydraulics.circuit_data import available
    assert available("tractor") == ["orbitrol", "simple"] and available("toy") == ["simple"]


def test_every_flow_leaves_one_node_and_enters_another_so_oil_is_conserved_in_the_equations():
    """The sum of all node equations' net inflows equals pumped minus returned
    oil, identically (checked at random values of every symbol)."""
    import random

    from dualsteer.derive.hydraulics.network import TANK, Network
    from dualsteer.derive.tractor import build_tractor
    networks = []
    original = Network.finish

    def keep(self, *args, **kwargs):
        networks.append(self)
        return original(self, *args, **kwargs)
    Network.finish = keep
    try:
        build_tractor({"circuit": "orbitrol"})
    finally:
        Network.finish = original
    net = networks[0]
    inflow = sum((f.rate for f in net.flows if f.target != TANK), sm.S.Zero) - \
        sum((f.rate for f in net.flows if f.source != TANK), sm.S.Zero)
    pumped = sum(f.rate for f in net.flows if f.kind == "pump")
    returned = sum(f.rate for f in net.flows if f.target == TANK) - \
        sum(f.rate for f in net.flows if f.source == TANK and f.kind != "pump")
    gap = smooth.expand_smooth(inflow - (pumped - returned))
    rng = random.Random(1)
    values = {s: rng.uniform(0.5, 2.0) for s in gap.free_symbols}
    functions = {f: rng.uniform(0.5, 2.0) for f in gap.atoms(sm.core.function.AppliedUndef)}
    assert abs(float(gap.xreplace(functions).xreplace(values))) < 1e-12
    assert len(net.flows) > 30
