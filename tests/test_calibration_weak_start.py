"""Issue 22's headland_turn case of a weak parameter far from its truth: the
front cylinders' viscous friction starts at 60 N s/m (truth 450), where the
data hardly see it (judged not identifiable at the start, expected 95 %
half-width about 200 %), so it stays fixed there; the six other parameters,
fitted around the wrong value, get intervals that carry its uncertainty
(consider covariance, its bounds 10 to 5000 N s/m) and contain their truth,
where the plain intervals (as if 60 were exact) miss it."""
import pytest
from dualsteer.calibration.fit import calibrate

WEAK = "cylinders.P3.viscous"
START = 60.0          # [N s/m] truth 450 (bench/fit.py TRUTH), default 300


@pytest.mark.slow
def test_a_weak_parameter_far_from_its_truth_widens_the_others_to_their_truth(tmp_path):
    from bench.fit import ROOT, TRUTH, UNSEEN, make_data
    calib = make_data(tmp_path, ["headland_turn"])
    (tmp_path / "start.toml").write_text(f'extends = "{ROOT / "params" / "vega85.toml"}"\n'
                                         'description = "front cylinders viscous friction far off"\n'
                                         f"[cylinders.P3]\nviscous = {START!r}\n[cylinders.P4]\nviscous = {START!r}\n")
    far = tmp_path / "far.toml"
    far.write_text(calib.read_text().replace(f'params = "{ROOT / "params" / "vega85.toml"}"', 'params = "start.toml"'))
    fit = calibrate(far, progress=False)
    rows = {r["key"].split(" ")[0]: r for r in fit.table()}
    assert not rows[WEAK]["identifiable"] and not rows[UNSEEN]["identifiable"]
    assert any(WEAK in n and "consider covariance" in n for n in fit.run_notes)
    missed_plain = []
    for key, truth in TRUTH.items():
        if key == WEAK:
            continue
        row = rows[key]
        assert row["low"] <= truth <= row["high"], row
        if not row["plain_low"] <= truth <= row["plain_high"]:
            missed_plain.append(key)
    assert missed_plain            # the intervals as if the fixed value were exact: confidently wrong
    assert not fit.problems        # the cost is what the noise explains: no lack of fit is reported
