"""Hydraulic circuits behind one interface (:class:`circuit.Circuit`)."""
from .circuit import Circuit, Port
from .simple import SimpleCircuit, SteeringSystem

__all__ = ["Circuit", "Port", "SimpleCircuit", "SteeringSystem"]
