"""A model's builder in two stages: its mechanics, then its hydraulic circuit.

The mechanics stage builds everything but the circuit (bodies, joints, loops,
cylinders, tyres, terrain, outputs): an :class:`~assembly.Assembly` whose
cylinder forces are still the placeholder symbols ``F_<cylinder>``.  The circuit
stage connects a circuit to the cylinders (``Circuit.connect``, derive/hydraulics)
and may only *add* parameters, inputs, states, outputs, definitions and stored
energy, never bodies, joints, loads or constraints.  derive derives the
mechanics once per mechanics source hash and keeps it (derive/mechanics_cache.py),
so a circuit change re-derives only the circuit (derive/circuit_part.py).
"""
from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

from .assembly import Assembly


@dataclass(frozen=True)
class StagedBuilder:
    """``builder(options)`` -> the whole assembly, as both stages in turn.

    ``mechanics(options)``: the assembly without a circuit (its ``options`` are
    the model's, defaults filled in); ``circuit(asm)``: connects the circuit
    named by ``asm.options`` and sets ``asm.cylinder_forces``."""

    mechanics: Callable[[dict | None], Assembly]
    circuit: Callable[[Assembly], None]

    def __call__(self, options: dict | None = None) -> Assembly:
        asm = self.mechanics(options)
        self.circuit(asm)
        return asm

    @property
    def name(self) -> str:
        """Where the mechanics come from (``module.function``; part of the cache key)."""
        return f"{self.mechanics.__module__}.{self.mechanics.__qualname__}"
