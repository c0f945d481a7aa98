# dualsteer-generated model=tractor_seed_tyre source-hash=a45180b7ffc1636f0ad1 sympy=1.14.0
# GENERATED FILE - do not edit. Made by derive/ from the model structure in
# derive/models.py (as tractor, with the seed's tyre: Pacejka Fx and a lateral damper).
# Regenerate with `dualsteer derive` (or `make derive`); `dualsteer derive --check`
# fails when this file is stale.
"""Generated model 'tractor_seed_tyre': as tractor, with the seed's tyre: Pacejka Fx and a lateral damper."""
