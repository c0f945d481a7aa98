"""Tyres as the industry writes them (``dualsteer.tyres``): the Magic Formula
6.1 formulas once for SymPy, CasADi and NumPy (:mod:`.magic_formula`), fitting
MF 6.1 coefficients to force-slip data of a tyre rig by CasADi least squares
with intervals (:mod:`.fit`, ``dualsteer tyre-fit``), and writing ``.tir``
property files (:mod:`.tir_writer`).  Reading a ``.tir`` file is the runtime's
(``dualsteer.runtime.files.tir``).  Imports the runtime, never the reverse;
never SymPy (docs/tyres.md)."""
from dualsteer._exports import lazy_exports

_API = {
    "fit_tyre": ".fit", "TyreFit": ".fit", "load_rig": ".rig", "RigData": ".rig", "RigError": ".rig",
    "write_tir": ".tir_writer", "evaluate": ".fit",
}
__getattr__, __dir__ = lazy_exports(__name__, _API)
__all__ = sorted(_API)
