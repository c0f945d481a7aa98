"""Pipeline boundaries: derive/ never imports runtime/, runtime/ never imports SymPy."""
import ast
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def _imports(folder):
    for path in sorted((ROOT / folder).rglob("*.py")):
        tree = ast.parse(path.read_text())
        for node in ast.walk(tree):
            if isinstance(node, ast.Import):
                for a in node.names:
                    yield path, a.name
            elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
                yield path, node.module


def test_derive_never_imports_runtime():
    bad = [(p.name, m) for p, m in _imports("derive") if m.split(".")[0] == "runtime"]
    assert bad == []


def test_runtime_source_never_imports_sympy():
    bad = [(p.name, m) for p, m in _imports("runtime") if m.split(".")[0] == "sympy"]
    assert bad == []


def test_a_simulation_does_not_load_sympy():
    code = (
        "import sys\n"
        "from runtime.simulation import simulate\n"
        "r = simulate('scenarios/toy_lift.toml')\n"
        "r.write(sys.argv[1])\n"
        "import runtime.cli, runtime.plots\n"
        "assert 'sympy' not in sys.modules, sorted(m for m in sys.modules if 'sympy' in m)[:5]\n"
        "print('ok')\n")
    import tempfile
    with tempfile.TemporaryDirectory() as tmp:
        out = subprocess.run([sys.executable, "-c", code, tmp], cwd=ROOT, capture_output=True, text=True)
    assert out.returncode == 0, out.stderr[-2000:]
    assert out.stdout.strip().endswith("ok")
