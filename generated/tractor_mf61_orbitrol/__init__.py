# dualsteer-generated model=tractor_mf61_orbitrol source-hash=e5fb88468331ad5948ec sympy=1.14.0
# GENERATED FILE - do not edit. Made by derive/ from the model structure in
# derive/models.py (as tractor_orbitrol, with Magic Formula 6.1 tyres (a .tir file)).
# Regenerate with `dualsteer derive` (or `make derive`); `dualsteer derive --check`
# fails when this file is stale.
"""Generated model 'tractor_mf61_orbitrol': as tractor_orbitrol, with Magic Formula 6.1 tyres (a .tir file)."""
