"""agat: reproducible experiments for 'On Almost-Global Tracking for a Certain Class of Simple Mechanical Systems'.

Layers (one direction only):
  geometry/  manifolds and groups (pure numpy, broadcast over leading batch axes)
  control/   navigation functions, error maps and their tensors, the tracking laws
  families/  one module per experiment family: wires geometry + control + dynamics into a closed loop
  integrate  the single-run integrator (solve_ivp, chunked, re-projected, control cap as terminal event)
  config     the only place where a Hydra config becomes a typed spec
  simulate, metrics, figures  stage scripts (Hydra apps / CLIs); the only modules that touch files
"""
