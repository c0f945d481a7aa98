"""What a model's generated files are made from, hashed so that only what can
change them counts (generate.source_hash, mechanics_cache.mechanics_key).

* Python sources count by their syntax tree with the docstrings taken out
  (comments are not in the tree; line numbers are left out of it), so that
  editing a docstring or a comment does not make generated/ stale.  The files
  whose text a module copies into the generated modules (:data:`READS`: the
  straight-line lowering, read by the numba emitter) count byte for byte
  wherever the module that reads them counts.
* TOML files count by their parsed content (comments and layout dropped).
* Only the modules a derivation uses count: those reachable by imports from
  the roots given (derive.generate for the whole model, derive.mechanics_part
  for its mechanics) and from the model's builder, never derive/models.py
  (its specs count as data), this module, the command line, the circuit
  diagrams or the benchmark's chain.

No derive module may read a docstring at run time (``__doc__``): that would
let a docstring change the output unseen (tests/test_source_hash.py checks it).
"""
from __future__ import annotations

import ast
import hashlib
import json
import sys
import tomllib
from pathlib import Path

DERIVE_DIR = Path(__file__).resolve().parent
READS = {"emit/numba_module.py": ("emit/straight_line.py",)}   # module -> files it copies as text
VERBATIM = tuple(f for files in READS.values() for f in files)
# the registry (its specs are hashed as data) and this module (a change of how the hash is
# formed changes the hashes by itself, or not at all)
NOT_SOURCES = ("models.py", "sources.py")
# modules outside derive/ whose code a derivation runs (they import nothing): they count like
# derive's; the file relative to the folder that holds derive/
SHARED = {"dualsteer.tyres.magic_formula": ("tyres", "magic_formula.py")}


_CACHE: dict = {}       # (what, path, root, mtime, size) -> result: each file is parsed once per process


def _cached(what: str, path: Path, root: Path, compute):
    st = path.stat()
    key = (what, path, root, st.st_mtime_ns, st.st_size)
    if key not in _CACHE:
        _CACHE[key] = compute()
    return _CACHE[key]


def _without_docstrings(tree: ast.AST) -> ast.AST:
    for node in ast.walk(tree):
        if isinstance(node, (ast.Module, ast.ClassDef, ast.FunctionDef, ast.AsyncFunctionDef)):
            body = node.body
            if body and isinstance(body[0], ast.Expr) and isinstance(body[0].value, ast.Constant) \
                    and isinstance(body[0].value.value, str):
                node.body = body[1:] or [ast.Pass()]
    return tree


def normalised(path: Path, root: Path = DERIVE_DIR) -> bytes:
    """What of a source file counts: see the module docstring."""
    text = path.read_bytes()
    rel = path.relative_to(root).as_posix() if path.is_relative_to(root) else None
    if path.suffix == ".toml":
        return json.dumps(tomllib.loads(text.decode()), sort_keys=True).encode()
    if rel in VERBATIM:
        return text
    tree = _without_docstrings(ast.parse(text, filename=str(path)))
    return ast.dump(tree, annotate_fields=False, include_attributes=False).encode()


def _module_file(root: Path, parts: list[str]) -> Path | None:
    """The file of module ``parts`` (relative to ``root``): a module or a package's __init__."""
    base = root.joinpath(*parts) if parts else root
    for candidate in (base.with_suffix(".py") if parts else None, base / "__init__.py"):
        if candidate is not None and candidate.is_file():
            return candidate
    return None


def _in_derive(module: str) -> bool:
    return module == "dualsteer.derive" or module.startswith("dualsteer.derive.")


def imports(path: Path, root: Path = DERIVE_DIR) -> list[Path]:
    """The files under ``root`` that ``path`` imports: its relative imports (for a
    file under ``root``) and its absolute imports of ``dualsteer.derive``."""
    return _cached("imports", path, root, lambda: _imports(path, root))


def _imports(path: Path, root: Path) -> list[Path]:
    package = list(path.relative_to(root).parts[:-1]) if path.is_relative_to(root) else None
    out = []
    for node in ast.walk(ast.parse(path.read_bytes(), filename=str(path))):
        if isinstance(node, ast.ImportFrom) and not node.level and node.module:
            shared = [root.parent.joinpath(*SHARED[m]) for m in (node.module, *(f"{node.module}.{a.name}"
                                                                                 for a in node.names)) if m in SHARED]
            out += [f for f in shared if f.is_file()]
        if isinstance(node, ast.ImportFrom):
            if node.level:
                if package is None:
                    continue
                parts = package[:len(package) - node.level + 1] + (node.module.split(".") if node.module else [])
            elif node.module and _in_derive(node.module):
                parts = node.module.split(".")[2:]
            else:
                continue
            candidates = [parts] + [parts + [a.name] for a in node.names]      # from . import module
        elif isinstance(node, ast.Import):
            candidates = [a.name.split(".")[2:] for a in node.names if _in_derive(a.name)]
        else:
            continue
        out += [f for c in candidates if (f := _module_file(root, c)) is not None]
    return out


def used(roots: list[Path], root: Path = DERIVE_DIR, excluded=()) -> list[Path]:
    """Every file reachable from ``roots`` by imports (sorted, files under ``root``
    first), with the package __init__ files on the way; the ``excluded`` folders
    of ``root`` and :data:`NOT_SOURCES` left out.  A root outside ``root`` (a
    builder defined elsewhere) counts with the derive modules it imports."""
    def skip(p: Path) -> bool:
        if not p.is_relative_to(root):
            return False
        rel = p.relative_to(root)
        return rel.as_posix() in NOT_SOURCES or (len(rel.parts) > 1 and rel.parts[0] in excluded)

    seen: set[Path] = set()
    todo = [p for p in roots if not skip(p)]
    while todo:
        path = todo.pop()
        if path in seen:
            continue
        seen.add(path)
        if path.is_relative_to(root):
            rel = path.relative_to(root)
            todo += [init for k in range(len(rel.parts))          # the packages it lives in
                     if (init := root.joinpath(*rel.parts[:k], "__init__.py")).is_file() and not skip(init)]
        todo += [p for p in imports(path, root) if p not in seen and not skip(p)]
        if path.is_relative_to(root):
            todo += [root / f for f in READS.get(path.relative_to(root).as_posix(), ()) if root / f not in seen]
    return sorted(seen, key=lambda p: (not p.is_relative_to(root), str(p)))


def function_file(fn, root: Path = DERIVE_DIR) -> Path:
    """The file that defines ``fn`` (a builder stage), under ``root`` where it is a
    derive module (so that a copy of derive/ can be hashed), else where it is."""
    name = fn.__module__
    if name.startswith("dualsteer.derive."):
        found = _module_file(root, name.split(".")[2:])
        if found:
            return found
    return Path(sys.modules[name].__file__).resolve()


def digest(h, paths: list[Path], root: Path = DERIVE_DIR) -> None:
    """Feed ``paths`` (their names and what counts of them) into the hash ``h``."""
    for path in paths:
        name = path.relative_to(root).as_posix() if path.is_relative_to(root) else \
            path.relative_to(root.parent).as_posix() if path.is_relative_to(root.parent) else str(path)   # SHARED
        h.update(name.encode() + b"\0")
        h.update(_cached("digest", path, root, lambda: hashlib.sha256(normalised(path, root)).digest()))  # noqa: B023
