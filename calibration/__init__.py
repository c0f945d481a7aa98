"""Calibration against measured data (``dualsteer.calibration``): measured
data in (CSV, ASAM MDF4), synthetic sensors, forward sensitivities through
IDAS, identifiability (Fisher information) and Gauss-Newton /
Levenberg-Marquardt fits on IDAS sensitivities.  Imports the runtime, never
the reverse.

Modules, one concept each: :mod:`.parameters` (free parameters by key, ties),
:mod:`.data` (measured files), :mod:`.sensors` (synthetic measurements),
:mod:`.sensitivities`, :mod:`.identifiability`, :mod:`.config` (calib.toml),
:mod:`.samples` (the fitted samples of a test), :mod:`.static` (static tests: wheel-scale
weighings), :mod:`.fit`, :mod:`.shooting`
(multiple shooting for long tests), :mod:`.residuals` (lack of fit per channel),
:mod:`.coverage` (coverage of the intervals), :mod:`.report`, :mod:`.cli` (the
commands).
"""
