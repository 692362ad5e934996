"""Simulation: the single-run integrator (``integrate``), the batched integrator of basin studies (``batch``), the
samplers of initial states (``sampling``).

May import: ``pipeline.geometry``, ``pipeline.spec``. The integrators see a closed loop only through ``ClosedLoop`` /
``BatchSystem``; they know no family, law or file.
"""
