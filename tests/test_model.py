"""A generated model as the runtime loads it: the numba functions compiled for
their declared signatures only, the child process that compiles a group of
them into numba's cache on the first run, and the manifest read once per process."""
import os
import subprocess
import sys

import numpy as np
import pytest


def test_numba_functions_take_their_declared_types_only(toy):
    mod = toy.numba()
    assert all(getattr(mod, name).signatures for name in mod.SIGNATURES)
    assert toy.numba_is_compiled()
    y = np.zeros(toy.n)
    out = np.empty(toy.n)
    p = np.ones(len(toy.parameter_names))
    u = np.zeros(len(toy.input_names))
    mod.residual(0.0, y, y, p, u, out)                  # writable arrays convert to read-only
    with pytest.raises(TypeError):
        mod.residual(0.0, y.astype(np.float32), y, p, u, out)
    with pytest.raises(ValueError, match="array sizes"):
        mod.residual(0.0, y[:-1], y, p, u, out)


def test_compile_child_writes_numba_cache(root, tmp_path):
    """`python -m dualsteer.runtime.numba_compile MODULE NAME ...` (what the runtime starts
    for the second compile group) compiles just those functions into the cache."""
    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path)}
    done = subprocess.run([sys.executable, "-m", "dualsteer.runtime.numba_compile",
                           "dualsteer.generated.toy.numba_model", "outputs"],
                          cwd=root, env=env, capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    index = [p.name for p in tmp_path.rglob("*.nbi")]
    assert any(".outputs-" in name for name in index)
    assert not any(".residual-" in name for name in index)


def test_a_model_is_read_once_and_again_when_its_manifest_changes(monkeypatch):
    from dualsteer.runtime import model as model_module
    from dualsteer.runtime.model import Model, family_keys

    first = Model.load("toy")
    assert Model.load("toy") is first and family_keys("toy") is family_keys("toy")
    keys = family_keys("toy")
    monkeypatch.setattr(model_module, "_stamp", lambda path: ("another", "manifest"))   # as after `derive`
    again = Model.load("toy")
    assert again is not first and again.manifest == first.manifest
    assert family_keys("toy") is not keys and family_keys("toy") == keys
