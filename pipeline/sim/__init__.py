"""Simulation: the single-run integrator (``integrate``), the batched integrator of basin studies (``batch``), the
samplers of initial states (``sampling``), and the compiled explicit Runge–Kutta core (``rk``): DOP853
(default), RK45 (= ode45), RK23 with the state projected onto the manifold after every accepted step, for single runs
(states on an output grid) and basin batches (per-state summaries, a ``numba.prange`` loop over initial states, each
with its own step size).

May import: ``pipeline.control`` (``rk`` calls the closed loop through ``control.closed_loop``, an integer family
code), ``pipeline.geometry``, ``pipeline.spec``. ``integrate``/``batch`` see a closed loop only as a ``CompiledLoop``
(family code, kernel parameters, dimension); they know no law or file. Nothing here reads or writes files.
"""
