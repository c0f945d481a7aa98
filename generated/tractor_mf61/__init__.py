# dualsteer-generated model=tractor_mf61 source-hash=b06adbcf094b25a847eb sympy=1.14.0
# GENERATED FILE - do not edit. Made by derive/ from the model structure in
# derive/models.py (as tractor, with Magic Formula 6.1 tyres (a .tir file), pure slip).
# Regenerate with `dualsteer derive` (or `make derive`); `dualsteer derive --check`
# fails when this file is stale.
"""Generated model 'tractor_mf61': as tractor, with Magic Formula 6.1 tyres (a .tir file), pure slip."""
