# dualsteer-generated model=tractor_driveline source-hash=01b57220c857f785206e sympy=1.14.0
# GENERATED FILE - do not edit. Made by derive/ from the model structure in
# derive/models.py (as tractor, driven by its driveline: engine with governor, gearbox, permanent four-wheel drive through compliant cardan shafts, open or locked differentials).
# Regenerate with `dualsteer derive` (or `make derive`); `dualsteer derive --check`
# fails when this file is stale.
"""Generated model 'tractor_driveline': as tractor, driven by its driveline: engine with governor, gearbox, permanent four-wheel drive through compliant cardan shafts, open or locked differentials."""
