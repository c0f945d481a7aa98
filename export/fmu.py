"""``export_fmu``: a generated model and a parameter set as an FMI 2.0
co-simulation FMU for linux-x86_64 (docs/fmu.md)."""
from __future__ import annotations

import hashlib
import html
import time
import uuid
import zipfile
from dataclasses import dataclass
from pathlib import Path

from dualsteer.runtime.errors import InputError
from dualsteer.runtime.files import ParameterSet, load_parameters
from dualsteer.runtime.model import Model
from dualsteer.runtime.simulation import default_parameters

from dualsteer import __version__

from . import build, csource
from .model_description import model_description
from .variables import FmuVariables


class ExportError(InputError):
    """Bad input to the export (one line: the option, what is allowed)."""


@dataclass
class ExportedFmu:
    path: Path
    variables: FmuVariables
    identifier: str
    guid: str
    seconds: float

    def summary(self) -> str:
        v = self.variables
        n_par = sum(1 for x in v.real if x.causality == "parameter") + len(v.boolean)
        return (f"{self.path}: FMI 2.0 co-simulation FMU of model {v.model.name} for {build.PLATFORM} "
                f"({len(v.inputs)} inputs, {len(v.outputs)} outputs, {n_par} parameters and start values; "
                f"built in {self.seconds:.1f} s)")


def is_fmu(path: Path) -> bool:
    """A zip archive holding a modelDescription.xml (what this command writes)."""
    try:
        with zipfile.ZipFile(path) as zf:
            return "modelDescription.xml" in zf.namelist()
    except (OSError, zipfile.BadZipFile):
        return False


def check_output(out: Path, force: bool) -> Path:
    """The output file: NAME.fmu, not a folder; an existing file that is not an FMU only with force."""
    out = Path(out)
    if out.is_dir():
        raise ExportError(f"--out: {out} is a folder; give a file name NAME.fmu")
    if out.suffix != ".fmu":
        raise ExportError(f"--out: {out} must end with .fmu (the FMU's file name)")
    if out.exists() and not force and not is_fmu(out):
        raise ExportError(f"--out: {out} exists and is not an FMU; --force replaces it")
    if not out.parent.exists():
        try:
            out.parent.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise ExportError(f"--out: cannot create the folder {out.parent} ({exc.strerror})") from None
    return out


def _provenance(model: Model, params: ParameterSet) -> str:
    where = ", ".join(params.layers) if params.layers else (str(params.path) if params.path else "<parameters>")
    text = f"dualsteer model {model.name}: {model.manifest['description']}. Parameters from {where}"
    if params.description:
        text += f" ({params.description})"
    return (text + f". Exported by dualsteer {__version__} (model source hash {model.manifest['source_hash']}); "
            "inputs interpolated linearly between communication points when their derivatives are given.")


def _guid(v: FmuVariables, description: str) -> str:
    digest = hashlib.sha256()
    digest.update(csource.fixed_text())
    digest.update(description.encode())
    for x in v.real + v.boolean:
        digest.update(f"{x.name}|{x.vr}|{x.causality}|{x.variability}|{x.start!r}|{x.unit}\n".encode())
    return "{" + str(uuid.UUID(bytes=digest.digest()[:16])) + "}"


def _documentation(v: FmuVariables, description: str) -> dict[str, str]:
    rows = "\n".join(f"<tr><td>{html.escape(x.name)}</td><td>{x.causality}</td><td>{html.escape(x.unit or '')}"
                     f"</td><td>{html.escape(x.description)}</td></tr>" for x in v.real + v.boolean
                     if x.causality != "parameter" or x.role[0] != "parameter")
    page = (f"<!DOCTYPE html><html><head><meta charset='utf-8'><title>dualsteer {v.model.name}</title></head>"
            f"<body><h1>dualsteer model {html.escape(v.model.name)}</h1><p>{html.escape(description)}</p>"
            "<p>Every model parameter is a tunable parameter named by its parameter-file key; see "
            "modelDescription.xml. Licences: licenses/.</p>"
            f"<table><tr><th>name</th><th>causality</th><th>unit</th><th>description</th></tr>{rows}</table>"
            "</body></html>\n")
    return {"index.html": page, "licenses/fmi2-headers.txt": csource.fmi_license()}


def export_fmu(model: str | Model, params: ParameterSet | str | Path | None = None, inputs=None, outputs=None,
               out: str | Path | None = None, force: bool = False, notice=None) -> ExportedFmu:
    """Build the FMU of ``model`` (a name or :class:`Model`) with the parameter set
    ``params`` (a :class:`ParameterSet`, a file or a bundled set; default: the
    model's) as ``out`` (NAME.fmu; default results/fmu/<model>.fmu).  ``inputs``: the
    model inputs that become FMU inputs (default all; the others are held constant,
    as tunable parameters ``inputs.<name>``); ``outputs``: trajectory channels
    (default: positions, yaw, articulation, steer angles, pressures, wheel loads).
    An existing file that is not an FMU is replaced only with ``force``; ``notice(text)``, if
    given, is called once the input is checked, before the compiler runs.  Bad input
    raises :class:`ExportError` (or the loaders' InputError) before anything is
    written; the file appears complete or not at all."""
    tic = time.perf_counter()
    if not isinstance(model, Model):
        model = Model.load(model)
    if isinstance(params, ParameterSet):
        params = params.for_model(model)
    else:
        params = load_parameters(params or default_parameters(model), model)
    v = FmuVariables.build(model, params, inputs, outputs, error=ExportError)
    out = check_output(Path(out) if out else Path("results") / "fmu" / f"{model.name}.fmu", force)
    if not build.platform_supported():
        raise ExportError(f"export-fmu builds for {build.PLATFORM} only; this machine is "
                          f"{build.sysconfig.get_platform()}")
    cc = build.compiler()
    if cc is None:
        raise ExportError("export-fmu needs a C compiler: none found (set CC, or install cc/gcc)")
    identifier = f"dualsteer_{model.name}"
    description = _provenance(model, params)
    guid = _guid(v, description)
    if notice is not None:
        notice(f"building the FMU of model {model.name} (compiling its C code takes about a minute the first "
               "time, a few seconds after) ...")
    with build.build_folder(out.parent) as tmp:
        sources = Path(tmp) / "sources"
        csource.write_sources(v, sources, guid, identifier)
        c_files = csource.source_files()
        binary = build.compile_binary(model.name, sources, c_files, identifier, cc)
        xml = model_description(v, guid, identifier, description, c_files, __version__)
        build.pack(out, xml, binary, identifier, sources, _documentation(v, description))
    return ExportedFmu(out, v, identifier, guid, time.perf_counter() - tic)
