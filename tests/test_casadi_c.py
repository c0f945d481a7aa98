"""The compiled C path of the CasADi backend: used when a compiler exists, the
same numbers as CasADi's virtual machine, never a stale or foreign library,
and a one-line notice where no C compiler works."""
import numpy as np
import pytest
from dualsteer.runtime.model import Model
from dualsteer.runtime.simulation import simulate
from dualsteer.runtime.solvers import casadi_c, casadi_points
from dualsteer.runtime.solvers.semi_explicit import semi_explicit_dae


@pytest.fixture()
def fresh_cache(monkeypatch):
    monkeypatch.setattr(casadi_c, "_LOADED", {})
    monkeypatch.setattr(casadi_c, "_NOTICED", set())


def test_compiled_and_virtual_machine_agree_on_the_toy(monkeypatch):
    compiled = simulate("toy_lift", backend="casadi")
    assert "compiled C" in compiled.stats["solver"]
    monkeypatch.setenv("DUALSTEER_CASADI", "vm")
    vm = simulate("toy_lift", backend="casadi")
    assert "virtual machine" in vm.stats["solver"]
    assert compiled.stats["steps"] == vm.stats["steps"]
    np.testing.assert_allclose(compiled.y, vm.y, rtol=1e-9, atol=1e-12)


def test_library_name_carries_the_source_hash():
    model = Model.load("toy")
    path = casadi_c.library_path(model)
    assert casadi_c.library_key(model) in path.name
    assert path.parent.name == "__pycache__" and path.parent.parent.name == "toy"


def test_a_foreign_library_is_rejected_and_the_vm_used(tmp_path, monkeypatch, fresh_cache, capsys):
    model = Model.load("toy")
    form = semi_explicit_dae(model)
    good = casadi_c.library_path(model)
    casadi_c.dae_function(model, form.functions)          # make sure the toy's library exists
    tractor_lib = casadi_c.library_path(Model.load("tractor"))
    if not tractor_lib.exists():
        pytest.skip("no compiled tractor library in this checkout yet")
    fake = tmp_path / good.name
    fake.write_bytes(tractor_lib.read_bytes())            # right name, wrong model
    monkeypatch.setattr(casadi_c, "library_path", lambda m, kind="plain": fake)
    oracle, compiled = casadi_c.dae_function(model, form.functions)
    assert not compiled and oracle is form.functions["dae_sx"]
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("dualsteer: notice:") and "virtual machine" in err[0]


def test_without_a_c_compiler_a_one_line_notice(monkeypatch, fresh_cache, capsys):
    monkeypatch.setattr(casadi_c, "compiler", lambda: None)
    run = simulate("toy_lift", backend="casadi")
    assert run.complete and "virtual machine" in run.stats["solver"]
    err = [ln for ln in capsys.readouterr().err.splitlines() if ln.strip()]
    assert err == [ln for ln in err if "notice" in ln] and len(err) == 1
    assert "no C compiler" in err[0]


def test_the_sensitivity_library_forward_derivative_is_casadis_for_any_seed():
    """fwd1_daeF of a set's library (the Jacobian kept per point, CasADi's AD for
    seeds off the set, in t or u) gives CasADi's numbers, at one point for several
    seeds in a row and then at another point."""
    import casadi as ca

    model = Model.load("toy")
    form = semi_explicit_dae(model, sparse_lu=True)
    selected = [0, 3]
    lib = casadi_c.sensitivity_functions(model, form.functions, selected)
    assert lib is not None and lib["path"].exists()
    fast, ref = ca.external("fwd1_daeF", str(lib["path"])), form.functions["fwd1_daeF"]
    rng = np.random.default_rng(1)
    n = [ref.size1_in(i) for i in range(ref.n_in())]
    for _ in range(2):
        point = [rng.uniform(0.2, 1.2, n[i]) for i in range(7)]
        on_set = np.zeros(n[10])
        on_set[selected] = rng.normal(size=2)
        off_set = np.zeros(n[10])
        off_set[[1, 5]] = rng.normal(size=2)
        cases = [(0, rng.normal(size=n[8]), rng.normal(size=n[9]), on_set, np.zeros(n[11])),
                 (0, np.zeros(n[8]), np.zeros(n[9]), on_set, np.zeros(n[11])),
                 (0, rng.normal(size=n[8]), np.zeros(n[9]), off_set + on_set, np.zeros(n[11])),
                 (0.7, np.zeros(n[8]), rng.normal(size=n[9]), np.zeros(n[10]), rng.normal(size=n[11]))]
        for seeds in cases:
            got = [np.asarray(v) for v in fast.call(point + list(seeds))]
            want = [np.asarray(v) for v in ref.call(point + list(seeds))]
            for a, b in zip(got, want):
                np.testing.assert_allclose(a, b, rtol=1e-10, atol=1e-12)


def test_per_step_the_jacobian_is_kept_for_the_iterates_of_a_step():
    """Per step (the default), fwd1_daeF answers every point at the same
    (t, p, u) with the Jacobian of the first one (the Newton iterates of an
    IDAS step share t); a new t, p or u, or per point, evaluates it afresh."""
    import casadi as ca
    from dualsteer.runtime.solvers import casadi_fwd

    model = Model.load("toy")
    form = semi_explicit_dae(model, sparse_lu=True)
    selected = [0, 3]
    lib = casadi_c.sensitivity_functions(model, form.functions, selected)
    fast, ref = ca.external("fwd1_daeF", str(lib["path"])), form.functions["fwd1_daeF"]
    rng = np.random.default_rng(2)
    n = [ref.size1_in(i) for i in range(ref.n_in())]
    first = [rng.uniform(0.2, 1.2, n[i]) for i in range(7)]
    iterate = list(first)
    iterate[1] = first[1] * 1.1                          # another x, z at the same t, p, u
    iterate[2] = first[2] * 0.9
    later = list(iterate)
    later[0] = first[0] + 1e-3                           # the next step
    seeds = [0, rng.normal(size=n[8]), rng.normal(size=n[9]), np.zeros(n[10]), np.zeros(n[11])]

    def call(f, point):
        return np.concatenate([np.asarray(v).ravel() for v in f.call(point + seeds)])

    def linear_part(point, at):
        """J(at) times the seeds, with the outputs of ``point`` (the seeds are in x, z only)."""
        return call(ref, at[:5] + point[5:7])

    try:
        casadi_fwd.set_per_step(lib["path"], True)
        np.testing.assert_allclose(call(fast, first), call(ref, first), rtol=1e-10, atol=1e-12)
        kept = call(fast, iterate)
        np.testing.assert_allclose(kept, linear_part(iterate, first), rtol=1e-10, atol=1e-12)
        assert not np.allclose(kept, call(ref, iterate), rtol=1e-6)
        np.testing.assert_allclose(call(fast, later), call(ref, later), rtol=1e-10, atol=1e-12)
        casadi_fwd.set_per_step(lib["path"], False)
        call(fast, first)
        np.testing.assert_allclose(call(fast, iterate), call(ref, iterate), rtol=1e-10, atol=1e-12)
    finally:
        casadi_fwd.set_per_step(lib["path"], True)


def test_output_channels_at_many_points_in_one_call():

    model = Model.load("toy")
    form = semi_explicit_dae(model, sparse_lu=True)
    lib = casadi_c.sensitivity_functions(model, form.functions, [2])
    f = form.functions
    rng = np.random.default_rng(2)
    npts, k = 4, 3
    t, x, z, u = (rng.uniform(0.2, 1.2, (f["outputs"].size1_in(i), npts)) for i in (0, 1, 2, 4))
    p = rng.uniform(0.2, 1.2, f["outputs"].size1_in(3))
    dx, dz = rng.normal(size=(form.nx, npts * k)), rng.normal(size=(form.nz, npts * k))
    dp = rng.normal(size=(len(p), k))
    out, dout, y, yp = casadi_points.points(lib["path"], f["outputs"].size1_out(0), model.n, t, x, z, p, u,
                                         dx, dz, dp, k=k)
    for j in range(npts):
        at = [t[:, j], x[:, j], z[:, j], p, u[:, j]]
        np.testing.assert_allclose(out[:, j], np.asarray(f["outputs"](*at)).ravel(), rtol=1e-12)
        np.testing.assert_allclose(y[:, j], np.asarray(f["states"](*at)[0]).ravel(), rtol=1e-12)
        for d in range(k):
            want = f["fwd1_outputs"](*at, out[:, j], 0, dx[:, j * k + d], dz[:, j * k + d], dp[:, d],
                                     np.zeros(u.shape[0]))
            np.testing.assert_allclose(dout[:, j * k + d], np.asarray(want).ravel(), rtol=1e-10, atol=1e-12)
