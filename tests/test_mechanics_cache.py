"""The mechanics cache: keyed by the mechanics' own sources, the same files from
a cold and a warm cache, a damaged entry derived again and never used."""
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from dualsteer.derive.generate import derive_model
from dualsteer.derive.mechanics_cache import FORMAT, MechanicsCache, mechanics_key
from dualsteer.derive.toy import build_toy

ROOT = Path(__file__).resolve().parent.parent
FILES = ("numba_model.py", "casadi_model.py", "manifest.json", "__init__.py")


def _derive_in_a_fresh_process(out: Path, cache: Path) -> str:
    done = subprocess.run([sys.executable, "-m", "dualsteer", "derive", "--model", "toy", "--out", str(out)],
                          cwd=ROOT, env={**os.environ, "DUALSTEER_DERIVE_CACHE": str(cache)},
                          check=True, capture_output=True, text=True)
    return done.stdout


def test_cold_and_warm_cache_give_the_same_files(tmp_path):
    cache = tmp_path / "cache"
    cold = _derive_in_a_fresh_process(tmp_path / "cold", cache)
    warm = _derive_in_a_fresh_process(tmp_path / "warm", cache)
    assert "mechanics derived and cached" in cold and "mechanics from the cache" in warm
    assert len(list(cache.glob("*.mechanics"))) == 1
    for name in FILES:
        a = (tmp_path / "cold" / "toy" / name).read_bytes()
        assert a == (tmp_path / "warm" / "toy" / name).read_bytes(), name
        assert a == (ROOT / "generated" / "toy" / name).read_bytes(), name


def _copy_of_derive(tmp_path) -> Path:
    copy = tmp_path / "derive"
    shutil.copytree(ROOT / "derive", copy, ignore=shutil.ignore_patterns("__pycache__"))
    return copy


def _append_code(path: Path, line: str = "CHANGED = 1") -> None:
    with path.open("a") as f:
        f.write(f"\n{line}\n")


def test_the_key_ignores_the_circuits_and_sees_the_mechanics(tmp_path):
    copy = _copy_of_derive(tmp_path)
    key = mechanics_key(build_toy, {"circuit": "simple"}, copy)
    assert mechanics_key(build_toy, {"circuit": "simple"}) == key        # the copy hashes as the original
    assert mechanics_key(build_toy, {"circuit": "orbitrol"}, copy) == key
    _append_code(copy / "hydraulics" / "network.py")                     # a circuit-only change
    circuit = copy / "circuits" / "toy" / "simple.toml"
    circuit.write_text(circuit.read_text().replace('line_b = ["P1.rod"]', 'line_b = ["P1.cap"]'))
    (copy / "circuits" / "toy" / "another.toml").write_text("[nodes.pump]\n")
    assert mechanics_key(build_toy, {"circuit": "simple"}, copy) == key
    assert mechanics_key(build_toy, {"circuit": "simple", "terrain": "height_field"}, copy) != key
    _append_code(copy / "kane.py")                                       # a change of the mechanics
    assert mechanics_key(build_toy, {"circuit": "simple"}, copy) != key


def test_the_key_ignores_docstrings_and_comments(tmp_path):
    copy = _copy_of_derive(tmp_path)
    key = mechanics_key(build_toy, {"circuit": "simple"}, copy)
    kane = copy / "kane.py"
    text = kane.read_text()
    edited = text.replace('"""Mass matrix and forcing of a tree', '"""Mass matrix and forcing (edited) of a tree')
    kane.write_text(edited + "\n# a comment\n")
    assert kane.read_text() != text and mechanics_key(build_toy, {"circuit": "simple"}, copy) == key


@pytest.fixture(scope="module")
def warm(tmp_path_factory):
    """A cache holding the toy's mechanics, and the files derived with it."""
    folder = tmp_path_factory.mktemp("warm")
    report = derive_model("toy", folder / "out", parallel=False, cache=MechanicsCache(folder / "cache"))
    assert report.mechanics == "miss"
    return folder


@pytest.mark.parametrize("damage, why", [
    (lambda b: b[:len(b) // 2], "checksum"),                                   # truncated
    (lambda b: b[:-100] + bytes(100), "checksum"),                             # overwritten
    (lambda b: b"x" + b, "not a mechanics cache entry"),
    (lambda b: b.replace(f"mechanics {FORMAT} ".encode(), b"mechanics 0 ", 1), "format"),
])
def test_a_damaged_entry_is_derived_again_not_used(warm, tmp_path, damage, why):
    cache = tmp_path / "cache"
    shutil.copytree(warm / "cache", cache)
    entry = next(cache.glob("*.mechanics"))
    good = entry.read_bytes()
    entry.write_bytes(damage(good))
    report = derive_model("toy", tmp_path / "out", parallel=False, cache=MechanicsCache(cache))
    assert report.mechanics.startswith("corrupt") and why in report.mechanics
    # stored again (equal content; a pickle's bytes depend on which equal objects are shared)
    assert entry.read_bytes() != damage(good) and MechanicsCache(cache).load(entry.stem)[1] == "hit"
    for name in FILES:
        assert (tmp_path / "out" / "toy" / name).read_bytes() == (warm / "out" / "toy" / name).read_bytes()
    assert derive_model("toy", tmp_path / "out", cache=MechanicsCache(cache)).mechanics == "hit"


def test_an_entry_under_another_key_is_not_used(warm, tmp_path):
    cache = tmp_path / "cache"
    shutil.copytree(warm / "cache", cache)
    entry = next(cache.glob("*.mechanics"))
    key = entry.stem
    entry.rename(cache / f"{'0' * len(key)}.mechanics")
    part, status = MechanicsCache(cache).load("0" * len(key))
    assert part is None and "another key" in status
    part, status = MechanicsCache(cache).load(key)
    assert part is None and status == "miss"


def test_the_cache_can_be_turned_off(tmp_path, monkeypatch):
    monkeypatch.setenv("DUALSTEER_DERIVE_CACHE", "off")
    cache = MechanicsCache()
    assert not cache.enabled and cache.load("0" * 32) == (None, "off")


def test_the_generated_files_hash_still_covers_the_circuits(tmp_path):
    """What the cache leaves out of its key, `dualsteer derive --check` still sees."""
    from dualsteer.derive import generate
    copy = _copy_of_derive(tmp_path)
    digest = generate.source_hash("toy", copy)
    circuit = copy / "circuits" / "toy" / "simple.toml"
    circuit.write_text(circuit.read_text().replace('line_b = ["P1.rod"]', 'line_b = ["P1.cap"]'))
    assert generate.source_hash("toy", copy) != digest
    digest = generate.source_hash("toy", copy)
    _append_code(copy / "hydraulics" / "network.py")
    assert generate.source_hash("toy", copy) != digest
