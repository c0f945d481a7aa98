"""runtime/description.py and `dualsteer describe`: the model's equations read from
generated/<model>/equations.json without SymPy, as Markdown, HTML for Jupyter and
a sparsity picture; docs/equations.md is what describe writes; bad input is one line."""
import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from dualsteer.runtime.description import Description, read_description
from dualsteer.runtime.errors import InputError
from dualsteer.runtime.model import Model

ROOT = Path(__file__).resolve().parent.parent


def _describe(*argv, cwd=ROOT):
    return subprocess.run([sys.executable, "-m", "dualsteer", "describe", *argv], cwd=cwd,
                          capture_output=True, text=True)


def test_a_model_by_name_describes_itself():
    d = Model("toy").describe()
    assert isinstance(d, Description) and d.model == "toy"
    eq = json.loads((ROOT / "generated" / "toy" / "equations.json").read_text())
    assert d.laws == eq["laws"] and len(d.states) == Model.load("toy").n
    assert d.sparsity.shape == (len(d.states),) * 2 and d.sparsity.sum() == eq["sparsity"]["nonzeros"]


def test_the_markdown_has_every_table_and_law():
    d = Model("tractor").describe()
    md = d.to_markdown()
    for heading in ("## Bodies", "## Joints", "## Loops", "## Force elements", "## States",
                    "## The iteration matrix", "## Operation counts"):
        assert heading in md
    assert md.count("\n### ") == len(d.laws) + 1          # and the smooth functions
    assert all(law["latex"] in md for law in d.laws)
    assert all(f"`{b['name']}`" in md for b in d.bodies)
    state_rows = [line for line in md.split("## States", 1)[1].split("##", 1)[0].splitlines() if line.startswith("| ")]
    assert len(state_rows) == 1 + len(d.states)                # the head and a row per state
    assert md == Model("tractor").describe().to_markdown()   # deterministic


def test_jupyter_gets_html_and_markdown():
    d = Model("toy").describe()
    page = d._repr_html_()
    # bodies, joints, loops, a table per law, states, operations
    assert page.count("<table>") == page.count("</table>") == 3 + len(d.laws) + 2
    assert page.count("<div>$$") == len(d.laws) + len(d.data["functions"])
    assert "<h1>" in page and "&gt;" in page and "<code>P1</code>" in page
    assert d._repr_markdown_().startswith("# The equations of model `toy`")


def test_the_sparsity_picture_is_a_png_of_the_pattern():
    png = Model("toy").describe().sparsity_png()
    assert png[:8] == b"\x89PNG\r\n\x1a\n" and len(png) > 2000


def test_reading_a_description_imports_neither_sympy_nor_matplotlib():
    code = ("import sys, dualsteer as ds\n"
            "d = ds.Model('tractor').describe(); d.to_markdown(); d._repr_html_()\n"
            "print(sorted(m for m in ('sympy', 'matplotlib') if m in sys.modules))\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT, check=True)
    assert out.stdout.strip() == "[]"


def test_docs_equations_md_is_what_describe_writes():
    text = (ROOT / "docs" / "equations.md").read_text()
    assert text == Model("tractor").describe().to_markdown(), \
        "docs/equations.md is stale: run `dualsteer describe tractor --out docs/equations.md`"


def test_a_missing_or_stale_equations_file_is_one_line(tmp_path):
    model = Model.load("toy")
    with pytest.raises(InputError, match="missing; run `dualsteer derive --model toy`"):
        read_description("toy", tmp_path, model.manifest)
    data = json.loads((model.folder / "equations.json").read_text())
    (tmp_path / "equations.json").write_text(json.dumps({**data, "source_hash": "x"}))
    with pytest.raises(InputError, match="other sources") as e:
        read_description("toy", tmp_path, model.manifest)
    assert len(str(e.value).splitlines()) == 1
    (tmp_path / "equations.json").write_text("{")
    with pytest.raises(InputError, match="not readable JSON"):
        read_description("toy", tmp_path, model.manifest)


def test_describe_prints_or_writes_markdown(tmp_path):
    printed = _describe("toy")
    assert printed.returncode == 0, printed.stderr
    assert printed.stdout == Model("toy").describe().to_markdown()
    out = tmp_path / "sub" / "toy.md"
    png = tmp_path / "toy.png"
    written = _describe("toy", "--out", str(out), "--sparsity", str(png))
    assert written.returncode == 0, written.stderr
    assert out.read_text() == Model("toy").describe().to_markdown()
    assert png.read_bytes()[:4] == b"\x89PNG"
    assert sorted(p.name for p in tmp_path.rglob("*")) == ["sub", "toy.md", "toy.png"]   # no temporary left


def test_describe_check_fails_on_a_stale_file(tmp_path):
    ok = _describe("tractor", "--check", "docs/equations.md")
    assert ok.returncode == 0, ok.stderr
    stale = tmp_path / "equations.md"
    stale.write_text((ROOT / "docs" / "equations.md").read_text() + "\nedited\n")
    bad = _describe("tractor", "--check", str(stale))
    assert bad.returncode == 1 and "stale" in bad.stderr
    assert stale.read_text().endswith("edited\n")             # --check writes nothing


@pytest.mark.parametrize("argv, fragment", [
    (["nosuch"], "unknown model 'nosuch': allowed "),
    (["toy", "--out", "{tmp}/afile/x.md"], "is a file, not a folder"),
    (["toy", "--out", "{tmp}"], "is a folder, not a file"),
    (["toy", "--sparsity", "{tmp}/x.txt"], "a .png file"),
    (["toy", "--check", "{tmp}/none.md"], "not an existing file"),
])
def test_bad_input_is_one_line(tmp_path, argv, fragment):
    (tmp_path / "afile").write_text("a file\n")
    r = _describe(*[a.replace("{tmp}", str(tmp_path)) for a in argv])
    assert r.returncode == 2, r.stderr
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("dualsteer: error: ") and fragment in lines[0], r.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["afile"]


@pytest.mark.skipif(os.geteuid() == 0, reason="root writes into read-only folders")
def test_an_unwritable_out_is_one_line(tmp_path):
    locked = tmp_path / "locked"
    locked.mkdir()
    locked.chmod(0o500)
    try:
        r = _describe("toy", "--out", str(locked / "x.md"))
    finally:
        locked.chmod(0o700)
    assert r.returncode == 2 and len(r.stderr.strip().splitlines()) == 1 and "permission denied" in r.stderr


def test_the_sparsity_matrix_matches_the_file():
    d = Model("toy").describe()
    pattern = d.data["sparsity"]["pattern"]
    assert all(np.flatnonzero(d.sparsity[i]).tolist() == sorted(row) for i, row in enumerate(pattern))


def _section():
    text = (ROOT / "docs" / "visualisation.md").read_text()
    return text.split("## The model on screen", 1)[1].split("\n## ", 1)[0]


def test_the_docs_section_runs_as_written():
    import re
    import shlex
    section = _section()
    commands = [line[2:] for block in re.findall(r"```console\n(.*?)```", section, flags=re.S)
                for line in block.splitlines() if line.startswith("$ ")]
    blocks = re.findall(r"```python\n(.*?)```", section, flags=re.S)
    assert len(commands) == 3 and len(blocks) == 1
    for command in commands:
        args = shlex.split(command)
        args[0] = str(Path(sys.executable).parent / "dualsteer")
        r = subprocess.run(args, cwd=ROOT, capture_output=True, text=True, timeout=600)
        assert r.returncode == 0, f"{command}: {r.stderr[-2000:]}"
    r = subprocess.run([sys.executable, "-c", blocks[0]], cwd=ROOT, capture_output=True, text=True, timeout=600,
                       env={**os.environ, "MPLBACKEND": "Agg"})
    assert r.returncode == 0, r.stderr[-2000:]
