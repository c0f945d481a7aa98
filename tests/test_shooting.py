"""Multiple shooting (calibration/shooting.py): the documented single/multiple
rule, agreement with single shooting where both work (the toy), and the
issue's long case: figure8 (25 s) + headland_turn (10 s), seven parameters off
the defaults, converged from the defaults with every true value inside its
95 % interval and the unseen parameter flagged."""
import dataclasses

import numpy as np
import pytest
from dualsteer.calibration.config import ConfigError, load_calibration
from dualsteer.calibration.fit import calibrate
from dualsteer.calibration.samples import fitted_samples
from dualsteer.calibration.shooting import cut, use_multiple_shooting


def test_the_rule_keeps_short_tests_on_single_shooting_and_can_be_forced(toy_calibration):
    cal = load_calibration(toy_calibration / "calib.toml")        # 2 s of data
    assert cal.shooting == "auto" and not use_multiple_shooting(cal)
    assert use_multiple_shooting(dataclasses.replace(cal, shooting="multiple"))
    assert not use_multiple_shooting(dataclasses.replace(cal, shooting="single"))


def test_segments_cover_each_test_and_every_fitted_sample_once(toy_calibration):
    cal = load_calibration(toy_calibration / "calib.toml")
    segments = cut(cal, 0.5)
    assert [s.index for s in segments] == [0, 1, 2, 3]
    for a, b in zip(segments, segments[1:]):
        assert a.times[-1] == pytest.approx(b.times[0])             # each ends where the next starts
    rows = sum(len(idx) for s in segments for _, idx, *_ in s.rows)
    samples = sum(len(t) for t, _, _ in fitted_samples(cal, cal.tests[0]).values())
    assert rows == samples


def test_multiple_shooting_agrees_with_single_shooting_on_the_toy(toy_calibration):
    cal = load_calibration(toy_calibration / "calib.toml")
    single = calibrate(dataclasses.replace(cal, shooting="single"), progress=False)
    multiple = calibrate(dataclasses.replace(cal, shooting="multiple", segment=0.5), progress=False)
    assert any(h.get("shooting") == "multiple" for h in multiple.iterations)
    sd = np.sqrt(multiple.covariance()[1][0, 0])
    assert abs(multiple.estimate[0] - single.estimate[0]) < 0.1 * sd
    assert multiple.intervals()[0] == pytest.approx(single.intervals()[0], rel=1e-2)
    lo, hi = multiple.intervals()[0]
    assert lo <= 100.0 <= hi


def test_a_segment_start_the_measurements_make_inconsistent_starts_from_the_simulation(toy_calibration,
                                                                                        monkeypatch):
    """Segment starts are the simulated end state with the measured states put in; where that
    admits no consistent start (here: every such first try fails, as a noisy angle against a
    closed loop's constraint does), the segment starts from the simulated state alone and the
    fit goes on to single shooting's estimate."""
    from dualsteer.calibration import shooting
    cal = load_calibration(toy_calibration / "calib.toml")
    single = calibrate(dataclasses.replace(cal, shooting="single"), progress=False)
    plain, tried = shooting._plain_segment, set()

    def first_try_fails(cal_, seg, params, y_start, model):
        key = (seg.test, seg.index)
        if y_start is not None and key not in tried:
            tried.add(key)
            return False, f"initial conditions at t = {seg.times[0]:g} s: made to fail", None
        return plain(cal_, seg, params, y_start, model)

    monkeypatch.setattr(shooting, "_plain_segment", first_try_fails)
    multiple = calibrate(dataclasses.replace(cal, shooting="multiple", segment=0.5), progress=False)
    assert tried == {(0, 1), (0, 2), (0, 3)}
    sd = np.sqrt(multiple.covariance()[1][0, 0])
    assert abs(multiple.estimate[0] - single.estimate[0]) < 0.1 * sd


def test_the_same_fit_twice_in_one_process_gives_the_same_numbers(toy_calibration):
    """The segments run on two workers in whatever order; the compiled sensitivities kept the
    Jacobian of a worker's last point and used it for a run starting at the same (t, p, u)
    (the next segment, the same segment of an earlier fit): the first cost differed by 1e-4."""
    cal = dataclasses.replace(load_calibration(toy_calibration / "calib.toml"), shooting="multiple", segment=0.5)
    first, second = (calibrate(cal, progress=False) for _ in range(2))
    assert [h["cost"] for h in first.iterations] == [h["cost"] for h in second.iterations]
    assert np.array_equal(first.estimate, second.estimate)


def test_a_bad_shooting_option_is_a_one_line_error(toy_calibration, copy_of):
    folder = copy_of(toy_calibration)
    for fit, words in (('shooting = "double"', "fit.shooting"), ("segment = -1.0", "fit.segment"),
                       ("segment = 1000.0", "fit.segment"), ('keep = "yes"', "fit.keep")):
        path = folder / "bad.toml"
        path.write_text((folder / "calib.toml").read_text() + f"\n[fit]\n{fit}\n")
        with pytest.raises(ConfigError) as e:
            load_calibration(path)
        assert words in str(e.value) and "\n" not in str(e.value)


@pytest.mark.slow
def test_figure8_and_headland_turn_converge_from_the_defaults_by_multiple_shooting(tmp_path):
    """One noise realisation: each truth within 3.29 standard deviations of its estimate (its 99.9 %
    interval), so that the 6 identified parameters together fail by chance in under 1 % of
    realisations; asking all 6 inside their 95 % intervals would fail about 1 in 4 correct fits
    (1 - 0.95**6).  Whether the 95 % intervals cover 95 % is the coverage tests' question
    (tests/test_coverage.py; docs/calibration.md).  The numbers of this realisation are printed
    by ``python -m bench.run --only fit``."""
    from bench.fit import TRUTH, UNSEEN, make_data
    cal = load_calibration(make_data(tmp_path))
    assert use_multiple_shooting(cal)
    fit = calibrate(cal, progress=False)
    assert fit.iterations[1]["shooting"] == "multiple"
    assert fit.cost < 0.5 * fit.samples * 1.1
    for row in fit.table():
        key = row["key"].split(" ")[0]
        if key == UNSEEN:
            assert not row["identifiable"]
        else:
            sd = (row["high"] - row["low"]) / (2 * 1.959964)
            assert abs(row["estimate"] - TRUTH[key]) <= 3.29 * sd, row


def test_segments_are_not_forked_from_a_process_with_threads():
    """A fork while another thread holds a lock leaves it held in the worker (a Jupyter kernel runs threads)."""
    import os
    import threading

    from dualsteer.calibration.shooting import workers
    if len(os.sched_getaffinity(0)) < 2:
        pytest.skip("one core: no worker either way")
    release = threading.Event()
    other = threading.Thread(target=release.wait)
    other.start()
    try:
        assert workers() == 1
    finally:
        release.set()
        other.join()


def test_a_line_search_trial_without_sensitivities_costs_what_the_linearisation_says(toy_calibration):
    """The trials of the line search are plain runs (no sensitivities); the accepted one is linearised
    again.  Both must give the same cost and continuity defects, to the integration's tolerance."""
    from dualsteer.calibration import shooting
    from dualsteer.calibration.fit import _prior_rows, _scales, _to_phi
    cal = dataclasses.replace(load_calibration(toy_calibration / "calib.toml"), shooting="multiple", segment=0.5)
    dirs = cal.directions
    kinds, s = _scales(dirs)
    values = np.array([d.value for d in dirs]) * 1.3          # off the start, so that the cost is not the noise's
    free = np.ones(len(dirs), dtype=bool)
    lo = _to_phi(np.array([f.low for f in cal.free]), kinds, s)
    hi = _to_phi(np.array([f.high for f in cal.free]), kinds, s)
    seen = {}

    def compare(z, lin, evaluate, lay, bounds):
        z = z.copy()
        z[lay.n_phi:] += 0.5                                   # the starts moved: defects of some size
        seen["full"], _ = evaluate(z)
        seen["plain"], _ = evaluate(z, plain=True)
        return z, [], True, ""
    shooting.multiple_shooting(cal, dirs, values, free, kinds, s, lo, hi,
                               _prior_rows(cal, free, kinds, s, _to_phi(values, kinds, s)), optimiser=compare)
    full, plain = seen["full"], seen["plain"]
    assert full.cost > 10.0 and np.abs(full.c).max() > 0.1
    assert plain.cost == pytest.approx(full.cost, rel=1e-3)
    # the two runs take different steps (the sensitivities are in IDAS's error test): the defects agree to
    # some absolute tolerances (0.01 of the scaled unit, 1000 x atol), far below CLOSE (1: closed)
    assert plain.c == pytest.approx(full.c, rel=1e-2, abs=1e-2)
    # the plain one carries no derivatives: of its continuity Jacobian only the -1 of each next start
    assert np.count_nonzero(plain.A) == len(plain.c) < np.count_nonzero(full.A)
