# dualsteer-generated model=tractor_terrain source-hash=81ab4eb8b151174905c6 sympy=1.14.0
# GENERATED FILE - do not edit. Made by derive/ from the model structure in
# derive/models.py (as tractor, on a height field: a plane of any slope and heading plus smooth bumps).
# Regenerate with `dualsteer derive` (or `make derive`); `dualsteer derive --check`
# fails when this file is stale.
"""Generated model 'tractor_terrain': as tractor, on a height field: a plane of any slope and heading plus smooth bumps."""
