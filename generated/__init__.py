# dualsteer-generated registry
# GENERATED FILE - do not edit; written by `dualsteer derive`.
"""Generated models (see derive/models.py); loaded by dualsteer.runtime.model."""
MODELS = ('tractor', 'tractor_oscillation', 'tractor_seed_tyre', 'tractor_terrain', 'tractor_orbitrol', 'toy')
FAMILIES = {'tractor': 'tractor', 'tractor_oscillation': 'tractor', 'tractor_seed_tyre': 'tractor', 'tractor_terrain': 'tractor', 'tractor_orbitrol': 'tractor', 'toy': 'toy'}
DESCRIPTIONS = {'tractor': "the seed's 17-body tractor, full Pacejka '87 tyres, simple circuit (default)", 'tractor_oscillation': 'as tractor, with an oscillation (roll) joint at the articulation', 'tractor_seed_tyre': "as tractor, with the seed's tyre: Pacejka Fx and a lateral damper", 'tractor_terrain': 'as tractor, on a height field: a plane of any slope and heading plus smooth bumps', 'tractor_orbitrol': 'as tractor, with the realistic circuit: gear pump, priority valve, orbitrol, switch valve and articulation controller', 'toy': 'one articulation, one cylinder, one valve (fast tests)'}
DEFAULT = 'tractor'
