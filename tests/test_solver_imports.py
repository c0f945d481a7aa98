"""What solving imports (runtime/solvers/sundae.py and a command's imports):
scikit-sundae's IDA without scipy.optimize and scipy.sparse, both still there
for the option that uses them and for any later import; a warm ``simulate``
without matplotlib, scipy.optimize, scipy.sparse or numba's lowering registries."""
import subprocess
import sys
import textwrap


def _run(code: str, root) -> list[str]:
    done = subprocess.run([sys.executable, "-c", textwrap.dedent(code)], cwd=root, capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    return done.stdout.split()


def test_ida_imports_without_scipy_optimize_and_sparse_which_import_later_as_usual(root):
    out = _run('''
        import sys
        from dualsteer.runtime.solvers.sundae import ida_class
        IDA = ida_class()
        import sksundae.ida
        print(IDA is sksundae.ida.IDA, "scipy.optimize" in sys.modules, "scipy.sparse" in sys.modules)
        import scipy.optimize, scipy.sparse
        print(type(sys.modules["scipy.sparse"]).__name__, scipy.sparse.issparse(scipy.sparse.eye(2)),
              callable(scipy.optimize._numdiff.group_columns))
    ''', root)
    assert out == ["True", "False", "False", "module", "True", "True"]


def test_the_sparsity_option_still_works_through_the_stand_ins(root):
    """IDA with a sparsity pattern (sp.issparse, sp.csc_matrix, group_columns) on
    y' = -y: the stand-ins import the real modules when used."""
    out = _run('''
        import numpy as np
        from dualsteer.runtime.solvers.sundae import ida_class
        IDA = ida_class()
        def res(t, y, yp, r):
            r[:] = yp + y
        solver = IDA(res, sparsity=np.eye(2), linsolver="dense", rtol=1e-8, atol=1e-10)
        sol = solver.solve(np.array([0.0, 1.0]), np.array([1.0, 2.0]), np.array([-1.0, -2.0]))
        print(sol.success, abs(sol.y[-1, 0] - np.exp(-1.0)) < 1e-6, abs(sol.y[-1, 1] - 2 * np.exp(-1.0)) < 1e-6)
    ''', root)
    assert out == ["True", "True", "True"]


def test_an_earlier_import_of_sksundae_is_used_as_it_is(root):
    out = _run('''
        import sys
        import sksundae.ida
        from dualsteer.runtime.solvers.sundae import ida_class
        print(ida_class() is sksundae.ida.IDA, type(sys.modules["scipy.sparse"]).__name__)
    ''', root)
    assert out == ["True", "module"]


def test_a_warm_simulate_imports_only_what_it_uses(root, tmp_path):
    code = f'''
        import sys
        from dualsteer.cli import main
        code = main(["simulate", "toy_lift", "--out", {str(tmp_path / "run")!r}, "--quiet", "--no-plots"])
        code = main(["simulate", "toy_lift", "--out", {str(tmp_path / "run")!r}, "--quiet", "--no-plots"])
        print(code, *(name in sys.modules for name in
                      ("matplotlib", "scipy.optimize", "scipy.sparse", "scipy.linalg", "numba.np.arraymath")))
    '''
    _run(code, root)                                # the first may compile and so refresh numba
    assert _run(code, root)[-6:] == ["0", "False", "False", "False", "False", "False"]
