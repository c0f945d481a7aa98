"""Circuits declared as data (derive/circuits/<family>/<name>.toml).

A circuit file names its nodes (volumes of oil at one pressure, with the
cylinder chambers on them) and its elements (type, ports, structural options,
and optionally the parameter key of each parameter where it is not the default
``circuit.<element>.<parameter>``).  Sizes are never in the circuit file: they
are parameters (params/*.toml), so changing a number needs no regeneration;
changing the structure (a file here) needs ``dualsteer derive``.

    name = "orbitrol"
    doc = "..."
    oil_balance = true                     # integrate pumped/returned/... volumes

    [nodes.pump]                           # state p_pump
    doc = "the pump line"
    volume = "circuit.pump_line.volume"    # parameter key of its own volume [m^3]
    chambers = ["P1.cap", "P2.rod"]        # cylinder chambers on it (optional)

    [elements.pump]
    type = "gear_pump"
    ports = { out = "pump" }
    keys = { speed = "circuit.engine_speed" }   # optional key overrides

    [plots.pressures]                      # figures of every run (runtime/viewing/plots.py)
    title = "circuit pressures"
    unit = "bar"                           # bar, L/min, mm, deg or 1 (SI channels shown so)
    channels = ["p_pump", "p_CF"]
    layout = "overlay"                     # one axes ("rows": one per channel)

Elements are built in file order (a controller before the valve it drives).
"""
from __future__ import annotations

import tomllib
from pathlib import Path

import sympy as sm

from ..assembly import Assembly, Cylinder
from .blocks import expand_blocks
from .circuit import Circuit
from .elements import ELEMENT_TYPES
from .network import Network

CIRCUITS_DIR = Path(__file__).resolve().parent.parent / "circuits"
PLOT_UNITS = ("bar", "L/min", "mm", "deg", "1")      # as runtime/viewing/plots.py shows them


def circuit_path(family: str, name: str) -> Path:
    return CIRCUITS_DIR / family / f"{name}.toml"


def available(family: str) -> list[str]:
    return sorted(p.stem for p in (CIRCUITS_DIR / family).glob("*.toml"))


class DataCircuit(Circuit):
    """A circuit built by the network machinery from its data (a dict as read from TOML)."""

    def __init__(self, data: dict, where: str):
        self.where = where
        allowed = {"name", "doc", "oil_balance", "blocks", "nodes", "elements", "plots"}
        unknown = sorted(set(data) - allowed)
        if unknown:
            raise ValueError(f"{where}: unknown key {unknown[0]!r} (allowed: {', '.join(sorted(allowed))})")
        self.name = data.get("name", "circuit")
        self.doc = data.get("doc", "")
        self.oil_balance = bool(data.get("oil_balance", False))
        self.plots = {}
        for name, spec in data.get("plots", {}).items():
            if (set(spec) - {"title", "unit", "channels", "layout"} or spec.get("unit") not in PLOT_UNITS
                    or spec.get("layout", "overlay") not in ("overlay", "rows")):
                raise ValueError(f"{where}: plots.{name}: a figure is {{title = \"...\", unit = one of "
                                 f"{', '.join(PLOT_UNITS)}, channels = [...], layout = \"overlay\" "
                                 "(one axes, the default) or \"rows\" (one axes per channel)}")
            self.plots[name] = {"title": spec.get("title", name), "unit": spec["unit"],
                                "layout": spec.get("layout", "overlay"),
                                "channels": list(spec.get("channels", []))}
        self.nodes, element_specs = expand_blocks(data, where)
        self.elements = []
        for name, spec in element_specs.items():
            kind = spec.get("type")
            if kind not in ELEMENT_TYPES:
                raise ValueError(f"{where}: elements.{name}.type = {kind!r}; allowed: {', '.join(ELEMENT_TYPES)}")
            self.elements.append(ELEMENT_TYPES[kind](name, spec, f"{where}: elements.{name}"))

    @classmethod
    def load(cls, family: str, name: str) -> DataCircuit:
        path = circuit_path(family, name)
        if not path.exists():
            raise ValueError(f"circuit {name!r} of the {family} models: no {path} "
                             f"(available: {', '.join(available(family))})")
        with path.open("rb") as f:
            return cls(tomllib.load(f), str(path.relative_to(CIRCUITS_DIR.parent.parent)))

    def connect(self, asm: Assembly, cylinders: dict[str, Cylinder]) -> dict[str, sm.Expr]:
        net = Network(asm, cylinders)
        P = asm.params
        for name, spec in self.nodes.items():
            unknown = sorted(set(spec) - {"doc", "volume", "chambers"})
            if unknown:
                raise ValueError(f"{self.where}: nodes.{name}: unknown key {unknown[0]!r} "
                                 "(allowed: chambers, doc, volume)")
            doc = spec.get("doc", name)
            volume = P.scalar(spec.get("volume", f"circuit.{name}.volume"), "m^3", f"oil volume of {doc}")
            chambers = []
            for c in spec.get("chambers", []):
                cylinder, _, chamber = c.partition(".")
                if chamber not in ("cap", "rod"):
                    raise ValueError(f"{self.where}: nodes.{name}.chambers: {c!r}; "
                                     "allowed: <cylinder>.cap or <cylinder>.rod")
                chambers.append((cylinder, chamber))
            net.add_node(name, volume, doc, chambers)
        for element in self.elements:
            element.build(net)
        forces = net.finish(self.oil_balance)
        for name, spec in self.plots.items():
            asm.plots[name] = {**spec, "where": f"{self.where}: plots.{name}"}
        return forces


def check_plots(plots: dict, channels: set, model: str) -> dict:
    """The figures a model's circuit declares, each channel checked against the
    model's channels (outputs and states, known once the model is whole)."""
    checked = {}
    for name, spec in plots.items():
        unknown = [c for c in spec["channels"] if c not in channels]
        if unknown:
            raise ValueError(f"{spec.get('where', name)}: no channel {unknown[0]!r} in model {model}")
        checked[name] = {k: v for k, v in spec.items() if k != "where"}
    return checked


def build_circuit(family: str, name: str) -> DataCircuit:
    """The circuit ``name`` of a model family (tractor, toy ...) from its data file."""
    return DataCircuit.load(family, name)
