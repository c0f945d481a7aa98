"""Compiling an FMU's C sources with the system C compiler and packing the
``.fmu`` archive.

The model functions (``ds_model.c``, about 2 MB of C for the tractor, 30-40 s
at -O2) do not depend on the parameter values or the chosen variables, so
their object file is kept by content hash in the model's
``generated/<model>/__pycache__`` (next to numba's and CasADi's caches); the
small sources are compiled for every export."""
from __future__ import annotations

import hashlib
import os
import shutil
import subprocess
import sysconfig
import tempfile
import zipfile
from importlib import resources
from pathlib import Path

from .csource import MODEL_SOURCE

CFLAGS = ("-O2", "-fPIC", "-fvisibility=hidden", "-std=c99")
LINK = ("-shared", "-fvisibility=hidden")
PLATFORM = "linux-x86_64"
BINARY_FOLDER = "binaries/linux64"


class BuildError(RuntimeError):
    """The C compiler failed (one line: the compiler's first error message)."""


def compiler() -> str | None:
    """The C compiler: ``$CC``, else cc, gcc, clang on the PATH (the runtime's choice for
    CasADi's C); None if there is none."""
    from dualsteer.runtime.solvers import c_compiler

    return c_compiler()


def platform_supported() -> bool:
    return sysconfig.get_platform() == PLATFORM


def _run(cc: str, args: list[str], cwd: Path) -> None:
    done = subprocess.run([cc, *args], cwd=cwd, capture_output=True, text=True)
    if done.returncode != 0:
        lines = [ln for ln in done.stderr.strip().splitlines() if ln.strip()]
        errors = [ln for ln in lines if "error" in ln.lower()] or lines
        raise BuildError(f"{Path(cc).name} failed: {errors[0] if errors else 'exit ' + str(done.returncode)}")


def _cache_dir(model_name: str) -> Path:
    return Path(str(resources.files(f"dualsteer.generated.{model_name}"))) / "__pycache__"


def model_object(model_name: str, sources: Path, cc: str) -> Path:
    """The object file of ``sources/ds_model.c``: from the cache when its content and the
    compiler are the same, else compiled (and kept, replacing older ones of the model)."""
    text = (sources / MODEL_SOURCE).read_bytes() + (sources / "ds_model.h").read_bytes()
    key = hashlib.sha256(text + "|".join((cc, *CFLAGS)).encode()).hexdigest()[:16]
    folder = _cache_dir(model_name)
    cached = folder / f"fmu_{model_name}_{key}.o"
    if cached.exists():
        return cached
    obj = sources.parent / "ds_model.o"
    _run(cc, [*CFLAGS, "-c", str(sources / MODEL_SOURCE), "-o", str(obj)], sources)
    try:
        folder.mkdir(parents=True, exist_ok=True)
        partial = folder / f".{cached.name}.{os.getpid()}"
        shutil.copyfile(obj, partial)
        os.replace(partial, cached)
        for old in folder.glob(f"fmu_{model_name}_*.o"):
            if old != cached:
                old.unlink(missing_ok=True)
    except OSError:                      # a read-only installation: no cache, the object of this build
        return obj
    return cached


def compile_binary(model_name: str, sources: Path, c_files: list[str], identifier: str, cc: str) -> Path:
    """The shared library ``<identifier>.so`` from the sources (in ``sources``' parent folder)."""
    build = sources.parent
    objects = [model_object(model_name, sources, cc)]
    for name in c_files:
        if name == MODEL_SOURCE:
            continue
        obj = build / (Path(name).stem + ".o")
        _run(cc, [*CFLAGS, "-c", str(sources / name), "-o", str(obj)], sources)
        objects.append(obj)
    binary = build / f"{identifier}.so"
    _run(cc, [*LINK, *map(str, objects), "-o", str(binary), "-lm"], build)
    return binary


def pack(out: Path, model_description: bytes, binary: Path, identifier: str, sources: Path,
         documents: dict[str, str]) -> Path:
    """Write the archive to ``out`` atomically (``out.tmp`` renamed into place)."""
    partial = out.with_name(out.name + ".tmp")
    try:
        with zipfile.ZipFile(partial, "w", zipfile.ZIP_DEFLATED) as zf:
            zf.writestr("modelDescription.xml", model_description)
            zf.write(binary, f"{BINARY_FOLDER}/{identifier}.so")
            for path in sorted(sources.iterdir()):
                zf.write(path, f"sources/{path.name}")
            for name, text in documents.items():
                zf.writestr(f"documentation/{name}", text)
        os.replace(partial, out)
    finally:
        partial.unlink(missing_ok=True)
    return out


def build_folder(near: Path):
    """A temporary folder for a build, next to the output where possible."""
    try:
        return tempfile.TemporaryDirectory(prefix=".dualsteer-fmu-", dir=Path(near).resolve())
    except OSError:
        return tempfile.TemporaryDirectory(prefix="dualsteer-fmu-")
