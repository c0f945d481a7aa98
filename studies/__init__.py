"""Design studies (``dualsteer.studies``), each a room with its own public API:

* :mod:`.sweep` - parameter sweeps and Monte Carlo on Dask (``dualsteer sweep``; docs/sweeps.md).
* :mod:`.stability` - steady motions, linearisation, named modes, root locus against speed
  (``dualsteer stability``; docs/stability.md).
* :mod:`.tipover` - the quasi-static side-slope limit against the articulation angle
  (``dualsteer tipover``; docs/terrain.md).
* :mod:`.equilibrium` - the damped Newton and the study's starting point, shared by
  stability and tip-over.
* :mod:`.option_range` - ``START:STOP:STEP`` options of the study commands.

This stage imports :mod:`dualsteer.runtime`; the runtime never imports it.
"""
