"""Numpy reference implementations: what the tests hold against Pinocchio and the compiled path.

* :mod:`~strideplan.reference.dynamics`: planar chain dynamics by screw theory (thesis 4.2.1),
  checked against Pinocchio; the reference of :mod:`strideplan.chain`'s compiled evaluation.
* :mod:`~strideplan.reference.stance`: the stance state, the four SDFE points and the table's cell
  coefficients from that numpy dynamics, with closed-form inverse kinematics (thesis 4.2.2,
  5.2.2); the reference of :mod:`strideplan.stance`, :func:`strideplan.sdfe_points` and
  :func:`strideplan.tabulate`.
* :mod:`~strideplan.reference.forcemap`: brute-force weighted force map counts (thesis 5.1); the
  reference of :func:`strideplan.forcemap.count_forces`.

They are written for clarity, not speed. They are for tests and benchmarks: the library's working
path calls the compiled core and is not to import this package.
"""
