"""The time integration of the platform, nothing above it.

* :mod:`~mvds.engine.layout`: the kernel's array interface (parameters, settings, results,
  the run ledger, the recording buffer) and the :class:`~mvds.engine.layout.OutcomeKind` codes;
* :mod:`~mvds.engine.model`: the torques on the block (the right-hand side, Eqs. 1-4, 31, 32);
* :mod:`~mvds.engine.rules`: the outcome rules and the closed-form stick phase, shared by both
  integrators;
* :mod:`~mvds.engine.kernel`: the compiled event-driven integrator (numba);
* :mod:`~mvds.engine.reference`: the scipy ``solve_ivp`` reference integrator.

The public entry points are :func:`mvds.simulate` and :func:`mvds.simulate_many`.
"""
