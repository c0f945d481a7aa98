"""The other structures from the same builders: oscillation joint, seed tyre."""
import numpy as np
import pytest
from dualsteer.runtime.files.scenario import scenario_from_table
from dualsteer.runtime.simulation import simulate

STEER = {
    "duration": 4.0, "output_rate": 20.0,
    "inputs": {"T_FL": 100.0, "T_FR": 100.0,
               "valve_central": {"kind": "sine", "amplitude": 1.0, "omega": 0.5},
               "valve_front": {"kind": "sine", "amplitude": 1.0, "omega": 0.5}},
}


@pytest.mark.slow
def test_oscillation_joint_model_runs_and_closes_spatial_loops(root):
    r = simulate(scenario_from_table({**STEER, "model": "tractor_oscillation"}),
                 params=root / "params" / "vega85.toml")
    assert r.complete
    assert r.constraint_residual["position_m"] < 1e-5      # Newton tolerance (coordinates' atol 1e-5 m)
    # the central cylinder loops are spatial: barrels in universal joints
    assert "P1_pitch" in r.model.state_names and "P1_swing" not in r.model.state_names
    # on flat ground the rear frame barely rolls, and the tractor still steers
    assert np.max(np.abs(r.channel("oscillation"))) < 0.05
    assert r.channel("gamma")[-1] > 0.3


@pytest.mark.slow
def test_seed_tyre_model_has_a_lateral_damper(root, vega85):
    r = simulate(scenario_from_table({**STEER, "model": "tractor_seed_tyre"}),
                 params=root / "params" / "vega85.toml")
    assert r.complete
    c = vega85.values["tyre.lateral_damping"]
    for w in ("FL", "FR", "BL", "BR"):
        fy = r.channel(f"{w}.Fy")
        assert np.max(np.abs(fy)) > 1.0
        np.testing.assert_allclose(fy, -c * r.channel(f"{w}.v_sy"), rtol=1e-12, atol=1e-9)
        assert np.all(r.channel(f"{w}.Mz") == 0.0)
    assert "tyre_FL_uy" not in r.model.state_names
