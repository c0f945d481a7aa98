# dualsteer-generated model=tractor_combined source-hash=c37c9e2de977f3a6d0a8 sympy=1.14.0
# GENERATED FILE - do not edit. Made by derive/ from the model structure in
# derive/models.py (as tractor, with combined slip for the Pacejka '87 tyres (weighting functions)).
# Regenerate with `dualsteer derive` (or `make derive`); `dualsteer derive --check`
# fails when this file is stale.
"""Generated model 'tractor_combined': as tractor, with combined slip for the Pacejka '87 tyres (weighting functions)."""
