"""agat: reproducible experiments for 'On Almost-Global Tracking for a Certain Class of Simple Mechanical Systems'.

Layers, imports downward only (tests/test_imports.py checks it):
  stages/    the DVC stages and the CLI boundary (Hydra configs → typed specs; the only modules that touch files)
  plots/     figure style, per-family figure makers, basin figures, table formatters
  analysis/  run metrics and basin summaries
  families/  one module per experiment family: geometry + law + dynamics wired into a closed loop; observables
  sim/       the single-run and batch integrators, samplers
  control/   navigation functions, error maps and their tensors, the tracking laws
  geometry/  manifolds and groups (S², h⁻¹(0), L, SO(3), the rigid body)
  spec       typed specs and validators (a leaf)
"""
