"""The source hash of the generated files (derive/sources.py, generate.source_hash):
a docstring or comment edit leaves it (and generated/) alone, a code edit of a
module the derivation uses changes it, a module it does not use does not count,
and `dualsteer derive --check` still fails on stale files."""
import ast
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from dualsteer.derive import generate, sources

ROOT = Path(__file__).resolve().parent.parent


@pytest.fixture
def copy(tmp_path) -> Path:
    """A copy of derive/ to edit (the hash of a copy equals the original's), with the
    modules outside it that a derivation runs (sources.SHARED) beside it."""
    folder = tmp_path / "derive"
    shutil.copytree(ROOT / "derive", folder, ignore=shutil.ignore_patterns("__pycache__"))
    for parts in sources.SHARED.values():
        (tmp_path.joinpath(*parts)).parent.mkdir(parents=True, exist_ok=True)
        shutil.copy(ROOT.joinpath(*parts), tmp_path.joinpath(*parts))
    return folder


def _edit(path: Path, old: str, new: str) -> None:
    text = path.read_text()
    assert old in text, (path, old)
    path.write_text(text.replace(old, new, 1))


def test_a_copy_hashes_as_the_original(copy):
    for model in ("tractor", "toy"):
        assert generate.source_hash(model, copy) == generate.source_hash(model)


def test_docstrings_and_comments_do_not_count(copy):
    before = {m: generate.source_hash(m, copy) for m in ("tractor", "toy")}
    _edit(copy / "tyres.py", '"""Add wheel ``name``', '"""Add (an edited docstring) wheel ``name``')
    _edit(copy / "formulation.py", "# Kane's equations of the tree.", "# Kane's equations of the tree (edited).")
    _edit(copy / "kane.py", "def kane_tree(", "# a new comment\ndef kane_tree(")
    _edit(copy / "circuits" / "tractor" / "simple.toml", "# The seed's simple circuit", "# The simple circuit")
    assert {m: generate.source_hash(m, copy) for m in before} == before


def test_code_edits_count_where_the_derivation_uses_them(copy):
    before = {m: generate.source_hash(m, copy) for m in ("tractor", "toy")}
    _edit(copy / "tyres.py", "DEFLECTION_ATOL = 1e-5", "DEFLECTION_ATOL = 2e-5")
    after = {m: generate.source_hash(m, copy) for m in before}
    assert after["tractor"] != before["tractor"] and after["toy"] == before["toy"]   # the toy has no tyres
    _edit(copy / "formulation.py", '"a_dep": 1.0,', '"a_dep": 2.0,')
    assert all(generate.source_hash(m, copy) != after[m] for m in before)


def test_the_shared_magic_formula_counts(copy):
    """tyres/magic_formula.py (the MF 6.1 formulas derive/mf61.py runs) counts like a derive module."""
    before = generate.source_hash("tractor_mf61", copy)
    _edit(copy.parent / "tyres" / "magic_formula.py", "AMU = 10", "AMU = 11")
    assert generate.source_hash("tractor_mf61", copy) != before


def test_the_straight_line_lowering_counts_byte_for_byte(copy):
    """Its text is copied into every generated numba module: even a comment counts."""
    before = generate.source_hash("toy", copy)
    path = copy / "emit" / "straight_line.py"
    path.write_text(path.read_text() + "\n# a comment that lands in generated/\n")
    assert generate.source_hash("toy", copy) != before


def test_modules_the_derivation_does_not_use_do_not_count(copy):
    used = {p.relative_to(copy.parent).as_posix().removeprefix("derive/") for p in
            sources.used([copy / "generate.py", copy / "tractor.py"], copy)}
    assert {"formulation.py", "tyres.py", "emit/straight_line.py", "hydraulics/network.py",
            "tyres/magic_formula.py"} <= used
    assert not {"cli.py", "chain.py", "models.py", "hydraulics/diagram.py", "toy.py"} & used
    before = {m: generate.source_hash(m, copy) for m in ("tractor", "toy")}
    for name in ("cli.py", "chain.py", "hydraulics/diagram.py"):
        (copy / name).write_text((copy / name).read_text() + "\nCHANGED = 1\n")
    _edit(copy / "toy.py", 'asm.add_output("theta"', 'asm.add_output("theta_renamed"')
    assert generate.source_hash("tractor", copy) == before["tractor"]
    assert generate.source_hash("toy", copy) != before["toy"]


def test_no_derive_module_reads_a_docstring():
    """A docstring that reached the output would escape the hash."""
    found = []
    for path in sorted((ROOT / "derive").rglob("*.py")):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.Name) and node.id == "__doc__" or \
                    isinstance(node, ast.Attribute) and node.attr == "__doc__":
                found.append(path.name)
    assert found == []


def test_derive_check_still_fails_when_generated_is_stale(tmp_path):
    out = tmp_path / "generated"
    shutil.copytree(ROOT / "generated" / "toy", out / "toy", ignore=shutil.ignore_patterns("__pycache__"))
    check = [sys.executable, "-m", "dualsteer", "derive", "--check", "--model", "toy", "--out", str(out)]
    assert subprocess.run(check, cwd=ROOT, capture_output=True).returncode == 0
    numba = out / "toy" / "numba_model.py"
    first, rest = numba.read_text().split("\n", 1)
    numba.write_text(first.replace("source-hash=", "source-hash=0") + "\n" + rest)
    r = subprocess.run(check, cwd=ROOT, capture_output=True, text=True)
    assert r.returncode == 1 and "numba_model.py: made from other sources" in r.stderr
