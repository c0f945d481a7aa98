"""Hydraulic circuits: data files (derive/circuits/) built by one machinery
(:mod:`network`, :mod:`elements`) behind one interface (:class:`circuit.Circuit`)."""
from .blocks import switch_valve_block
from .circuit import Circuit
from .circuit_data import DataCircuit, build_circuit

__all__ = ["Circuit", "DataCircuit", "build_circuit", "switch_valve_block"]
