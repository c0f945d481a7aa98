# dualsteer-generated model=tractor source-hash=ccaa12b0217a4eaba093 sympy=1.14.0
# GENERATED FILE - do not edit. Made by derive/ from the model structure in
# derive/models.py (the seed's 17-body tractor, full Pacejka '87 tyres, simple circuit (default)).
# Regenerate with `dualsteer derive` (or `make derive`); `dualsteer derive --check`
# fails when this file is stale.
"""Generated model 'tractor': the seed's 17-body tractor, full Pacejka '87 tyres, simple circuit (default)."""
