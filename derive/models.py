"""The models that ``dualsteer derive`` generates: a name, a builder and its
structural options.  Numbers are never structural (they are parameters); add a
model here to generate another structure."""
from __future__ import annotations

from .toy import build_toy
from .tractor import build_tractor

MODELS = {
    "tractor": (build_tractor, {"oscillation": False, "tyre": "pacejka87", "circuit": "simple"}),
    "tractor_oscillation": (build_tractor, {"oscillation": True, "tyre": "pacejka87", "circuit": "simple"}),
    "tractor_seed_tyre": (build_tractor, {"oscillation": False, "tyre": "seed", "circuit": "simple"}),
    "tractor_terrain": (build_tractor, {"oscillation": False, "tyre": "pacejka87", "circuit": "simple",
                                        "terrain": "height_field"}),
    "tractor_orbitrol": (build_tractor, {"oscillation": False, "tyre": "pacejka87", "circuit": "orbitrol"}),
    "toy": (build_toy, {"circuit": "simple"}),
}

# Models of one family share a parameter file layout (params/vega85.toml serves
# every tractor model; a key used by one model of the family is allowed in all).
FAMILIES = {"tractor": "tractor", "tractor_oscillation": "tractor", "tractor_seed_tyre": "tractor",
            "tractor_terrain": "tractor", "tractor_orbitrol": "tractor", "toy": "toy"}

DESCRIPTIONS = {
    "tractor": "the seed's 17-body tractor, full Pacejka '87 tyres, simple circuit (default)",
    "tractor_oscillation": "as tractor, with an oscillation (roll) joint at the articulation",
    "tractor_seed_tyre": "as tractor, with the seed's tyre: Pacejka Fx and a lateral damper",
    "tractor_terrain": "as tractor, on a height field: a plane of any slope and heading plus smooth bumps",
    "tractor_orbitrol": "as tractor, with the realistic circuit: gear pump, priority valve, orbitrol, "
                        "switch valve and articulation controller",
    "toy": "one articulation, one cylinder, one valve (fast tests)",
}
