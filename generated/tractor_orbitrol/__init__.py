# dualsteer-generated model=tractor_orbitrol source-hash=15e44ef056ccbe8233dc sympy=1.14.0
# GENERATED FILE - do not edit. Made by derive/ from the model structure in
# derive/models.py (as tractor, with the realistic circuit: gear pump, priority valve, orbitrol, switch valve and articulation controller).
# Regenerate with `dualsteer derive` (or `make derive`); `dualsteer derive --check`
# fails when this file is stale.
"""Generated model 'tractor_orbitrol': as tractor, with the realistic circuit: gear pump, priority valve, orbitrol, switch valve and articulation controller."""
