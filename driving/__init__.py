"""Driving (``dualsteer.driving``): paths, vineyard blocks, a driver that
follows a path at a set speed, sampled through the solver layer on both
backends (docs/driving.md).

* :mod:`.path` - lines, arcs, clothoids; station, pose, curvature,
  direction of travel; closest-point projection (lateral and heading error).
* :mod:`.vineyard` - rows and headland turns (U, omega, three-point) as a path.
* :mod:`.geometry` - the kinematic articulated tractor of a parameter set:
  steering limits, rates, the curvature of a steering pair.
* :mod:`.follower`, :mod:`.speed`, :mod:`.driver` - the driver's laws.
* :mod:`.loop` - the closed loop on the solver layer (restarts or stepping).
"""
