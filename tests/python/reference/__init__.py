"""Numpy reference implementations: what the tests hold against Pinocchio and the compiled path.

* :mod:`~reference.dynamics`: planar chain dynamics by screw theory (thesis 4.2.1),
  checked against Pinocchio; the reference of :mod:`strideplan.chain`'s compiled evaluation.
* :mod:`~reference.stance`: the stance state, the four SDFE points and the table's cell
  coefficients from that numpy dynamics, with closed-form inverse kinematics (thesis 4.2.2,
  5.2.2); the reference of :mod:`strideplan.stance`, :func:`strideplan.sdfe_points` and
  :func:`strideplan.tabulate`.
* :mod:`~reference.forcemap`: brute-force weighted force map counts (thesis 5.1); the
  reference of :func:`strideplan.forcemap.count_forces`.
* :mod:`~reference.table`: the ``.sptable`` reader, the height blend, a cell's SDFE points, the
  point-in-SDFE test and margins, a supply's torque interval; the reference of the C++ core's,
  which the library calls for all of them.

They are written for clarity, not speed. They live with the tests, outside the installed package,
which calls the compiled core and never imports them: the tests import them as ``reference``
(``tests/python`` is on ``sys.path`` under pytest), the force-map benchmark adds that folder.
"""
