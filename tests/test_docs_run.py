"""Every command and Python block of docs/terrain.md, docs/stability.md,
docs/hydraulics.md, docs/fmu.md, docs/model.md, docs/tyres.md and docs/driving.md runs as written; the circuit
diagrams in docs/hydraulics.md are the ones the circuit data draws today."""
import os
import re
import shlex
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
DOCS = {name: (ROOT / "docs" / name).read_text()
        for name in ("terrain.md", "stability.md", "hydraulics.md", "fmu.md", "model.md", "tyres.md",
                                     "driving.md")}


def commands(text):
    blocks = re.findall(r"```console\n(.*?)```", text, flags=re.S)
    return [line[2:].strip() for block in blocks for line in block.splitlines() if line.startswith("$ ")]


CASES = [(doc, c) for doc, text in DOCS.items() for c in commands(text)]
BLOCKS = [(doc, textwrap.dedent(b)) for doc, text in DOCS.items()      # a block in a list item is indented
          for b in re.findall(r"```python\n(.*?)```", text, flags=re.S)]


def test_the_docs_show_their_commands():
    assert {c.split()[1] for c in commands(DOCS["terrain.md"])} == {"simulate", "tipover"}
    assert {c.split()[1] for c in commands(DOCS["stability.md"])} == {"stability"}
    assert {c.split()[1] for c in commands(DOCS["hydraulics.md"])} == {"simulate", "-m"}
    assert {c.split()[1] for c in commands(DOCS["fmu.md"])} == {"export-fmu", "validate", "info"}
    assert {c.split()[1] for c in commands(DOCS["tyres.md"])} == {"tyre-fit"}
    assert {c.split()[1] for c in commands(DOCS["driving.md"])} == {"simulate", "turning", "headland"}


def test_the_circuit_diagrams_in_the_docs_are_current():
    from dualsteer.derive.hydraulics import diagram
    text = DOCS["hydraulics.md"]
    assert diagram.update(text) == text, "run: python -m dualsteer.derive.hydraulics.diagram --write docs/hydraulics.md"
    assert text.count("```mermaid") == len(diagram.SHIPPED)


@pytest.mark.slow
@pytest.mark.parametrize("doc, command", CASES)
def test_doc_command_runs(doc, command):
    args = shlex.split(command)
    args[0] = str(Path(sys.executable).parent / args[0])      # the dualsteer of this environment
    r = subprocess.run(args, cwd=ROOT, capture_output=True, text=True, timeout=1800)
    assert r.returncode == 0, f"{doc}: {command}: {r.stderr[-2000:]}"


@pytest.mark.slow
@pytest.mark.parametrize("doc, block", BLOCKS)
def test_doc_python_runs(doc, block):
    r = subprocess.run([sys.executable, "-c", block], cwd=ROOT, capture_output=True, text=True,
                       timeout=1800, env={**os.environ, "MPLBACKEND": "Agg"})
    assert r.returncode == 0, f"{doc}: {block}: {r.stderr[-2000:]}"
