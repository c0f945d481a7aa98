"""The models that ``dualsteer derive`` generates, one :class:`ModelSpec` each:
a name, a builder and its structural options, the family, a description and
the model's defaults (parameter set, sensor set).  Numbers are never
structural (they are parameters); add a spec here to generate another
structure, or another vehicle family (docs/model.md, "The vehicle description")."""
from __future__ import annotations

from dataclasses import dataclass, field

from .builder import StagedBuilder
from .driveline import build_tractor_driveline
from .toy import build_toy
from .tractor import build_tractor


@dataclass(frozen=True)
class ModelSpec:
    """One generated model.

    ``family``: models of one family share a parameter file layout (a key used by
    one model of the family is allowed in all).  ``parameters``: the default
    parameter set, a bundled file of params/ (``vega85.toml``) or a path relative
    to the model's generated folder; ``sensors``: the default sensor set, a file
    of calibration/ or a path relative to the model's folder.  What the runtime
    needs to know of the vehicle itself (wheels, articulation, drawing) the
    builder records (derive/vehicle.py)."""

    name: str
    builder: StagedBuilder
    options: dict = field(default_factory=dict)
    family: str = ""
    description: str = ""
    parameters: str = ""
    sensors: str = ""

    def build(self):
        """The model's whole assembly (both stages of its builder)."""
        return self.builder(self.options)

    def data(self) -> dict:
        """The spec as plain data (part of the source hash): everything but the builder's code."""
        return {"model": self.name, "builder": self.builder.name, "options": self.options,
                "family": self.family, "description": self.description, "parameters": self.parameters,
                "sensors": self.sensors}


def _tractor(name: str, description: str, **options) -> ModelSpec:
    return ModelSpec(name, build_tractor, {"oscillation": False, "tyre": "pacejka87", "circuit": "simple",
                                           **options},
                     "tractor", description, "vega85.toml", "tractor_sensors.toml")


MODELS = {spec.name: spec for spec in (
    _tractor("tractor", "the seed's 17-body tractor, full Pacejka '87 tyres, simple circuit (default)"),
    _tractor("tractor_oscillation", "as tractor, with an oscillation (roll) joint at the articulation",
             oscillation=True),
    _tractor("tractor_seed_tyre", "as tractor, with the seed's tyre: Pacejka Fx and a lateral damper",
             tyre="seed"),
    _tractor("tractor_terrain", "as tractor, on a height field: a plane of any slope and heading plus smooth "
             "bumps", terrain="height_field"),
    _tractor("tractor_orbitrol", "as tractor, with the realistic circuit: gear pump, priority valve, orbitrol, "
             "switch valve and articulation controller", circuit="orbitrol"),
    _tractor("tractor_combined", "as tractor, with combined slip for the Pacejka '87 tyres (weighting functions)",
             slip="combined"),
    ModelSpec("tractor_driveline", build_tractor_driveline,
              {"oscillation": False, "tyre": "pacejka87", "circuit": "simple", "drive": "driveline"}, "tractor",
              "as tractor, driven by its driveline: engine with governor, gearbox, permanent four-wheel drive "
              "through compliant cardan shafts, open or locked differentials", "vega85_driveline.toml",
              "tractor_sensors.toml"),
    ModelSpec("tractor_mf61", build_tractor, {"oscillation": False, "tyre": "mf61", "circuit": "simple"}, "tractor",
              "as tractor, with Magic Formula 6.1 tyres (a .tir file), pure slip", "vega85_mf61.toml",
              "tractor_sensors.toml"),
    ModelSpec("tractor_mf61_combined", build_tractor,
              {"oscillation": False, "tyre": "mf61", "circuit": "simple", "slip": "combined"}, "tractor",
              "as tractor_mf61, with MF 6.1's combined slip", "vega85_mf61.toml", "tractor_sensors.toml"),
    ModelSpec("tractor_mf61_orbitrol", build_tractor,
              {"oscillation": False, "tyre": "mf61", "circuit": "orbitrol"}, "tractor",
              "as tractor_orbitrol, with Magic Formula 6.1 tyres (a .tir file)", "vega85_mf61.toml",
              "tractor_sensors.toml"),
    ModelSpec("tractor_mf61_terrain", build_tractor,
              {"oscillation": False, "tyre": "mf61", "circuit": "simple", "terrain": "height_field"}, "tractor",
              "as tractor_terrain, with Magic Formula 6.1 tyres (a .tir file)", "vega85_mf61.toml",
              "tractor_sensors.toml"),
    ModelSpec("toy", build_toy, {"circuit": "simple"}, "toy", "one articulation, one cylinder, one valve "
              "(fast tests)", "toy.toml", "toy_sensors.toml"),
)}
DEFAULT = "tractor"        # the model of a scenario that names none
