"""Jitted functions loaded from numba's cache without numba's registry refresh
(runtime/numba_cache.py): the cache is told from its index files, the loaded
functions compute what compiled ones compute, keep their declared types, and a
compilation afterwards works as usual.  Each case runs in a fresh process (the
refresh happens once per process)."""
import os
import subprocess
import sys
import textwrap

import pytest

KERNEL = textwrap.dedent('''
    import math
    import numba as nb

    @nb.njit(cache=True)
    def kernel(x, out):
        for i in range(x.shape[0]):
            out[i] = math.sin(x[i]) + x[i] ** 2

    SIGNATURE = "void(float64[:], float64[:])"
''')


def _run(tmp_path, code: str, root) -> list[str]:
    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path / "cache"),
           "PYTHONPATH": os.pathsep.join([str(tmp_path), os.environ.get("PYTHONPATH", "")])}
    done = subprocess.run([sys.executable, "-c", textwrap.dedent(code)], cwd=root, env=env,
                          capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    return done.stdout.split()


CHECK = '''
    import sys
    import numpy as np
    from dualsteer.runtime.numba_cache import is_cached, load_or_compile
    import kernel_module as k
    from numba.core.registry import cpu_target
    print(is_cached(k.kernel, k.SIGNATURE))
    load_or_compile([(k.kernel, k.SIGNATURE)])
    print(k.kernel.stats.cache_hits.get(k.SIGNATURE, 0) > 0)
    print("numba.np.arraymath" in sys.modules)           # imported by numba's registry refresh
    x = np.linspace(-2, 3, 7)
    out = np.empty(7)
    k.kernel(x, out)
    print(np.array_equal(out, np.sin(x) + x ** 2))
    try:
        k.kernel(x.astype(np.float32), out)
    except TypeError:
        print("TypeError")
    print("refresh" in vars(cpu_target.target_context))   # the deferral is undone

    import numba
    @numba.njit
    def later(a):                   # compiling after a deferred load refreshes as numba always does
        return np.sum(np.sqrt(a))
    print(later(np.array([4.0, 9.0])))
'''


def test_a_cached_function_loads_without_the_registry_refresh_and_computes_the_same(tmp_path, root):
    (tmp_path / "kernel_module.py").write_text(KERNEL)
    first = _run(tmp_path, CHECK, root)          # empty cache: compiled (with the refresh), written
    assert first == ["False", "False", "True", "True", "TypeError", "False", "5.0"]
    second = _run(tmp_path, CHECK, root)         # from the cache, without the refresh
    assert second == ["True", "True", "False", "True", "TypeError", "False", "5.0"]


def test_a_changed_source_is_not_taken_for_cached(tmp_path, root):
    (tmp_path / "kernel_module.py").write_text(KERNEL)
    _run(tmp_path, CHECK, root)
    (tmp_path / "kernel_module.py").write_text(KERNEL.replace("x[i] ** 2", "x[i] ** 2 + 0.0") + "\n# edited\n")
    out = _run(tmp_path, "import kernel_module as k\nfrom dualsteer.runtime.numba_cache import is_cached\n"
                         "print(is_cached(k.kernel, k.SIGNATURE))", root)
    assert out == ["False"]


def test_an_index_whose_entry_does_not_load_falls_back_to_compiling(tmp_path, root):
    """The index lists the entry but its data file is gone: the function is compiled
    the ordinary way (with the refresh) and works."""
    (tmp_path / "kernel_module.py").write_text(KERNEL)
    _run(tmp_path, CHECK, root)
    data = list((tmp_path / "cache").rglob("*.nbc"))
    assert data
    for path in data:
        path.unlink()
    out = _run(tmp_path, CHECK, root)
    assert out[0] == "True" and out[1:] == ["False", "True", "True", "TypeError", "False", "5.0"]


def test_a_warm_model_keeps_its_declared_types_and_values(root):
    """The generated toy model loaded from the cache in a fresh process: writable
    arrays are taken, float32 refused, and its residual is that of a process
    that made numba's registry refresh first."""
    code = textwrap.dedent('''
        import sys
        import numpy as np
        from dualsteer.runtime.model import Model
        if sys.argv[1] == "refreshed":
            from numba.core.registry import cpu_target
            cpu_target.target_context.refresh()
        toy = Model.load("toy")
        mod = toy.numba()
        print(toy.numba_is_compiled(), "numba.np.arraymath" in sys.modules)
        rng = np.random.default_rng(1)
        y, yp = rng.random(toy.n), rng.random(toy.n)
        out = np.empty(toy.n)
        p, u = rng.random(len(toy.parameter_names)) + 0.5, rng.random(len(toy.input_names))
        mod.residual(0.3, y, yp, p, u, out)
        print(out.tobytes().hex())
        try:
            mod.residual(0.0, y.astype(np.float32), y, p, u, out)
        except TypeError:
            print("TypeError")
    ''')
    runs = {how: subprocess.run([sys.executable, "-c", code, how], cwd=root, capture_output=True, text=True)
            for how in ("deferred", "deferred", "refreshed")}       # the first may compile
    for done in runs.values():
        assert done.returncode == 0, done.stderr
    deferred, refreshed = runs["deferred"].stdout.split(), runs["refreshed"].stdout.split()
    assert deferred[:2] == ["True", "False"] and refreshed[:2] == ["True", "True"]
    assert deferred[2] == refreshed[2] and deferred[3] == refreshed[3] == "TypeError"


@pytest.mark.parametrize("compiled", [False, True])
def test_is_cached_says_false_for_a_function_numba_cannot_cache(compiled):
    import numba
    import numpy as np
    from dualsteer.runtime.numba_cache import is_cached

    function = numba.njit(lambda a: a + 1.0)      # cache=False
    if compiled:
        function(np.zeros(1))
    assert is_cached(function, "float64[:](float64[:])") is compiled
