# dualsteer-generated model=tractor_oscillation source-hash=96594ad9bdfc7c12d94c sympy=1.14.0
# GENERATED FILE - do not edit. Made by derive/ from the model structure in
# derive/models.py (as tractor, with an oscillation (roll) joint at the articulation).
# Regenerate with `dualsteer derive` (or `make derive`); `dualsteer derive --check`
# fails when this file is stale.
"""Generated model 'tractor_oscillation': as tractor, with an oscillation (roll) joint at the articulation."""
