"""The Monte-Carlo consistency test (estimation/consistency.py, monte_carlo_nees) on
synthetic errors: drawn from the filter's own covariance the run-averaged NEES lies in
its 95 % band at about 95 % of the times; with the covariance three times the errors'
it lies below the band nearly everywhere."""
from types import SimpleNamespace

import numpy as np
from dualsteer.estimation.consistency import monte_carlo_nees

NAMES = ["a", "b", "c", "z"]             # three differential states and an algebraic one
TIMES = np.round(np.arange(200) * 0.01, 10)


def _run(rng, inflate: float):
    """An estimate whose errors are drawn from N(0, P), its stated covariance inflate x P."""
    model = SimpleNamespace(algebraic=np.array([False, False, False, True]), state_names=NAMES)
    L = np.array([[1.0, 0, 0], [0.5, 2.0, 0], [-0.3, 0.2, 0.1]])
    P = L @ L.T
    truth_y = rng.standard_normal((len(TIMES), 4))
    y = truth_y.copy()
    y[:, :3] += rng.standard_normal((len(TIMES), 3)) @ L.T
    estimate = SimpleNamespace(model=model, t=TIMES, y=y, P=np.repeat((inflate * P)[None], len(TIMES), axis=0))
    truth = SimpleNamespace(t=TIMES, channel=lambda name: truth_y[:, NAMES.index(name)])
    return estimate, truth


def test_errors_drawn_from_the_stated_covariance_lie_in_the_band_on_95_percent_of_the_times():
    rng = np.random.default_rng(4)
    found = monte_carlo_nees([_run(rng, 1.0) for _ in range(10)])
    assert found["runs"] == 10 and found["dof"] == 3 and found["samples"] == len(TIMES)
    lo, hi = found["band_95"]
    assert lo < 3 < hi
    # 200 times, each inside with probability 0.95: sd of the fraction 0.015
    assert abs(found["fraction_inside"] - 0.95) <= 0.05, found


def test_a_covariance_three_times_the_errors_is_found_too_cautious():
    # the averaged NEES: mean 1, sd 0.26 for 10 runs; the band's lower end 1.68 (p about 0.005)
    rng = np.random.default_rng(5)
    found = monte_carlo_nees([_run(rng, 3.0) for _ in range(10)])
    assert found["fraction_inside"] < 0.05 and found["fraction_above"] == 0.0, found
    assert found["median"] < 0.5 * found["dof"], found


def test_no_runs_is_no_statistic():
    assert monte_carlo_nees([]) == {"runs": 0}
