# dualsteer-generated model=tractor_mf61_combined source-hash=3f01a0f98621d7652469 sympy=1.14.0
# GENERATED FILE - do not edit. Made by derive/ from the model structure in
# derive/models.py (as tractor_mf61, with MF 6.1's combined slip).
# Regenerate with `dualsteer derive` (or `make derive`); `dualsteer derive --check`
# fails when this file is stale.
"""Generated model 'tractor_mf61_combined': as tractor_mf61, with MF 6.1's combined slip."""
