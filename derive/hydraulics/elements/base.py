"""What every circuit element shares: its name, ports, parameters and options
as declared in the circuit's data file (derive/circuits/), and the way it asks
the network for parameters (``circuit.<element>.<parameter>`` unless the data
maps a parameter to another key)."""
from __future__ import annotations

from typing import ClassVar

import sympy as sm

from ..network import Network


class Element:
    type: ClassVar[str]
    doc: ClassVar[str]
    ports: ClassVar[tuple[str, ...]] = ()
    parameters: ClassVar[dict[str, tuple[str, str]]] = {}     # name -> (unit, doc)
    options: ClassVar[dict[str, tuple[tuple, object]]] = {}   # name -> (allowed values, default)

    def __init__(self, name: str, spec: dict, where: str):
        self.name = name
        self.where = where
        allowed = {"type", "ports", "keys", "doc", "group", *self.options}
        unknown = sorted(set(spec) - allowed)
        if unknown:
            raise ValueError(f"{where}: unknown key {unknown[0]!r} (allowed: {', '.join(sorted(allowed))})")
        ports = dict(spec.get("ports", {}))
        if set(ports) != set(self.ports):
            raise ValueError(f"{where}: ports {sorted(ports)}; a {self.type} has ports {list(self.ports)}")
        self.port = ports
        self.keys = dict(spec.get("keys", {}))
        unknown = sorted(set(self.keys) - set(self.parameters))
        if unknown:
            raise ValueError(f"{where}: keys: {unknown[0]!r} is no parameter of a {self.type} "
                             f"(allowed: {', '.join(self.parameters)})")
        self.text = spec.get("doc", self.name)
        self.group = spec.get("group", self.name)
        self.option = {}
        for key, (values, default) in self.options.items():
            value = spec.get(key, default)
            if values and value not in values:
                raise ValueError(f"{where}: {key} = {value!r}; allowed: {', '.join(map(repr, values))}")
            self.option[key] = value

    def key(self, parameter: str) -> str:
        return self.keys.get(parameter, f"circuit.{self.name}.{parameter}")

    def p(self, net: Network, parameter: str) -> sm.Symbol:
        unit, doc = self.parameters[parameter]
        return net.asm.params.scalar(self.key(parameter), unit, f"{doc} ({self.text})")

    def build(self, net: Network) -> None:
        raise NotImplementedError
