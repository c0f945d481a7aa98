"""Pipeline boundaries: derive/ never imports runtime/; runtime/ never imports
SymPy or derive/ (not even lazily: the dispatcher of the command line lives in
the top-level package); nothing imports the stage folders by their bare names."""
import ast
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
PACKAGE_OF = {"derive": "dualsteer.derive", "runtime": "dualsteer.runtime",
              "generated": "dualsteer.generated", "studies": "dualsteer.studies",
              "calibration": "dualsteer.calibration", "export": "dualsteer.export", "tyres": "dualsteer.tyres",
              "driving": "dualsteer.driving", "estimation": "dualsteer.estimation", "explore": "dualsteer.explore",
              "dualsteer": "dualsteer"}
STAGES = ("derive", "runtime", "generated", "studies", "calibration", "export", "driving", "estimation", "explore")


def _module_of(path: Path) -> str:
    rel = path.relative_to(ROOT).with_suffix("")
    parts = list(rel.parts)
    if parts[0] in PACKAGE_OF:
        parts = PACKAGE_OF[parts[0]].split(".") + parts[1:]
    return ".".join(parts)


def _imports(folder, typing: bool = True):
    """(file, absolute module name) of every import in ``folder``, relative ones resolved;
    without ``typing``, not those under ``if TYPE_CHECKING:`` (only type checkers run them)."""
    for path in sorted((ROOT / folder).rglob("*.py")):
        tree = ast.parse(path.read_text())
        package = _module_of(path).split(".")
        if path.name != "__init__.py":
            package = package[:-1]
        skip = set() if typing else {id(n) for block in ast.walk(tree) if isinstance(block, ast.If)
                                     and ast.unparse(block.test) == "TYPE_CHECKING" for n in ast.walk(block)}
        for node in ast.walk(tree):
            if id(node) in skip:
                continue
            if isinstance(node, ast.Import):
                for a in node.names:
                    yield path, a.name
            elif isinstance(node, ast.ImportFrom):
                base = package[:len(package) - node.level + 1] if node.level else []
                module = ".".join(base + ([node.module] if node.module else []))
                yield path, module
                if not node.module:      # from . import x: x may be a module
                    for a in node.names:
                        yield path, f"{module}.{a.name}"


def _under(module: str, prefix: str) -> bool:
    return module == prefix or module.startswith(prefix + ".")


def test_tyres_build_on_the_runtime_one_way():
    """tyres/ (the tyre fitter) imports the runtime, never derive or SymPy; the runtime
    never imports it; derive imports only its formulas (magic_formula, which imports
    nothing: the same Magic Formula for SymPy and CasADi)."""
    back = [(p.name, m) for p, m in _imports("runtime") if _under(m, "dualsteer.tyres")]
    assert back == []
    bad = [(p.name, m) for p, m in _imports("tyres") if _under(m, "sympy") or _under(m, "dualsteer.derive")]
    assert bad == []
    from_derive = {m for _, m in _imports("derive") if _under(m, "dualsteer.tyres")}
    assert from_derive <= {"dualsteer.tyres", "dualsteer.tyres.magic_formula"}
    formula = ast.parse((ROOT / "tyres" / "magic_formula.py").read_text())
    assert {n.module for n in ast.walk(formula) if isinstance(n, ast.ImportFrom)} <= {"__future__", "types"}
    assert not any(isinstance(n, ast.Import) for n in ast.walk(formula))


def test_derive_never_imports_runtime():
    bad = [(p.name, m) for p, m in _imports("derive") if _under(m, "dualsteer.runtime")]
    assert bad == []


def test_runtime_never_imports_sympy_or_derive():
    bad = [(p.name, m) for p, m in _imports("runtime")
           if _under(m, "sympy") or _under(m, "dualsteer.derive")]
    assert bad == []


def test_studies_import_runtime_one_way():
    """studies/ builds on the runtime; the runtime (and derive) never import it,
    and a sweep never loads SymPy either."""
    for folder in ("runtime", "derive"):
        bad = [(p.name, m) for p, m in _imports(folder) if _under(m, "dualsteer.studies")]
        assert bad == [], folder
    bad = [(p.name, m) for p, m in _imports("studies") if _under(m, "sympy") or _under(m, "dualsteer.derive")]
    assert bad == []
    found = {m for _, m in _imports("studies")}
    assert "dualsteer.runtime.simulation" in found
def test_calibration_builds_on_the_runtime_one_way():
    """calibration/ imports the runtime (never derive or SymPy); the runtime never imports calibration/."""
    back = [(p.name, m) for p, m in _imports("runtime") if _under(m, "dualsteer.calibration")]
    assert back == []
    bad = [(p.name, m) for p, m in _imports("calibration")
           if _under(m, "sympy") or _under(m, "dualsteer.derive")]
    assert bad == []
    assert any(_under(m, "dualsteer.runtime") for _, m in _imports("calibration"))


def test_driving_builds_on_the_runtime_s_public_api_one_way():
    """driving/ imports the runtime through its public modules only (the rooms'
    packages, files, model, simulation, errors, the runtime's command module for
    the options of simulate), never derive or SymPy; nothing below the top-level
    package imports driving/."""
    for folder in ("runtime", "derive", "calibration", "studies", "export", "tyres"):
        back = [(p.name, m) for p, m in _imports(folder) if _under(m, "dualsteer.driving")]
        assert back == [], folder
    public = {"dualsteer.runtime", "dualsteer.runtime.solvers", "dualsteer.runtime.files",
              "dualsteer.runtime.viewing", "dualsteer.runtime.model", "dualsteer.runtime.simulation",
              "dualsteer.runtime.errors", "dualsteer.runtime.tipping", "dualsteer.runtime.cli"}
    found = [(p.name, m) for p, m in _imports("driving") if _under(m, "dualsteer.runtime")]
    assert found and all(m in public for _, m in found), [f for f in found if f[1] not in public]
    bad = [(p.name, m) for p, m in _imports("driving") if _under(m, "sympy") or _under(m, "dualsteer.derive")]
    assert bad == []


def test_estimation_builds_on_the_runtime_s_and_calibration_s_public_api_one_way():
    """estimation/ imports the runtime through its public modules (the rooms' packages, files,
    model, simulation, errors, tipping, interrupt, the runtime's command module for --force) and the
    calibration's sensors, measured data and parameter names, never derive or SymPy; nothing below the top-level
    package imports estimation/."""
    for folder in ("runtime", "derive", "calibration", "studies", "export", "tyres", "driving"):
        back = [(p.name, m) for p, m in _imports(folder) if _under(m, "dualsteer.estimation")]
        assert back == [], folder
    public = {"dualsteer.runtime", "dualsteer.runtime.solvers", "dualsteer.runtime.files",
              "dualsteer.runtime.viewing", "dualsteer.runtime.model", "dualsteer.runtime.simulation",
              "dualsteer.runtime.errors", "dualsteer.runtime.tipping", "dualsteer.runtime.interrupt",
              "dualsteer.runtime.cli",
              "dualsteer.calibration.sensors", "dualsteer.calibration.data", "dualsteer.calibration.parameters"}
    found = [(p.name, m) for p, m in _imports("estimation")
             if _under(m, "dualsteer.runtime") or _under(m, "dualsteer.calibration")]
    assert found and all(m in public for _, m in found), [f for f in found if f[1] not in public]
    bad = [(p.name, m) for p, m in _imports("estimation") if _under(m, "sympy") or _under(m, "dualsteer.derive")]
    assert bad == []


def test_explore_builds_on_the_runtime_s_public_api_one_way():
    """explore/ (the Jupyter app) imports the runtime through its public modules only
    (the rooms' packages, files, model, simulation, errors), never derive or SymPy;
    nothing below the top-level package imports explore/ (dualsteer/__init__ names it lazily)."""
    for folder in ("runtime", "derive", "calibration", "studies", "export", "tyres", "driving"):
        back = [(p.name, m) for p, m in _imports(folder) if _under(m, "dualsteer.explore")]
        assert back == [], folder
    public = {"dualsteer.runtime", "dualsteer.runtime.solvers", "dualsteer.runtime.files",
              "dualsteer.runtime.viewing", "dualsteer.runtime.model", "dualsteer.runtime.simulation",
              "dualsteer.runtime.errors"}
    found = [(p.name, m) for p, m in _imports("explore") if _under(m, "dualsteer.runtime")]
    assert found and all(m in public for _, m in found), [f for f in found if f[1] not in public]
    bad = [(p.name, m) for p, m in _imports("explore") if _under(m, "sympy") or _under(m, "dualsteer.derive")
           or _under(m, "dualsteer.driving") or _under(m, "dualsteer.studies")]
    assert bad == []


def test_export_builds_on_the_runtime_one_way():
    """export/ imports the runtime (never derive or SymPy); nothing below the top-level
    package imports export/."""
    for folder in ("runtime", "derive", "calibration", "studies"):
        back = [(p.name, m) for p, m in _imports(folder) if _under(m, "dualsteer.export")]
        assert back == [], folder
    bad = [(p.name, m) for p, m in _imports("export") if _under(m, "sympy") or _under(m, "dualsteer.derive")]
    assert bad == []
    assert any(_under(m, "dualsteer.runtime") for _, m in _imports("export"))


def test_relative_imports_resolve_as_expected():
    """The resolver above is right (or the two tests before it prove nothing)."""
    found = dict.fromkeys(m for p, m in _imports("runtime") if p.name == "simulation.py")
    assert "dualsteer.runtime.solvers" in found and "dualsteer.runtime.files" in found and "numpy" in found
    inside = dict.fromkeys(m for p, m in _imports("runtime") if p.name == "interface.py")
    assert "dualsteer.runtime.solvers.ida" in inside and "dualsteer.runtime.errors" in inside


def test_stage_folders_are_only_imported_through_dualsteer():
    """`import runtime` would load a second copy of the package next to
    `dualsteer.runtime` (two classes of every name); only the latter is installed."""
    bad = []
    for folder in ("derive", "runtime", "studies", "calibration", "export", "dualsteer", "tests", "validation",
                   "bench", "tools", "driving", "estimation", "explore"):
        bad += [(str(p.relative_to(ROOT)), m) for p, m in _imports(folder)
                if m.split(".")[0] in STAGES]
    assert bad == []


def test_a_simulation_does_not_load_sympy():
    code = (
        "import sys\n"
        "import dualsteer as ds\n"
        "r = ds.simulate('toy_lift')\n"
        "r.write(sys.argv[1])\n"
        "import dualsteer.runtime.cli, dualsteer.runtime.viewing.plots, dualsteer.cli\n"
        "assert 'sympy' not in sys.modules, sorted(m for m in sys.modules if 'sympy' in m)[:5]\n"
        "assert 'dualsteer.derive' not in sys.modules\n"
        "print('ok')\n")
    import tempfile
    with tempfile.TemporaryDirectory() as tmp:
        out = subprocess.run([sys.executable, "-c", code, tmp], cwd=ROOT, capture_output=True, text=True)
    assert out.returncode == 0, out.stderr[-2000:]
    assert out.stdout.strip().endswith("ok")


def test_import_dualsteer_is_cheap():
    """The public API is imported on first use: `import dualsteer` loads none of the heavy libraries."""
    code = ("import sys, dualsteer\n"
            "heavy = [m for m in ('numba', 'sympy', 'casadi', 'matplotlib', 'numpy') if m in sys.modules]\n"
            "print(heavy)\n")
    out = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True)
    assert out.returncode == 0, out.stderr[-2000:]
    assert out.stdout.strip() == "[]"


# Rooms: subpackages with a public API in their __init__.  Code outside a room imports
# the room's package, never one of its modules (the tests may look inside).
ROOMS = ("dualsteer.runtime.solvers", "dualsteer.runtime.files", "dualsteer.runtime.viewing", "dualsteer.studies.sweep",
         "dualsteer.studies.stability", "dualsteer.studies.equilibrium")
PACKAGE_CODE = ("derive", "runtime", "studies", "calibration", "export", "dualsteer", "bench", "validation",
                "tools", "driving", "estimation", "explore")


def _room_of(module: str) -> str | None:
    return next((r for r in ROOMS if _under(module, r)), None)


def test_rooms_are_entered_through_their_public_api():
    bad = []
    for folder in PACKAGE_CODE:
        for path, module in _imports(folder, typing=False):     # dualsteer/__init__.py types the public API
            room = _room_of(module)
            if room and module != room and _room_of(_module_of(path)) != room:
                bad.append((str(path.relative_to(ROOT)), module))
    assert bad == []


def test_every_public_name_of_a_room_resolves():
    """A room's lazy API names only what its modules define (a typo would fail on first use)."""
    import importlib
    for room in ROOMS:
        package = importlib.import_module(room)
        for name in package.__all__:
            assert getattr(package, name) is not None, (room, name)


SOLVER_INTERNALS = ("casadi_c", "casadi_fwd", "casadi_points", "idas", "idas_call", "ida", "initial", "integrate",
                    "backends", "semi_explicit", "sensitivities", "budget", "events", "problem", "solution",
                    "interface")


def test_nothing_outside_the_solver_layer_imports_its_internals():
    """The solver layer is entered through ``dualsteer.runtime.solvers`` only
    (package code: runtime, calibration, studies, bench, validation, tools; the
    tests may look inside): no import of one of its modules, by any spelling."""
    internal = {f"dualsteer.runtime.solvers.{m}" for m in SOLVER_INTERNALS}
    bad = []
    for folder in PACKAGE_CODE:
        for path, module in _imports(folder):
            inside = _under(_module_of(path), "dualsteer.runtime.solvers")
            if not inside and any(_under(module, m) for m in internal):
                bad.append((str(path.relative_to(ROOT)), module))
    assert bad == []
    # and the resolver sees such an import where there is one
    found = {m for p, m in _imports("runtime") if p.name == "problem.py"}
    assert "dualsteer.runtime.solvers.initial" in found and "dualsteer.runtime.solvers.backends" in found


def test_no_source_outside_the_solver_layer_names_its_modules_in_an_import():
    """The same by text (an import inside a string, exec, importlib): no line of
    package code outside runtime/solvers imports a solver module by name."""
    import re
    names = "|".join(SOLVER_INTERNALS)
    pattern = re.compile(rf"(import|from)\s+[\w.]*solvers[\w.]*\.({names})\b|solvers\s+import\s+.*\b({names})\b")
    bad = []
    for folder in PACKAGE_CODE:
        for path in sorted((ROOT / folder).rglob("*.py")):
            if _under(_module_of(path), "dualsteer.runtime.solvers"):
                continue
            for k, line in enumerate(path.read_text().splitlines(), 1):
                if pattern.search(line):
                    bad.append(f"{path.relative_to(ROOT)}:{k}: {line.strip()}")
    assert bad == []
    assert pattern.search("from dualsteer.runtime.solvers import casadi_c, idas")
    assert pattern.search("from .solvers.integrate import integrate_ida")
    assert not pattern.search("from dualsteer.runtime.solvers import prepare, solver")
