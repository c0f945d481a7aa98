"""``modelDescription.xml`` (FMI 2.0, co-simulation) of an exported model."""
from __future__ import annotations

import datetime
import xml.etree.ElementTree as ET

from .units import UnknownUnit, base_units
from .variables import FmuVariables

LOG_CATEGORIES = (("logStatusError", "errors: bad values, failed initial conditions"),
                  ("logStatusDiscard", "a step that ended early: solver failure, tipped tractor"),
                  ("logStatusWarning", "warnings"),
                  ("logAll", "information (initial conditions, solver settings)"))


def _number(x: float) -> str:
    return repr(float(x))


def unit_of(unit: str | None) -> str | None:
    """The unit name used in the FMU, or None for one that is not a product of SI units
    (the Pacejka coefficients' "paper units")."""
    if not unit:
        return None
    try:
        base_units(unit)
    except UnknownUnit:
        return None
    return unit


def model_description(v: FmuVariables, guid: str, identifier: str, description: str, sources: list[str],
                      version: str) -> bytes:
    """The XML text; ``sources``: the .c files under sources/ (compiled together)."""
    root = ET.Element("fmiModelDescription", {
        "fmiVersion": "2.0", "modelName": f"dualsteer.{v.model.name}", "guid": guid,
        "description": description, "author": "dualsteer", "version": version,
        "generationTool": f"dualsteer {version} (export-fmu)",
        "generationDateAndTime": datetime.datetime.now(datetime.UTC).strftime("%Y-%m-%dT%H:%M:%SZ"),
        "variableNamingConvention": "structured", "numberOfEventIndicators": "0"})
    cs = ET.SubElement(root, "CoSimulation", {
        "modelIdentifier": identifier, "canHandleVariableCommunicationStepSize": "true",
        "canInterpolateInputs": "true", "maxOutputDerivativeOrder": "0", "canRunAsynchronuously": "false",
        "canBeInstantiatedOnlyOncePerProcess": "false", "canNotUseMemoryManagementFunctions": "false",
        "canGetAndSetFMUstate": "false", "canSerializeFMUstate": "false",
        "providesDirectionalDerivative": "false"})
    files = ET.SubElement(cs, "SourceFiles")
    for name in sources:
        ET.SubElement(files, "File", {"name": name})
    units = sorted({u for x in v.real if (u := unit_of(x.unit))})
    defs = ET.SubElement(root, "UnitDefinitions")
    for u in units:
        ET.SubElement(ET.SubElement(defs, "Unit", {"name": u}), "BaseUnit",
                      {k: str(e) for k, e in base_units(u).items()})
    cats = ET.SubElement(root, "LogCategories")
    for name, text in LOG_CATEGORIES:
        ET.SubElement(cats, "Category", {"name": name, "description": text})
    ET.SubElement(root, "DefaultExperiment", {"startTime": "0.0", "stopTime": "25.0", "tolerance": "1e-05",
                                              "stepSize": "0.01"})
    mv = ET.SubElement(root, "ModelVariables")
    index = {}
    for x in v.real + v.boolean:
        desc = x.description + (f" [{x.unit}]" if x.unit and not unit_of(x.unit) else "")
        attrs = {"name": x.name, "valueReference": str(x.vr), "description": desc, "causality": x.causality,
                 "variability": x.variability}
        if x.causality == "parameter":
            attrs["initial"] = "exact"
        sv = ET.SubElement(mv, "ScalarVariable", attrs)
        index[id(x)] = len(index) + 1
        if x.type == "Real":
            real = {}
            if unit_of(x.unit):
                real["unit"] = x.unit
            if x.start is not None:
                real["start"] = _number(x.start)
            ET.SubElement(sv, "Real", real)
        else:
            ET.SubElement(sv, "Boolean", {"start": "true" if x.start else "false"})
    ms = ET.SubElement(root, "ModelStructure")
    outs = ET.SubElement(ms, "Outputs")
    init = ET.SubElement(ms, "InitialUnknowns")
    for x in v.real:
        if x.causality == "output":
            ET.SubElement(outs, "Unknown", {"index": str(index[id(x)])})
            ET.SubElement(init, "Unknown", {"index": str(index[id(x)])})
    ET.indent(root)
    return b'<?xml version="1.0" encoding="UTF-8"?>\n' + ET.tostring(root, encoding="utf-8") + b"\n"
