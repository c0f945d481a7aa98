# dualsteer-generated model=toy source-hash=ba9cc2452c82febf4d35 sympy=1.14.0
# GENERATED FILE - do not edit. Made by derive/ from the model structure in
# derive/models.py (one articulation, one cylinder, one valve (fast tests)).
# Regenerate with `dualsteer derive` (or `make derive`); `dualsteer derive --check`
# fails when this file is stale.
"""Generated model 'toy': one articulation, one cylinder, one valve (fast tests)."""
